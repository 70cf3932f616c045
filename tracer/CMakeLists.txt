# The tracer layer, by group (ARCHITECTURE.md): the render kernel, its
# outputs, sequences, the render job with the look and the input loaders,
# the commands, and the view's window-free state.
add_library(tracer STATIC
  kernel/hash.cpp
  kernel/memory_size.cpp
  kernel/sampler.cpp
  kernel/render.cpp
  kernel/texture.cpp
  output/atomic_file.cpp
  output/image_output.cpp
  output/exr_layers.cpp
  output/exr_camera.cpp
  output/cryptomatte.cpp
  output/contact_sheet.cpp
  output/json_text.cpp
  sequence/frame_pattern.cpp
  sequence/camera_path.cpp
  sequence/sequence.cpp
  sequence/follow_camera.cpp
  sequence/progress.cpp
  sequence/farm.cpp
  job/options.cpp
  job/look.cpp
  job/inputs.cpp
  job/render_job.cpp
  cli/cli_suggest.cpp
  cli/info_command.cpp
  cli/render_command.cpp
  cli/submit_command.cpp
  cli/bench_command.cpp
  cli/generate.cpp
  cli/generate_command.cpp
  cli/scale_bench.cpp
  view/viewer.cpp
  view/view_script.cpp
  view/view_script_run.cpp
)
target_link_libraries(tracer PUBLIC scene TBB::tbb PRIVATE PkgConfig::OIIO OpenEXR::OpenEXRCore nlohmann_json::nlohmann_json)
# sqrt without errno has no branch, so the per-lane ray loops vectorise.
target_compile_options(tracer PRIVATE -fno-math-errno -ffp-contract=off)

# The window of `skelray view`: GLFW, OpenGL (only to show the image) and
# Dear ImGui, kept out of the tracer library so tests of the view's state
# and the still renderer need no display.
add_library(view_app STATIC view/view_app.cpp)
target_link_libraries(view_app PUBLIC tracer PRIVATE glfw OpenGL::GL PkgConfig::IMGUI ${CMAKE_DL_LIBS})

add_executable(skelray cli/main.cpp)
target_link_libraries(skelray PRIVATE tracer view_app CLI11::CLI11)
target_compile_definitions(skelray PRIVATE SKELRAY_DATA_DIR="${SKELRAY_DATA_DIR}")

# `cmake --build build --target bench`: the dragon at 1280×720, 16 spp.
add_custom_target(bench
  COMMAND skelray bench "${SKELRAY_DATA_DIR}/dragon.skel"
  DEPENDS skelray
  USES_TERMINAL
  COMMENT "skelray bench: renderer vs plain Embree on dragon.skel")
