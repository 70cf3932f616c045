// `skelray submit`: a sequence checked as `render` would check it, then rendered on Slurm as a job array and an assembly job.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tracer/cli/commands.h"
#include "tracer/job/render_job.h"
#include "tracer/output/atomic_file.h"
#include "tracer/sequence/farm.h"
#include "tracer/sequence/frame_pattern.h"

extern char** environ;

namespace tracer {
namespace {

namespace fs = std::filesystem;

int bad_input(const std::string& message) { return command_error("submit", kExitBadInput, message); }

int failure(const std::string& message) { return command_error("submit", kExitFailure, message); }

// The executable `name` in a folder of $PATH, or "".
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  const std::string folders = path;
  size_t from = 0;
  for (;;) {
    const size_t colon = folders.find(':', from);
    std::string folder = folders.substr(from, colon == std::string::npos ? std::string::npos : colon - from);
    if (folder.empty()) folder = ".";
    const std::string candidate = folder + "/" + name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string::npos) return {};
    from = colon + 1;
  }
}

struct ProcessResult {
  int exit_code = -1;  // 128 + the signal if killed; -1 if it did not start
  std::string out;
  std::string err;
};

// Runs `argv` (the program found on $PATH) with stdin from /dev/null, its
// stdout and stderr captured.
ProcessResult run_process(const std::vector<std::string>& argv) {
  ProcessResult r;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return r;
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]), ::close(out_pipe[1]);
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = ::posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (spawned != 0) {
    ::close(out_pipe[0]), ::close(err_pipe[0]);
    r.err = argv[0] + ": " + std::strerror(spawned);
    return r;
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, size_t(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
  return r;
}

// `text` without its trailing newlines, its lines joined by "; ".
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  for (char& c : text)
    if (c == '\n') c = ';';
  return text;
}

// A job name from the output's file name: "turn/humanoid.####.exr" gives
// "humanoid"; "skelray" where nothing is left.
std::string default_job_name(const std::string& output) {
  std::string name = fs::path(output).filename().string();
  if (const size_t dot = name.rfind('.'); dot != std::string::npos && dot > 0) name.resize(dot);
  std::string out;
  for (char c : name) {
    if (c == '#' || c == '%') break;
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ? c : '_';
  }
  while (!out.empty() && (out.back() == '.' || out.back() == '_' || out.back() == '-')) out.pop_back();
  return out.empty() ? "skelray" : out;
}

// The submission's folder: OUTDIR/.skelray-farm/NAME-0001, the first
// number free. With `create` it is made (exclusively, so two submits never
// share one); "" and `error` set if it cannot be.
std::string submission_folder(const fs::path& outdir, const std::string& name, bool create, std::string& error) {
  const fs::path farm = outdir / ".skelray-farm";
  std::error_code ec;
  if (create) {
    fs::create_directories(farm, ec);
    if (ec) {
      error = "cannot create '" + farm.string() + "': " + ec.message();
      return {};
    }
  }
  for (int n = 1; n <= 99999; ++n) {
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "-%04d", n);
    const fs::path folder = farm / (name + suffix);
    if (!create) {
      if (!fs::exists(folder, ec)) return folder.string();
      continue;
    }
    if (fs::create_directory(folder, ec)) return folder.string();
    if (ec) {
      error = "cannot create '" + folder.string() + "': " + ec.message();
      return {};
    }
  }
  error = "no free submission folder under '" + farm.string() + "'";
  return {};
}

// The last `count` lines of the file at `path`.
std::string last_lines(const std::string& path, int count) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
    if (int(lines.size()) > count) lines.erase(lines.begin());
  }
  std::string s;
  for (const std::string& l : lines) s += "  " + l + "\n";
  return s;
}

// What `scontrol show job -o ID` says now; false if it could not say.
bool query_job(const std::string& id, std::vector<SlurmJobRecord>& records, std::string& why) {
  const ProcessResult r = run_process({"scontrol", "show", "job", "-o", id});
  if (r.exit_code != 0) {
    why = one_line(r.err.empty() ? r.out : r.err);
    return false;
  }
  records = parse_scontrol_jobs(r.out);
  return true;
}

// --wait: polls the array and the assembly until the assembly has ended,
// printing each task's end as it comes; kExitOk if the assembly completed.
int wait_for(const FarmJob& farm, const std::string& array_id, const std::string& assembly_id) {
  std::set<std::string> reported;
  std::vector<std::string> failed_tasks;
  SlurmJobRecord assembly;
  std::string why;
  auto report_tasks = [&](const std::vector<SlurmJobRecord>& tasks) {
    for (const SlurmJobRecord& t : tasks) {
      if (t.task.empty() || !slurm_state_final(t.state) || !reported.insert(t.task).second) continue;
      if (t.state == "COMPLETED") {
        std::fprintf(stderr, "skelray submit: task %s/%d of job %s completed\n", t.task.c_str(), farm.tasks,
                     array_id.c_str());
      } else {
        failed_tasks.push_back(t.task);
        const std::string log = farm_task_log(farm, t.task);
        const std::string reason = t.reason.empty() || t.reason == "None" ? "" : ", " + t.reason;
        std::fprintf(stderr, "skelray submit: task %s/%d of job %s %s (exit %s%s); log: %s\n", t.task.c_str(),
                     farm.tasks, array_id.c_str(), t.state.c_str(), t.exit_code.c_str(), reason.c_str(), log.c_str());
      }
    }
  };
  // A busy controller may not answer for a while: give up after a minute of silence.
  int unanswered = 0;
  for (;; std::this_thread::sleep_for(std::chrono::seconds(1))) {
    std::vector<SlurmJobRecord> tasks, assembled;
    if (query_job(array_id, tasks, why)) report_tasks(tasks);
    if (!query_job(assembly_id, assembled, why)) {
      if (++unanswered < 60) continue;
      return failure("cannot follow job " + assembly_id + ": " + why);
    }
    unanswered = 0;
    if (!assembled.empty() && slurm_state_final(assembled.front().state)) {
      assembly = assembled.front();
      // The tasks that ended since the last look.
      if (query_job(array_id, tasks, why)) report_tasks(tasks);
      break;
    }
  }
  if (assembly.state == "COMPLETED") {
    std::fprintf(stderr, "skelray submit: job %s completed: every frame of the sequence is whole\n",
                 assembly_id.c_str());
    return kExitOk;
  }
  std::string message = "the assembly job " + assembly_id + " " + assembly.state + " (exit " + assembly.exit_code +
                        (assembly.reason.empty() || assembly.reason == "None" ? "" : ", " + assembly.reason) + ")";
  if (!failed_tasks.empty()) {
    std::sort(failed_tasks.begin(), failed_tasks.end(),
              [](const std::string& a, const std::string& b) { return std::stoll(a) < std::stoll(b); });
    message += failed_tasks.size() == 1 ? " after task " : " after tasks ";
    for (size_t i = 0; i < failed_tasks.size(); ++i) message += (i ? ", " : "") + failed_tasks[i];
    message += " of job " + array_id + " ended without completing; submit again to render what is missing";
    return failure(message);
  }
  message += "; log: " + farm_assembly_log(farm);
  const std::string tail = last_lines(farm_assembly_log(farm), 8);
  std::fprintf(stderr, "skelray submit: error: %s\n%s", message.c_str(), tail.c_str());
  return kExitFailure;
}

bool has_option(const std::vector<std::string>& words, const std::string& option) {
  for (const std::string& w : words)
    if (w == option || w.rfind(option + "=", 0) == 0) return true;
  return false;
}

}  // namespace

int run_submit(const SubmitOptions& o, const RenderOptions& render) {
  // The submit's own options.
  if (o.engine != "slurm") return bad_input("--engine expects slurm, found '" + o.engine + "'");
  if (o.frames_per_task < 1)
    return bad_input("--frames-per-task expects a whole number of at least 1, found " + std::to_string(o.frames_per_task));
  if (o.cpus_per_task < 0)
    return bad_input("--cpus-per-task expects a whole number of at least 1, found " + std::to_string(o.cpus_per_task));
  if (!o.partition.empty())
    if (std::string err = check_slurm_word("--partition", o.partition); !err.empty()) return bad_input(err);
  if (!o.time.empty())
    if (std::string err = check_slurm_time(o.time); !err.empty()) return bad_input("--time " + err);
  if (!o.job_name.empty())
    if (std::string err = check_slurm_word("--job-name", o.job_name); !err.empty()) return bad_input(err);
  for (const char* own : {"--chunk", "--assemble"})
    if (has_option(o.render_args, own))
      return bad_input(std::string(own) + " is submit's to give (each task gets its chunk, the assembly --assemble); "
                                          "leave it out of the render's arguments");

  // The render, checked as `render` checks it, up to its frames.
  RenderJob job;
  if (std::string err = make_render_job(render, job); !err.empty()) return bad_input(err);
  if (!has_frame_pattern(job.output))
    return bad_input("the output '" + job.output +
                     "' has no frame pattern (a run of #, or %04d): a farm renders a sequence, one file a frame");
  if (!o.dry_run)
    for (const char* program : {"sbatch", "scontrol", "scancel"})
      if (find_on_path(program).empty())
        return bad_input(std::string("no '") + program +
                         "' on the PATH: submit runs on a Slurm submit host (or use --dry-run to see the scripts)");
  LoadReport report;
  const std::optional<RenderInputs> inputs = load_render_inputs(job, report);
  print_report(report);
  if (!inputs) return kExitBadInput;
  int code = kExitOk;
  const std::optional<FrameList> frames = list_frames(job, *inputs, code);
  if (!frames) return code;

  FarmJob farm;
  std::error_code ec;
  farm.binary = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) return failure("cannot find this program's path (/proc/self/exe): " + ec.message());
  farm.workdir = fs::current_path(ec).string();
  if (ec) return failure("cannot read the current folder: " + ec.message());
  farm.render_args = o.render_args;
  farm.name = o.job_name.empty() ? default_job_name(job.output) : o.job_name;
  farm.frames = int(frames->numbers.size());
  farm.tasks = farm_task_count(farm.frames, o.frames_per_task);
  farm.partition = o.partition;
  farm.time = o.time;
  farm.cpus_per_task = o.cpus_per_task;
  fs::path outdir = fs::absolute(fs::path(job.output), ec).parent_path();
  for (const auto& [what, path] : {std::pair<const char*, std::string>{"the program's path", farm.binary},
                                   {"the current folder", farm.workdir},
                                   {"the output folder", outdir.string()}})
    if (std::string err = check_farm_path(what, path); !err.empty()) return bad_input(err);
  std::string error;
  if (!o.dry_run) {
    fs::create_directories(outdir, ec);
    if (ec) return failure("cannot create the output folder '" + outdir.string() + "': " + ec.message());
  }
  farm.folder = submission_folder(outdir, farm.name, !o.dry_run, error);
  if (farm.folder.empty()) return failure(error);

  const std::string frame_list = std::to_string(farm.frames) + " frame" + (farm.frames == 1 ? "" : "s") + " (" +
                                 std::to_string(frames->numbers.front()) + " to " + std::to_string(frames->numbers.back()) +
                                 ")";
  const std::string array_script = farm.folder + "/render.sbatch";
  const std::string assembly_script = farm.folder + "/assemble.sbatch";
  if (o.dry_run) {
    std::printf("# %s: %s in %d task%s (sbatch --parsable %s)\n%s\n", array_script.c_str(), frame_list.c_str(),
                farm.tasks, farm.tasks == 1 ? "" : "s", array_script.c_str(), farm_array_script(farm).c_str());
    std::printf("# %s: after the array (sbatch --parsable %s)\n%s", assembly_script.c_str(), assembly_script.c_str(),
                farm_assembly_script(farm, "ARRAY_JOB_ID").c_str());
    std::printf("# dry run: nothing written, nothing submitted\n");
    return kExitOk;
  }

  if (std::string err = write_file_atomically(array_script, farm_array_script(farm)); !err.empty()) {
    fs::remove_all(farm.folder, ec);
    return failure(err);
  }
  const ProcessResult array = run_process({"sbatch", "--parsable", array_script});
  const std::string array_id = parse_sbatch_job_id(array.out);
  if (array.exit_code != 0 || array_id.empty()) {
    fs::remove_all(farm.folder, ec);
    return failure("sbatch refused the job array, nothing was submitted: " +
                   one_line(array.err.empty() ? array.out : array.err));
  }
  std::printf("skelray submit: job %s renders %s in %d task%s; logs: %s/task-K.log\n", array_id.c_str(),
              frame_list.c_str(), farm.tasks, farm.tasks == 1 ? "" : "s", farm.folder.c_str());
  std::fflush(stdout);

  std::string assembly_id;
  std::string err = write_file_atomically(assembly_script, farm_assembly_script(farm, array_id));
  if (err.empty()) {
    const ProcessResult assembly = run_process({"sbatch", "--parsable", assembly_script});
    assembly_id = parse_sbatch_job_id(assembly.out);
    if (assembly.exit_code != 0 || assembly_id.empty())
      err = "sbatch refused the assembly job: " + one_line(assembly.err.empty() ? assembly.out : assembly.err);
  }
  if (!err.empty()) {
    // All or nothing: an array without its assembly is taken back.
    const ProcessResult cancel = run_process({"scancel", array_id});
    return failure(err + (cancel.exit_code == 0 ? "; job " + array_id + " cancelled"
                                                : "; cancelling job " + array_id + " failed too: " + one_line(cancel.err)));
  }
  std::printf("skelray submit: job %s checks every frame after job %s; log: %s\n", assembly_id.c_str(),
              array_id.c_str(), farm_assembly_log(farm).c_str());
  std::fflush(stdout);
  if (!o.wait) return kExitOk;
  return wait_for(farm, array_id, assembly_id);
}

}  // namespace tracer
