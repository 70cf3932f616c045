cmake_minimum_required(VERSION 3.22)
project(skelray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SKELRAY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKELRAY_FUZZ "Build the libFuzzer harnesses in tests/fuzz (configure with clang)" OFF)
set(SKELRAY_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined or thread")
set(SKELRAY_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the standard sample files (test.skel, dragon.skel, ...)")

# Dependencies: Debian 12 packages only.
find_package(glm REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
# Camera-path JSON (header-only; replaces a hand-written parser).
find_package(nlohmann_json 3 REQUIRED)
# glTF 2.0 files (`skelray export`): tinygltf, Debian's libtinygltf-dev,
# used header-only (its shared library would bring stb's image code, which
# an export of boxes and a mesh never needs); it parses and writes JSON with
# nlohmann-json above.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
# OpenEXR's core library (OpenImageIO reads and writes through OpenEXR): whether a frame
# on disk is complete, from its chunk table, without decoding its pixels.
find_package(OpenEXR 3 REQUIRED CONFIG)
# Debian's OpenImageIO CMake config needs /usr/include/opencv4 (only there
# with libopencv-dev); its pkg-config file has no such trap.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Movies (`skelray movie`, tracer/output/movie): FFmpeg's libraries, Debian's
# 5.1 (libavcodec-dev, libavformat-dev, libswscale-dev); libavfilter-dev for
# the GIF's palette (palettegen and paletteuse: one palette chosen from
# every frame, with dithering, rather than a quantizer of our own).
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavfilter libavutil)
# `skelray view`: a window (GLFW), OpenGL to show the image, and Dear ImGui
# for its panel (Debian's libimgui-dev: a static library with the GLFW and
# OpenGL 2 backends, found through pkg-config).
find_package(glfw3 3.3 REQUIRED)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

message(STATUS "skelray ${PROJECT_VERSION}: build type ${CMAKE_BUILD_TYPE}")
message(STATUS "  tests:       ${SKELRAY_BUILD_TESTS}")
message(STATUS "  fuzzers:     ${SKELRAY_FUZZ}")
message(STATUS "  sanitizers:  ${SKELRAY_SANITIZE}")
if(SKELRAY_SANITIZE)
  add_compile_options(-fsanitize=${SKELRAY_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SKELRAY_SANITIZE})
endif()
message(STATUS "  sample data: ${SKELRAY_DATA_DIR}")
message(STATUS "  embree ${embree_VERSION}, TBB ${TBB_VERSION}, OpenImageIO ${OIIO_VERSION}")
message(STATUS "  tinygltf: ${TINYGLTF_INCLUDE_DIR}/tiny_gltf.h")
message(STATUS "  libavcodec ${FFMPEG_libavcodec_VERSION}, libavformat ${FFMPEG_libavformat_VERSION}")

# Warnings on for our targets; the source root is the include root
# ("skel/skeleton.h").
add_library(skelray_warnings INTERFACE)
target_compile_options(skelray_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)  # GCC 12 false positives in std::string operator+
target_include_directories(skelray_warnings INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(skel)
add_subdirectory(scene)
add_subdirectory(tracer)

if(SKELRAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SKELRAY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
