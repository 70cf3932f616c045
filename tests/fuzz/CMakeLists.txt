# libFuzzer harnesses for the .skel, .anim, .skin and .bvh readers, the camera-path
# JSON and the view scripts (option SKELRAY_FUZZ).
# Needs clang with its compiler-rt (Debian 12: clang libclang-rt-14-dev).
# Configure in a build folder of its own, e.g.
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSKELRAY_FUZZ=ON \
#         -DSKELRAY_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
# and run them with scripts/fuzz.sh.
#
# The `skel` library target is left as it is: the skel sources are compiled a
# second time here, with sanitizers and libFuzzer's coverage instrumentation,
# into an object library that only the harnesses link.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SKELRAY_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "in a separate build folder (found ${CMAKE_CXX_COMPILER_ID})")
endif()

set(SKELRAY_FUZZ_SANITIZERS address,undefined)
set(skelray_fuzz_common_flags -fno-omit-frame-pointer -fno-sanitize-recover=all)

# The library code under test, instrumented (coverage without libFuzzer's main):
# every source of the `skel` target, taken from it so the two lists cannot
# drift apart.
get_target_property(skel_fuzz_sources skel SOURCES)
list(TRANSFORM skel_fuzz_sources PREPEND "${PROJECT_SOURCE_DIR}/skel/")
add_library(skel_fuzz_objs OBJECT ${skel_fuzz_sources})
target_link_libraries(skel_fuzz_objs PUBLIC glm::glm skelray_warnings)
target_compile_options(skel_fuzz_objs PRIVATE
  -fsanitize=${SKELRAY_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link ${skelray_fuzz_common_flags})

# The two tracer parsers, and what they call (view names, DOF names), the
# same way: nlohmann-json is header-only, nothing here needs Embree or TBB.
add_library(tracer_fuzz_objs OBJECT
  ../../scene/camera.cpp
  ../../tracer/sequence/camera_path.cpp
  ../../tracer/job/options.cpp
  ../../tracer/sequence/frame_pattern.cpp
  ../../tracer/view/view_script.cpp
)
target_link_libraries(tracer_fuzz_objs PUBLIC skel_fuzz_objs nlohmann_json::nlohmann_json)
target_compile_options(tracer_fuzz_objs PRIVATE
  -fsanitize=${SKELRAY_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link ${skelray_fuzz_common_flags})

function(skelray_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE skel_fuzz_objs ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,${SKELRAY_FUZZ_SANITIZERS} ${skelray_fuzz_common_flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${SKELRAY_FUZZ_SANITIZERS})
endfunction()

skelray_fuzzer(fuzz_skel fuzz_skel.cpp)
skelray_fuzzer(fuzz_anim fuzz_anim.cpp)
skelray_fuzzer(fuzz_skin fuzz_skin.cpp)
skelray_fuzzer(fuzz_bvh fuzz_bvh.cpp)
skelray_fuzzer(fuzz_camera_path fuzz_camera_path.cpp tracer_fuzz_objs)
skelray_fuzzer(fuzz_view_script fuzz_view_script.cpp tracer_fuzz_objs)
