#!/usr/bin/env bash
# Renders skelray's reference set into a folder, so that a change meant to
# keep behaviour (a refactoring) can be shown to keep every pixel:
#
#   scripts/reference_renders.sh BEFORE/skelray /tmp/refs-before
#   scripts/reference_renders.sh build/tracer/skelray /tmp/refs-after
#   scripts/reference_renders.sh --compare /tmp/refs-before /tmp/refs-after
#
# The set covers stills (PNG and EXR with every layer), a turntable and a
# camera-path sequence with a contact sheet, a skin, an animation still and
# a motion-blurred walk, --follow, adaptive sampling, bounces, the materials,
# colour modes, lights, tone curves, filters, an environment map, bones,
# --pose, `info --json`, and the view's save (under xvfb-run where present).
# The comparison is byte for byte, but for the EXR headers' renderTime,
# which measures the run: pixels are compared with idiff, headers with
# exrheader less that line.
set -euo pipefail

if [[ "${1:-}" == "--compare" ]]; then
  a=$2 b=$3 bad=0 n=0
  for f in "$a"/*; do
    name=$(basename "$f")
    n=$((n + 1))
    if [[ ! -e "$b/$name" ]]; then echo "missing in $b: $name"; bad=1; continue; fi
    if [[ "$name" == *.exr ]]; then
      if ! idiff -q -fail 0 -failpercent 0 -warn 0 "$f" "$b/$name" > /dev/null 2>&1 &&
         ! cmp -s "$f" "$b/$name"; then
        echo "pixels differ: $name"; bad=1
      fi
      if ! diff <(exrheader "$f" | grep -v -e renderTime -e '^file ') \
                <(exrheader "$b/$name" | grep -v -e renderTime -e '^file ') > /dev/null; then
        echo "header differs: $name"; bad=1
      fi
    elif ! cmp -s "$f" "$b/$name"; then
      echo "differs: $name"; bad=1
    fi
  done
  for f in "$b"/*; do [[ -e "$a/$(basename "$f")" ]] || { echo "extra in $b: $(basename "$f")"; bad=1; }; done
  if [[ $bad == 0 ]]; then echo "reference renders: all $n files identical"; fi
  exit $bad
fi

bin=$(realpath "$1")
out=$(realpath -m "$2")
data=$(realpath "${SKELRAY_DATA_DIR:-$(dirname "$0")/../../shared/data}")
mkdir -p "$out"
# A fixed folder for the generated inputs: their paths are in the EXR headers.
work=/tmp/skelray-reference-inputs
rm -rf "$work"
mkdir -p "$work"
trap 'rm -rf "$work"' EXIT
export SOURCE_DATE_EPOCH=1700000000 TZ=UTC
# Outputs are named relative to the output folder and the binary is run by
# name, so the EXR headers' command lines do not depend on where either is.
mkdir "$work/bin"
ln -s "$bin" "$work/bin/skelray"
export PATH="$work/bin:$PATH"
cd "$out"
r() { skelray render -q "$@"; }
size=(--width 160 --height 96)

# Stills.
r "$data/test.skel" -o "still.png" "${size[@]}"
r "$data/dragon.skel" -o "still.exr" "${size[@]}" --spp 8
r "$data/dragon.skel" -o "still16.png" "${size[@]}" --png-bits 16 --transparent
r "$data/dragon.skel" -o "catcher.exr" "${size[@]}" --ground catcher --aov none --exr-float
r "$data/test.skel" -o "pose.png" "${size[@]}" --pose knee_l.rotx=0.8 --pose '#0.roty=0.3' --view left
r "$data/test.skel" -o "camera.png" "${size[@]}" --camera-pos 2,1.5,4 --look-at 0,0.5,0 --fov 50
r "$data/dragon.skel" -o "clay.png" "${size[@]}" --material clay --lights three-point
r "$data/dragon.skel" -o "normals.exr" "${size[@]}" --material normals --aov N,Z
r "$data/dragon.skel" -o "limits.png" "${size[@]}" --material limits --tonemap filmic --exposure 0.5
r "$data/test.skel" -o "joint.png" "${size[@]}" --colors joint --filter gaussian --filter-width 2
r "$data/test.skel" -o "single.png" "${size[@]}" --color 0.2,0.5,0.8 --tonemap shoulder --filter box
r "$data/test.skel" -o "sun.png" "${size[@]}" --sun-dir 1,2,0.5 --sun-angle 10 --sun-strength 2 --no-ground
r "$data/dragon.skel" -o "adaptive.png" "${size[@]}" --spp 64 --noise 0.05
r "$data/dragon.skel" -o "bounces.exr" "${size[@]}" --bounces 2
r "$data/test.skel" -o "bones.png" "${size[@]}" --joint-shape bones --view top
oiiotool --pattern fill:top=1,0.9,0.8:bottom=0.1,0.2,0.4 64x32 3 -d float -o "$work/sky.exr"
r "$data/test.skel" -o "env.png" "${size[@]}" --env "$work/sky.exr" --env-strength 1.5 --tonemap none

# Skin, animation, motion blur.
r "$data/wasp.skel" -o "skin.exr" "${size[@]}" --skin "$data/wasp.skin" --anim "$data/wasp_walk.anim" --time 0.4
r "$data/wasp.skel" -o "skinboxes.png" "${size[@]}" --skin "$data/wasp.skin" --boxes --material clay
r "$data/tube.skel" -o "tube.png" "${size[@]}" --skin "$data/tube.skin"
r "$data/wasp.skel" -o "blur_####.png" "${size[@]}" --anim "$data/wasp_walk.anim" --shutter 0.5 --frames 0-2 --spp 8
r "$data/wasp.skel" -o "blurskin_####.exr" "${size[@]}" --skin "$data/wasp.skin" --anim "$data/wasp_walk.anim" \
  --shutter 0.5 --frames 3-4 --spp 4
r "$data/wasp.skel" -o "follow_####.png" "${size[@]}" --anim "$data/wasp_walk.anim" --follow --frames 0-24 --frame-step 12 --spp 4

# Sequences.
r "$data/test.skel" -o "turn_####.exr" "${size[@]}" --turntable 4 --spp 4 --contact-sheet "turn_sheet.png"
r "$data/dragon.skel" -o "turnpng_##.png" "${size[@]}" --turntable 3 --elevation 30 --degrees 90 --spp 4
cat > "$work/path.json" << 'EOF'
{"keys": [
  {"frame": 0, "position": [0, 1, 5], "look_at": [0, 0, 0]},
  {"frame": 3, "position": [5, 2, 0], "look_at": [0, 0.5, 0], "fov": 50}
]}
EOF
r "$data/test.skel" -o "path_####.png" "${size[@]}" --camera-path "$work/path.json" --spp 4

# What `info` computes (FK, corners, skinning).
skelray info "$data/test.skel" --json > "info_test.json"
skelray info "$data/wasp.skel" --anim "$data/wasp_walk.anim" --time 0.3 --json > "info_wasp.json"
skelray info "$data/test.skel" --joint-shape bones --json > "info_bones.json"

# The view's save (it needs a display).
if command -v xvfb-run > /dev/null; then
  cat > "$work/view.script" << 'EOF'
orbit 30 10
dof knee_l rotx 0.7
select head
zoom 1.2
save view_save
quit
EOF
  xvfb-run -a -s "-screen 0 1280x1024x24" skelray view "$data/test.skel" --width 160 --height 96 --spp 8 \
    --script "$work/view.script" > /dev/null 2>&1
  cat > "$work/view2.script" << 'EOF'
time 0.5
frame
save view_anim
quit
EOF
  xvfb-run -a -s "-screen 0 1280x1024x24" skelray view "$data/wasp.skel" --skin "$data/wasp.skin" \
    --anim "$data/wasp_walk.anim" --width 160 --height 96 --spp 4 --script "$work/view2.script" > /dev/null 2>&1
fi
echo "reference renders: $(ls "$out" | wc -l) files in $out"
