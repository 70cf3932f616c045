# The tracer layer, by group (ARCHITECTURE.md): the render kernel, its
# outputs, sequences, the render job with the look and the input loaders,
# the commands, and the view's window-free state.
add_library(tracer STATIC
  kernel/hash.cpp
  kernel/memory_size.cpp
  kernel/sampler.cpp
  kernel/render.cpp
  kernel/denoise.cpp
  kernel/env_sampling.cpp
  kernel/texture.cpp
  output/atomic_file.cpp
  output/image_output.cpp
  output/media.cpp
  output/exr_layers.cpp
  output/exr_camera.cpp
  output/camera_chan.cpp
  output/cryptomatte.cpp
  output/contact_sheet.cpp
  output/json_text.cpp
  output/gltf_export.cpp
  output/gltf_library.cpp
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
  cli/bench_support.cpp
  cli/generate.cpp
  cli/generate_command.cpp
  cli/movie_command.cpp
  cli/export_command.cpp
  cli/scale_bench.cpp
  cli/env_bench.cpp
  view/viewer.cpp
  view/view_script.cpp
  view/view_script_run.cpp
)
target_link_libraries(tracer PUBLIC scene TBB::tbb PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# The headers only (OpenImageIO's types appear in no tracer header the
# program compiles against, but exr_write.h and the module's files use them).
target_include_directories(tracer SYSTEM PRIVATE ${OIIO_INCLUDE_DIRS} ${FFMPEG_INCLUDE_DIRS})
# tinygltf (`skelray export`): header-only, compiled once in output/gltf_library.cpp.
target_include_directories(tracer SYSTEM PUBLIC ${TINYGLTF_INCLUDE_DIR})
target_compile_definitions(tracer PRIVATE SKELRAY_MEDIA_MODULE="$<TARGET_FILE:skelray_media>")

# The media module (output/media.h): everything that links OpenImageIO or FFmpeg,
# loaded with dlopen on first use, so processes that never touch an image
# file (info, a refused render, the view until it saves) skip loading its
# ~250 libraries, and a render loads it beside its first frame. Its files
# and the pure ones they call are compiled again here, position-
# independent, and every symbol but the table is local to the module.
add_library(skelray_media MODULE
  kernel/texture_load.cpp
  output/image_files.cpp
  output/exr_write.cpp
  output/contact_sheet_write.cpp
  output/display_frame.cpp
  output/movie.cpp
  output/media_module.cpp
  # what they call
  kernel/texture.cpp
  kernel/sampler.cpp
  kernel/hash.cpp
  kernel/memory_size.cpp
  output/image_output.cpp
  output/exr_layers.cpp
  output/contact_sheet.cpp
  output/atomic_file.cpp
  output/cryptomatte.cpp
  output/json_text.cpp
)
target_include_directories(skelray_media PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(skelray_media PRIVATE skel PkgConfig::OIIO OpenEXR::OpenEXRCore PkgConfig::FFMPEG glm::glm skelray_warnings)
target_compile_options(skelray_media PRIVATE -fno-math-errno -ffp-contract=off)
target_link_options(skelray_media PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/output/media_module.map")
if(NOT SKELRAY_SANITIZE)
  # (Sanitizer runtimes come with the program, so only a plain build can
  # insist that the module resolves everything itself.)
  target_link_options(skelray_media PRIVATE "LINKER:--no-undefined")
endif()
add_dependencies(tracer skelray_media)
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
