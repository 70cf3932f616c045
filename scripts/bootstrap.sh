#!/usr/bin/env bash
# Installs the Debian 12 packages skelray needs (only those missing), then
# configures and builds it (Release) in ./build. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libembree-dev libglm-dev libopenimageio-dev
          libopenexr-dev libtbb-dev libcli11-dev libgtest-dev
          openexr openimageio-tools nlohmann-json3-dev libtinygltf-dev
          libglfw3-dev libgl-dev libimgui-dev
          libavcodec-dev libavformat-dev libswscale-dev libavfilter-dev ffmpeg
          xvfb xauth libgl1-mesa-dri
          blender python3-numpy
          slurm-wlm munge iproute2)
# (libav*-dev: `skelray movie`'s MP4, WebM and GIF, libavfilter for the
# GIF's palette; ffmpeg: movie_test checks the movies with ffprobe and
# ffmpeg, and skips where they are missing;
# xvfb, xauth, libgl1-mesa-dri: `skelray view` and its tests, which run it
# under Xvfb with Mesa's software OpenGL; blender: blender_exr_test loads
# skelray's EXRs in Blender's compositor, headless: about 90 MB and no
# recommended packages of its own; the test skips where it is missing;
# libtinygltf-dev: `skelray export`'s glTF files, through tinygltf used
# header-only (its image code left out, tracer/output/gltf_library.h);
# python3-numpy: Blender's glTF importer needs it (blender_gltf_test imports
# the exported files with it), and Debian's blender does not pull it in;
# slurm-wlm, munge, iproute2: the single-node Slurm of scripts/slurm_cluster.sh
# that the farm tests submit to (`ss` finds it free ports).)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "bootstrap: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
