// The window of `skelray view`: GLFW, OpenGL for the image, Dear ImGui for the panel; script commands and input.
#include "tracer/view/view_app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <dlfcn.h>
#include <link.h>

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl2.h>
#include <imgui.h>

#include "skel/forward_kinematics.h"
#include "skel/input_file.h"
#include "tracer/output/image_output.h"
#include "tracer/view/view_script.h"

namespace tracer {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kHelp =
    "Drag: orbit   Right/Shift-drag: pan   Wheel: zoom   Click: select a joint\n"
    "1-6: front back left right top three-quarter   F: frame\n"
    "C: print camera   S: save PNG+EXR   L: labels   H: panel   Space: play\n"
    "O: open a path   N/P: next/previous file   R: reload   Q/Esc: quit";

// The next BASE-NNNN that names no existing .png or .exr, so saving never
// overwrites an earlier save.
std::string next_save_base(const std::string& file) {
  const std::string stem = std::filesystem::path(file).stem().string();
  for (int n = 1;; ++n) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "-%04d", n);
    const std::string base = stem + buf;
    std::error_code ec;
    if (!std::filesystem::exists(base + ".png", ec) && !std::filesystem::exists(base + ".exr", ec)) return base;
  }
}

// Keeps the loaded OpenGL drivers (Mesa's .../dri/*_dri.so) in memory
// until the process exits. glfwTerminate unloads them, and blocks that only
// the driver's globals pointed to then look leaked, with no symbols to say
// whose, to LeakSanitizer; left loaded, they stay reachable. Harmless
// otherwise: the program exits right after.
void pin_gl_drivers() {
  dl_iterate_phdr(
      [](struct dl_phdr_info* info, size_t, void*) {
        if (info->dlpi_name && std::strstr(info->dlpi_name, "/dri/") && std::strstr(info->dlpi_name, "_dri.so"))
          dlopen(info->dlpi_name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
        return 0;
      },
      nullptr);
}

struct App {
  explicit App(const ViewOptions& o) : options(o), session(o.settings) { state.ui = !o.no_ui; }

  const ViewOptions& options;
  ViewSession session;
  GLFWwindow* window = nullptr;
  GLuint texture = 0;
  uint64_t uploaded_version = ~uint64_t{0};  // the session's display_version() in the texture
  ViewWindowState state;  // playing, labels, panel, a screenshot asked for, quit, a script's wait
  int exit_code = kExitOk;
  size_t file_index = 0;
  std::vector<std::string> dropped;
  char path_input[1024] = {};
  bool focus_path = false;  // O: type a path to load
  std::string message;  // the last thing done, shown in the panel
  std::string camera_text;

  // The script, and the next command to run.
  std::vector<ScriptCommand> script;
  size_t next_command = 0;

  // Dragging, and the time from input to the first image after it.
  bool dragging = false;
  double drag_distance = 0;
  bool latency_pending = false;
  Clock::time_point input_time;
  std::vector<double> latencies;
  bool started = false;  // a first frame has been shown
  int passes = 0;  // progressive passes (sweeps of the whole image) since the last input

  // Whether every pixel of the image shown has a sample of the current
  // scene at full size (a finished pass, not the preview).
  bool shown_in_full() const { return !session.restarting() && session.samples() >= 1; }

  void note_input() {
    // Before the first frame is shown the time would be the start-up's.
    if (!started) return;
    if (!latency_pending) input_time = Clock::now();
    latency_pending = true;
    passes = 0;
  }

  // Shows and prints what a command did: the window's half of every
  // command, whatever its verb.
  void show(const ScriptReport& r) {
    if (!r.loaded.empty()) {
      std::snprintf(path_input, sizeof path_input, "%s", r.loaded.c_str());
      glfwSetWindowTitle(window, ("skelray view: " + r.loaded).c_str());
    }
    if (!r.message.empty()) message = r.message;
    if (!r.camera.empty()) camera_text = r.camera;
    for (const std::string* line : {&r.camera, &r.out})
      if (!line->empty()) std::printf("%s\n", line->c_str()), std::fflush(stdout);
    if (!r.error.empty()) std::fprintf(stderr, "%s\n", r.error.c_str());
    if (!r.note.empty() && !options.quiet) std::fprintf(stderr, "%s\n", r.note.c_str());
    if (r.exit_code != kExitOk) exit_code = r.exit_code;
    if (r.input) note_input();
  }

  // Runs a command, from the script or from a key, button or click.
  void run(const ScriptCommand& command) { show(run_script_command(command, options.script, session, state)); }
  void load(const std::string& path) { run({.verb = ScriptVerb::kLoad, .path = path}); }
  void save(const std::string& base) { run({.verb = ScriptVerb::kSave, .path = base}); }
  void print_camera() { run({.verb = ScriptVerb::kCamera}); }

  // Script commands run until one has to wait for the render (or a frame).
  void run_script() {
    while (!state.quit && state.wait_passes == 0 && !state.wait_frame && state.screenshot.empty() &&
           next_command < script.size())
      run(script[next_command++]);
    // `wait 0`: this frame is drawn before the next command.
    state.wait_frame = false;
  }

  void handle_mouse() {
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantCaptureMouse && !dragging) return;
    const bool left = ImGui::IsMouseDown(0), right = ImGui::IsMouseDown(1) || ImGui::IsMouseDown(2);
    if (ImGui::IsMouseClicked(0) || ImGui::IsMouseClicked(1) || ImGui::IsMouseClicked(2)) {
      dragging = true;
      drag_distance = 0;
    }
    if (dragging && (left || right) && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)) {
      drag_distance += std::abs(io.MouseDelta.x) + std::abs(io.MouseDelta.y);
      if (right || io.KeyShift) {
        const double h = double(session.settings().height);
        session.pan(-io.MouseDelta.x / h, io.MouseDelta.y / h);
      } else {
        session.orbit(-0.4 * io.MouseDelta.x, 0.4 * io.MouseDelta.y);
      }
      note_input();
    }
    if (dragging && ImGui::IsMouseReleased(0) && drag_distance < 3)
      run({.verb = ScriptVerb::kClick, .amount = {io.MousePos.x, io.MousePos.y}});
    if (!left && !right) dragging = false;
    if (!io.WantCaptureMouse && io.MouseWheel != 0) {
      session.zoom(std::pow(1.1, double(io.MouseWheel)));
      note_input();
    }
  }

  void handle_keys() {
    if (ImGui::GetIO().WantCaptureKeyboard) return;
    static const scene::View views[] = {scene::View::kFront, scene::View::kBack,  scene::View::kLeft,
                                        scene::View::kRight, scene::View::kTop,   scene::View::kThreeQuarter};
    for (int k = 0; k < 6; ++k)
      if (ImGui::IsKeyPressed(GLFW_KEY_1 + k, false)) session.set_view(views[k]), note_input();
    if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) session.frame(), note_input();
    if (ImGui::IsKeyPressed(GLFW_KEY_C, false)) print_camera();
    if (ImGui::IsKeyPressed(GLFW_KEY_S, false)) save(next_save_base(session.path()));
    if (ImGui::IsKeyPressed(GLFW_KEY_L, false)) state.labels = !state.labels;
    if (ImGui::IsKeyPressed(GLFW_KEY_O, false)) state.ui = focus_path = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_H, false)) state.ui = !state.ui;
    if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false) && session.has_animation()) state.playing = !state.playing;
    if (ImGui::IsKeyPressed(GLFW_KEY_R, false) && !session.watched_path().empty()) load(session.watched_path());
    const size_t n = options.files.size();
    if (n > 1 && ImGui::IsKeyPressed(GLFW_KEY_N, false)) load(options.files[file_index = (file_index + 1) % n]);
    if (n > 1 && ImGui::IsKeyPressed(GLFW_KEY_P, false)) load(options.files[file_index = (file_index + n - 1) % n]);
    if (ImGui::IsKeyPressed(GLFW_KEY_Q, false) || ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) state.quit = true;
  }

  // Puts the next widget, a button (or with `extra`, a checkbox) showing
  // `label`, on the line of the last one if it fits there, so that rows of
  // buttons wrap in a narrow panel.
  static void flow(const char* label, float extra = 0) {
    const ImGuiStyle& st = ImGui::GetStyle();
    const float w = ImGui::CalcTextSize(label).x + 2 * st.FramePadding.x + extra;
    const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
    if (ImGui::GetItemRectMax().x + st.ItemSpacing.x + w <= right) ImGui::SameLine();
  }

  void draw_panel() {
    const PanelLayout layout =
        panel_layout(session.settings().width, session.settings().height, ImGui::GetFontSize());
    ImGui::SetNextWindowPos(ImVec2(layout.x, layout.y), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSizeConstraints(ImVec2(layout.width, 0), ImVec2(layout.width, layout.max_height));
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("skelray view", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextWrapped("%s", session.path().c_str());
    if (!session.error().empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
      ImGui::TextWrapped("%s", session.error().c_str());
      ImGui::PopStyleColor();
    }
    if (!session.warnings().empty() && ImGui::CollapsingHeader(("Warnings (" + std::to_string(session.warnings().size()) + ")").c_str())) {
      for (const std::string& w : session.warnings()) ImGui::TextWrapped("%s", w.c_str());
    }
    ImGui::Text("%d / %d spp, %.1f ms per pass", session.samples(), session.settings().spp, session.last_pass_seconds() * 1e3);
    if (!latencies.empty()) ImGui::Text("input to first image: %.1f ms", latencies.back());
    if (focus_path) {
      ImGui::SetKeyboardFocusHere();
      focus_path = false;
    }
    // Widgets take the panel's width less room for their labels.
    ImGui::PushItemWidth(-4.0f * ImGui::GetFontSize());
    const float load_width = ImGui::CalcTextSize("Load").x + 2 * ImGui::GetStyle().FramePadding.x;
    ImGui::SetNextItemWidth(-load_width - ImGui::GetStyle().ItemSpacing.x);
    const bool entered = ImGui::InputText("##path", path_input, sizeof path_input, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if (ImGui::Button("Load") || entered) load(path_input);
    if (ImGui::Button("Front")) session.set_view(scene::View::kFront), note_input();
    flow("Side");
    if (ImGui::Button("Side")) session.set_view(scene::View::kLeft), note_input();
    flow("Top");
    if (ImGui::Button("Top")) session.set_view(scene::View::kTop), note_input();
    flow("3/4");
    if (ImGui::Button("3/4")) session.set_view(scene::View::kThreeQuarter), note_input();
    flow("Frame");
    if (ImGui::Button("Frame")) session.frame(), note_input();
    flow("Camera");
    if (ImGui::Button("Camera")) print_camera();
    flow("Save");
    if (ImGui::Button("Save")) save(next_save_base(session.path()));
    flow("Labels", ImGui::GetFrameHeight() + ImGui::GetStyle().ItemInnerSpacing.x);
    ImGui::Checkbox("Labels", &state.labels);
    if (!camera_text.empty()) ImGui::TextWrapped("%s", camera_text.c_str());
    if (!message.empty()) ImGui::TextWrapped("%s", message.c_str());

    if (session.has_animation()) {
      ImGui::Separator();
      if (ImGui::Button(state.playing ? "Pause" : "Play")) state.playing = !state.playing;
      ImGui::SameLine();
      float t = float(session.time());
      if (ImGui::SliderFloat("time", &t, float(session.time_start()), float(session.time_end()), "%.3f s"))
        session.set_time(t), note_input();
    }
    if (session.loaded()) {
      ImGui::Separator();
      const skel::Skeleton& sk = session.skeleton();
      const int sel = session.selected();
      if (ImGui::BeginCombo("joint", sel >= 0 ? sk.joints[size_t(sel)].name.c_str() : "(click a box)")) {
        for (size_t j = 0; j < sk.joints.size(); ++j)
          if (ImGui::Selectable(sk.joints[j].name.c_str(), int(j) == sel)) session.select(int(j));
        ImGui::EndCombo();
      }
      if (sel >= 0 && sel < int(sk.joints.size())) {
        const skel::Joint& j = sk.joints[size_t(sel)];
        if (j.parent >= 0) ImGui::Text("parent %s", sk.joints[size_t(j.parent)].name.c_str());
        for (int d = 0; d < skel::kDofCount; ++d) {
          const skel::DofState& s = j.dofs[size_t(d)];
          if (!s.active) continue;
          const double value = session.pose().dofs[size_t(sel)][size_t(d)];
          const bool rot = d < 3;
          const bool unlimited = s.min <= -skel::kUnlimited || s.max >= skel::kUnlimited;
          // Sliders span the limits; an unlimited DOF half a turn either
          // way (a slide one unit).
          const double span = rot ? 3.14159265358979 : 1.0;
          const float lo = float(unlimited ? std::max(s.min, value - span) : s.min);
          const float hi = float(unlimited ? std::min(s.max, value + span) : s.max);
          float v = float(value);
          // The limits inside the slider, not a line each: the panel stays short.
          char format[64];
          if (unlimited) std::snprintf(format, sizeof format, "%%.4f");
          else std::snprintf(format, sizeof format, "%%.4f [%.3g, %.3g]", s.min, s.max);
          ImGui::PushID(d);
          if (ImGui::SliderFloat(dof_name(static_cast<skel::Dof>(d)), &v, lo, hi, format, ImGuiSliderFlags_AlwaysClamp))
            session.set_dof(sel, static_cast<skel::Dof>(d), double(v)), note_input();
          if (unlimited && ImGui::IsItemHovered()) ImGui::SetTooltip("unlimited");
          ImGui::PopID();
        }
      }
    }
    if (ImGui::CollapsingHeader("Keys")) ImGui::TextWrapped("%s", kHelp);
    ImGui::PopItemWidth();
    ImGui::End();
  }

  void draw_labels() {
    // Over the image, under the panel.
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    const skel::Skeleton& sk = session.skeleton();
    // Each label's rectangle (the dot, the name and its shadow), thinned so
    // that none covers another: the selected joint's, then the nearest.
    std::vector<JointLabel> all;
    std::vector<LabelBox> boxes;
    for (const JointLabel& l : session.labels()) {
      if (!state.labels && l.joint != session.selected()) continue;  // the selected joint is always named
      const ImVec2 text = ImGui::CalcTextSize(sk.joints[size_t(l.joint)].name.c_str());
      all.push_back(l);
      boxes.push_back({l.joint, {l.pixel.x - 3.0f, l.pixel.y - 8.0f},
                       {l.pixel.x + 5.0f + text.x, l.pixel.y - 7.0f + std::max(text.y, 11.0f)}, l.depth});
    }
    for (int i : place_labels(boxes, session.selected())) {
      const JointLabel& l = all[size_t(i)];
      const bool sel = l.joint == session.selected();
      const ImVec2 p(l.pixel.x, l.pixel.y);
      dl->AddCircleFilled(p, 2.5f, sel ? IM_COL32(kHighlight[0], kHighlight[1], kHighlight[2], 255) : IM_COL32(255, 255, 255, 220));
      const char* name = sk.joints[size_t(l.joint)].name.c_str();
      dl->AddText(ImVec2(p.x + 5, p.y - 7), IM_COL32(0, 0, 0, 200), name);
      dl->AddText(ImVec2(p.x + 4, p.y - 8), sel ? IM_COL32(kHighlight[0], kHighlight[1], kHighlight[2], 255) : IM_COL32(255, 255, 255, 255), name);
    }
  }

  // Reads back what the window shows (the back buffer just drawn) and
  // writes it as a PNG, top row first.
  void take_screenshot() {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    std::vector<uint8_t> rows(size_t(w) * size_t(h) * 4), flipped(rows.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    for (int y = 0; y < h; ++y)
      std::copy_n(&rows[size_t(h - 1 - y) * size_t(w) * 4], size_t(w) * 4, &flipped[size_t(y) * size_t(w) * 4]);
    for (size_t i = 3; i < flipped.size(); i += 4) flipped[i] = 255;
    if (std::string err = write_display_pixels(state.screenshot, w, h, flipped); !err.empty()) {
      std::fprintf(stderr, "skelray view: error: %s\n", err.c_str());
      exit_code = kExitFailure;
    } else if (!options.quiet) {
      std::fprintf(stderr, "skelray view: screenshot %s (%dx%d, %d spp)\n", state.screenshot.c_str(), w, h, session.samples());
    }
    state.screenshot.clear();
  }

  // The image under the panel and the labels, drawn into the back buffer.
  void draw() {
    const int w = session.settings().width, h = session.settings().height;
    ImGui::GetBackgroundDrawList()->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture)), ImVec2(0, 0),
                                             ImVec2(float(w), float(h)));
    if (session.loaded() && (state.labels || session.selected() >= 0)) draw_labels();
    ImGui::Render();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    glViewport(0, 0, fw, fh);
    glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
  }

  void upload() {
    uploaded_version = session.display_version();
    const int w = session.settings().width, h = session.settings().height;
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, session.display().data());
  }

  int run() {
    const int w = options.settings.width, h = options.settings.height;
    window = glfwCreateWindow(w, h, ("skelray view: " + options.files.front()).c_str(), nullptr, nullptr);
    if (!window) {
      std::fprintf(stderr, "skelray view: error: cannot open a %dx%d OpenGL window\n", w, h);
      return kExitFailure;
    }
    glfwMakeContextCurrent(window);
    pin_gl_drivers();
    glfwSwapInterval(0);
    glfwSetWindowUserPointer(window, this);
    glfwSetDropCallback(window, [](GLFWwindow* win, int count, const char** paths) {
      App* app = static_cast<App*>(glfwGetWindowUserPointer(win));
      for (int i = 0; i < count; ++i) app->dropped.emplace_back(paths[i]);
    });
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the working folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL2_Init();
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    std::snprintf(path_input, sizeof path_input, "%s", session.path().c_str());

    auto last_check = Clock::now();
    auto last_tick = Clock::now();
    const bool screenshot_mode = !options.screenshot.empty();
    while (!state.quit && !glfwWindowShouldClose(window)) {
      const bool busy = !session.converged() || state.playing || next_command < script.size() || latency_pending;
      if (busy) glfwPollEvents();
      else glfwWaitEventsTimeout(0.25);
      const auto now = Clock::now();
      for (const std::string& p : std::exchange(dropped, {})) load(p);
      if (now - last_check > std::chrono::milliseconds(300)) {
        last_check = now;
        if (session.reload_if_changed()) {
          message = session.error().empty() ? "reloaded " + session.path() : "kept the last good skeleton";
          if (!session.error().empty()) std::fprintf(stderr, "%s\n", session.error().c_str());
          note_input();
        }
      }
      // Playing moves the clock on only once the pose shown has had a full
      // pass (every pixel a sample at full size), so that a played frame is
      // a rendered image and not just the preview, and so that passes, which
      // `wait` counts, go on while playing; a slow scene drops frames. A
      // screenshot the script asked for holds the clock until it is taken.
      if (state.playing && session.has_animation() && shown_in_full() && state.screenshot.empty()) {
        double t = session.time() + std::chrono::duration<double>(now - last_tick).count();
        if (t > session.time_end()) t = session.time_start();
        session.set_time(t);
        last_tick = now;
      }
      if (!state.playing) last_tick = now;
      run_script();
      if (state.quit) break;
      // A resized window renders at its new size (in window units, so a
      // HiDPI screen does not quadruple the work).
      int ww = 0, wh = 0;
      glfwGetWindowSize(window, &ww, &wh);
      if (ww >= 16 && wh >= 16 && (ww != session.settings().width || wh != session.settings().height)) {
        session.resize(ww, wh);
        glBindTexture(GL_TEXTURE_2D, texture);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, ww, wh, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        note_input();
      }
      // Input first, then the pass it asks for, then the frame: a change
      // is on screen in the same turn of the loop.
      ImGui_ImplOpenGL2_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      handle_mouse();
      handle_keys();
      if (state.ui) draw_panel();
      const bool was_restart = session.restarting();
      const int before = session.samples();
      const bool rendered = session.step();
      if (session.display_version() != uploaded_version) upload();
      if (session.samples() > before) {
        // A sweep over the whole image finished: one progressive pass.
        ++passes;
        if (state.wait_passes > 0) --state.wait_passes;
      }
      if (state.wait_passes > 0 && session.converged()) state.wait_passes = 0;
      draw();
      glFinish();
      if (rendered && was_restart && latency_pending) {
        latencies.push_back(std::chrono::duration<double, std::milli>(Clock::now() - input_time).count());
        latency_pending = false;
      }
      // A screenshot shows a rendered image: it waits for a full pass of
      // what is on screen, never the preview.
      if (!state.screenshot.empty() && shown_in_full()) take_screenshot();
      if (screenshot_mode && (passes >= options.after || session.converged()) && shown_in_full() &&
          next_command >= script.size() && !latency_pending) {
        state.screenshot = options.screenshot;
        take_screenshot();
        state.quit = true;
      }
      glfwSwapBuffers(window);
      started = true;
    }
    report_latency();
    glDeleteTextures(1, &texture);
    ImGui_ImplOpenGL2_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    return exit_code;
  }

  void report_latency() const {
    if (options.quiet || latencies.empty()) return;
    std::vector<double> v = latencies;
    std::sort(v.begin(), v.end());
    std::fprintf(stderr, "skelray view: input to first image: median %.1f ms, max %.1f ms over %zu inputs\n",
                 v[v.size() / 2], v.back(), v.size());
  }
};

}  // namespace

int run_view(const ViewOptions& o) {
  if (o.files.empty()) {
    std::fprintf(stderr, "skelray view: error: expected a .skel file\n");
    return kExitBadInput;
  }
  App app(o);
  if (std::string err = app.session.check_settings(); !err.empty()) {
    std::fprintf(stderr, "skelray view: error: %s\n", err.c_str());
    return kExitBadInput;
  }
  if (o.after < 0) {
    std::fprintf(stderr, "skelray view: error: --after must be 0 or more passes\n");
    return kExitBadInput;
  }
  if (!o.screenshot.empty() && image_kind_for(o.screenshot) != ImageKind::kDisplay) {
    std::fprintf(stderr, "skelray view: error: --screenshot expects a .png or .tif file, found '%s'\n", o.screenshot.c_str());
    return kExitBadInput;
  }
  if (!o.script.empty()) {
    // Read as every input is: a FIFO or a device is refused, not waited on.
    std::string text;
    skel::Diagnostics diag;
    if (!skel::read_text_file(o.script, text, diag)) {
      std::fprintf(stderr, "%s\n", skel::format_diagnostic(diag.errors.front()).c_str());
      return kExitBadInput;
    }
    std::optional<std::vector<ScriptCommand>> script = parse_view_script(text, o.script, diag);
    if (!script) {
      std::fprintf(stderr, "%s\n", skel::format_diagnostic(diag.errors.front()).c_str());
      return kExitBadInput;
    }
    app.script = std::move(*script);
  }
  // The first file must load: there is no last good skeleton to keep.
  if (!app.session.load(o.files.front())) {
    std::fprintf(stderr, "%s\n", app.session.error().c_str());
    return kExitBadInput;
  }
  for (const std::string& w : app.session.warnings()) std::fprintf(stderr, "%s\n", w.c_str());
  if (!glfwInit()) {
    std::fprintf(stderr, "skelray view: error: cannot open a window (no display? set DISPLAY, or run under xvfb-run)\n");
    return kExitFailure;
  }
  const int rc = app.run();
  glfwTerminate();
  return rc;
}

}  // namespace tracer
