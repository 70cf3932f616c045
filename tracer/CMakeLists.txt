add_library(tracer STATIC
  hash.cpp
  sampler.cpp
  cryptomatte.cpp
  json_text.cpp
  frame_pattern.cpp
  camera_path.cpp
  sequence.cpp
  follow_camera.cpp
  contact_sheet.cpp
  render.cpp
  atomic_file.cpp
  image_output.cpp
  look.cpp
  texture.cpp
  exr_layers.cpp
  exr_camera.cpp
  progress.cpp
  options.cpp
  cli_suggest.cpp
  info_command.cpp
  inputs.cpp
  render_job.cpp
  render_command.cpp
  bench_command.cpp
  generate.cpp
  generate_command.cpp
  scale_bench.cpp
  viewer.cpp
  view_script.cpp
  view_script_run.cpp
)
target_link_libraries(tracer PUBLIC scene TBB::tbb PRIVATE PkgConfig::OIIO OpenEXR::OpenEXRCore nlohmann_json::nlohmann_json)
# sqrt without errno has no branch, so the per-lane ray loops vectorise.
target_compile_options(tracer PRIVATE -fno-math-errno -ffp-contract=off)

# The window of `skelray view`: GLFW, OpenGL (only to show the image) and
# Dear ImGui, kept out of the tracer library so tests of the view's state
# and the still renderer need no display.
add_library(view_app STATIC view_app.cpp)
target_link_libraries(view_app PUBLIC tracer PRIVATE glfw OpenGL::GL PkgConfig::IMGUI ${CMAKE_DL_LIBS})

add_executable(skelray main.cpp)
target_link_libraries(skelray PRIVATE tracer view_app CLI11::CLI11)
target_compile_definitions(skelray PRIVATE SKELRAY_DATA_DIR="${SKELRAY_DATA_DIR}")

# `cmake --build build --target bench`: the dragon at 1280×720, 16 spp.
add_custom_target(bench
  COMMAND skelray bench "${SKELRAY_DATA_DIR}/dragon.skel"
  DEPENDS skelray
  USES_TERMINAL
  COMMENT "skelray bench: renderer vs plain Embree on dragon.skel")
