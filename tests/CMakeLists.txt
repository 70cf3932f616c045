find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per source file, each test registered with CTest.
# More sources may follow the first; PROPERTIES go to every test of it.
function(skelray_test name source)
  cmake_parse_arguments(PARSE_ARGV 2 ARG "" "" "PROPERTIES")
  add_executable(${name} ${source} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE tracer GTest::gtest GTest::gtest_main PkgConfig::OIIO)
  target_compile_definitions(${name} PRIVATE
    SKELRAY_DATA_DIR="${SKELRAY_DATA_DIR}"
    SKELRAY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SKELRAY_BINARY="$<TARGET_FILE:skelray>")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES ${ARG_PROPERTIES})
endfunction()

skelray_test(text_lexer_test skel/text_lexer_test.cpp)
skelray_test(parser_support_test skel/parser_support_test.cpp)
skelray_test(skel_parser_test skel/skel_parser_test.cpp)
skelray_test(skeleton_test skel/skeleton_test.cpp)
skelray_test(pose_test skel/pose_test.cpp)
skelray_test(forward_kinematics_test skel/forward_kinematics_test.cpp)
skelray_test(drawn_shape_test skel/drawn_shape_test.cpp)
skelray_test(animation_test skel/animation_test.cpp)
skelray_test(bvh_parser_test skel/bvh_parser_test.cpp)
skelray_test(skin_test skel/skin_test.cpp)
skelray_test(fuzz_regression_test skel/fuzz_regression_test.cpp)
skelray_test(camera_test scene/camera_test.cpp)
skelray_test(embree_scene_test scene/embree_scene_test.cpp)
skelray_test(skin_surface_test scene/skin_surface_test.cpp)
skelray_test(materials_test scene/materials_test.cpp)
skelray_test(texture_test tracer/texture_test.cpp)
skelray_test(sampler_test tracer/sampler_test.cpp)
skelray_test(image_output_test tracer/image_output_test.cpp)
skelray_test(skelray_cli_test tracer/skelray_cli_test.cpp)
skelray_test(look_test tracer/look_test.cpp)
add_dependencies(look_test skelray)
# The end-to-end tests run the program.
add_dependencies(skelray_cli_test skelray)
skelray_test(exr_layers_test tracer/exr_layers_test.cpp)
add_dependencies(exr_layers_test skelray)
skelray_test(sequence_test tracer/sequence_test.cpp)
add_dependencies(sequence_test skelray)
# Farm-scale sequences: --chunk, --assemble, JSON progress, the write pipeline (issue 17).
skelray_test(chunk_test tracer/chunk_test.cpp)
target_link_libraries(chunk_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(chunk_test skelray)
skelray_test(follow_camera_test tracer/follow_camera_test.cpp)
add_dependencies(follow_camera_test skelray)
skelray_test(skin_render_test tracer/skin_render_test.cpp)
add_dependencies(skin_render_test skelray)
skelray_test(adaptive_test tracer/adaptive_test.cpp)
skelray_test(bounces_test tracer/bounces_test.cpp)
skelray_test(sky_sampling_test tracer/sky_sampling_test.cpp)
# The environment map's importance sampling, and its MIS with the cosine sky rays (issue 18).
skelray_test(env_sampling_test tracer/env_sampling_test.cpp)
# The denoiser against hand-made images (issue 18).
skelray_test(denoise_test tracer/denoise_test.cpp)
# --denoise through the render, the EXR and the command line.
skelray_test(denoise_render_test tracer/denoise_render_test.cpp)
add_dependencies(denoise_render_test skelray)
add_dependencies(bounces_test skelray)
add_dependencies(adaptive_test skelray)
skelray_test(malformed_input_test tracer/malformed_input_test.cpp)
add_dependencies(malformed_input_test skelray)
skelray_test(hostile_numbers_test tracer/hostile_numbers_test.cpp)
add_dependencies(hostile_numbers_test skelray)
# What each joint draws: orient, bones for box-less files (issue 15).
skelray_test(joint_shape_test tracer/joint_shape_test.cpp)
target_link_libraries(joint_shape_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(joint_shape_test skelray)
# BVH files on the command line: info, sequences at the file's rate, refusals.
skelray_test(bvh_cli_test tracer/bvh_cli_test.cpp)
target_link_libraries(bvh_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(bvh_cli_test skelray)
skelray_test(generate_test tracer/generate_test.cpp)
add_dependencies(generate_test skelray)
skelray_test(viewer_test tracer/viewer_test.cpp)
add_dependencies(viewer_test skelray)
# View scripts parsed and run on a session, without a window.
skelray_test(view_script_test tracer/view_script_test.cpp)
add_dependencies(view_script_test skelray)
# `skelray view` in a window of a virtual X server (xvfb-run, Mesa's software OpenGL).
skelray_test(view_test tracer/view_test.cpp)
add_dependencies(view_test skelray)
# Writes that lose nothing: full disks, planted links, resumed and shared sequences.
skelray_test(hostile_output_test tracer/hostile_output_test.cpp)
add_dependencies(hostile_output_test skelray)
# FIFOs, devices and oversized images as input; provenance when inputs change.
skelray_test(hostile_input_test tracer/hostile_input_test.cpp)
add_dependencies(hostile_input_test skelray)
# Mistyped options, files of the wrong format, empty files, help, contact sheets.
skelray_test(rough_edges_test tracer/rough_edges_test.cpp)
add_dependencies(rough_edges_test skelray)
# skelray's EXRs in Blender's compositor (skipped where no `blender` runs).
skelray_test(blender_exr_test tracer/blender_exr_test.cpp)
add_dependencies(blender_exr_test skelray)
target_compile_definitions(blender_exr_test PRIVATE
  SKELRAY_BLENDER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tracer/blender_exr_layers.py")
# `skelray export`'s glTF files in Blender's glTF importer (skipped where no `blender` runs).
skelray_test(blender_gltf_test tracer/blender_gltf_test.cpp)
target_link_libraries(blender_gltf_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(blender_gltf_test skelray)
target_compile_definitions(blender_gltf_test PRIVATE
  SKELRAY_BLENDER_GLTF_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tracer/blender_gltf.py")
# `render --camera-chan` in Blender's .chan importer against the EXRs' worldToCamera (skipped where no `blender` runs).
skelray_test(blender_chan_test tracer/blender_chan_test.cpp)
target_link_libraries(blender_chan_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(blender_chan_test skelray)
target_compile_definitions(blender_chan_test PRIVATE
  SKELRAY_BLENDER_CHAN_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tracer/blender_chan.py")
# The glTF document in process: accessors, buffer views, skins, animation (tinygltf reads it back).
skelray_test(gltf_export_test tracer/gltf_export_test.cpp)
add_dependencies(gltf_export_test skelray)
# The real BVH files through Blender's BVH importer (skipped where no `blender` runs).
skelray_test(blender_bvh_test tracer/blender_bvh_test.cpp)
add_dependencies(blender_bvh_test skelray)
target_link_libraries(blender_bvh_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(blender_bvh_test PRIVATE
  SKELRAY_BLENDER_BVH_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tracer/blender_bvh_heads.py")
# Frames read back for showing (straight alpha, the display transform), and
# contact sheets of them.
skelray_test(display_frame_test tracer/display_frame_test.cpp)
# Movies (MP4, WebM, GIF) through FFmpeg's libraries, checked with ffprobe
# and ffmpeg (skipped where they are missing).
skelray_test(movie_test tracer/movie_test.cpp)
add_dependencies(movie_test skelray)
# `skelray submit` on a real single-node Slurm: the fixture starts
# scripts/slurm_cluster.sh in SLURM_DIR (or $SKELRAY_SLURM_DIR; .ci/run
# starts one there first and the fixture leaves it) and stops what it
# started; the farm tests share it one at a time.
set(SKELRAY_SLURM_DIR "${CMAKE_BINARY_DIR}/slurm-cluster")
add_test(NAME slurm_cluster_start
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tracer/slurm_fixture.sh" setup "${SKELRAY_SLURM_DIR}")
add_test(NAME slurm_cluster_stop
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tracer/slurm_fixture.sh" cleanup "${SKELRAY_SLURM_DIR}")
set_tests_properties(slurm_cluster_start PROPERTIES FIXTURES_SETUP slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 120)
set_tests_properties(slurm_cluster_stop PROPERTIES FIXTURES_CLEANUP slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 60)
skelray_test(farm_test tracer/farm_test.cpp
  PROPERTIES FIXTURES_REQUIRED slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 600)
target_compile_definitions(farm_test PRIVATE SKELRAY_SLURM_DIR="${SKELRAY_SLURM_DIR}")
add_dependencies(farm_test skelray)
