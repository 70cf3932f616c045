#!/usr/bin/env bash
# skelray against Blender's Cycles on the same scene (issue #7's yardstick):
# the boxes of a skeleton, a ground, a hard sun and a uniform sky, direct
# light only, at the same size, camera and samples, on the same threads, and
# by default the same pixel filter (Cycles' Blackman-Harris, 1.5 px wide).
#
#   scripts/cycles_compare.sh [FILE.skel] [SPP]     (default dragon.skel, 64)
#   DENOISE=1 scripts/cycles_compare.sh ...          (skelray with --denoise)
#
# Needs Debian's blender (apt-get install blender: Cycles 3.4, also built on
# Embree) and openimageio-tools. Prints, for both renderers, the render time
# at SPP samples and the noise: the RMS difference of two renders with
# different seeds over sqrt(2) (the noise of one), relative to the image's
# mean, so neither needs a converged reference. Then the fewest skelray
# samples whose noise is at most Cycles' at SPP, and what that costs: the
# time-to-equal-noise ratio. With DENOISE=1 skelray renders with --denoise
# and its time includes the filter's; the seed-to-seed noise then measures
# what the filter leaves, not its bias (`skelray bench --convergence
# --denoise` measures against a reference).
set -euo pipefail
cd "$(dirname "$0")/.."
skel=${1:-../shared/data/dragon.skel}
spp=${2:-64}
width=${WIDTH:-1280}
height=${HEIGHT:-720}
threads=${THREADS:-2}
skelray=${SKELRAY:-build/tracer/skelray}
denoise=()
[ "${DENOISE:-0}" = 1 ] && denoise=(--denoise)
# The pixel filter: by default Cycles' own (Blackman-Harris 1.5 px wide), so
# both draw the same image; FILTER="tent 1" gives skelray's default look.
read -r filter filter_width <<< "${FILTER:-blackman-harris 0.75}"
command -v blender > /dev/null || { echo "cycles_compare: blender is not installed (apt-get install blender)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$skelray" info --json "$skel" > "$work/info.json"
# The camera skelray frames from the front, printed by the view (under Xvfb
# when there is no display).
printf 'camera\nquit\n' > "$work/camera.txt"
run_view=("$skelray" view "$skel" --width "$width" --height "$height" --script "$work/camera.txt" -q)
[ -n "${DISPLAY:-}" ] || run_view=(xvfb-run -a "${run_view[@]}")
read -r _ pos _ look _ _ _ fov < <("${run_view[@]}")

# Noise of one render: RMS(a - b) / sqrt(2) / mean(a), over R, G, B.
noise() {
  local rms mean
  # (--diff exits non-zero when the images differ, as they do.)
  rms=$({ oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --diff 2>&1 || true; } | awk '/RMS error/ {print $4}')
  mean=$(oiiotool "$1" --ch R,G,B --printstats | awk '/Stats Avg/ {print ($3 + $4 + $5) / 3}')
  awk -v r="$rms" -v m="$mean" 'BEGIN {printf "%.6f", r / sqrt(2) / m}'
}

cycles() {  # SPP SEED OUT -> seconds
  blender -b --factory-startup -P scripts/cycles_scene.py -- "$work/info.json" "$3" "$1" "$2" "$width" "$height" \
    "$pos" "$look" "$fov" "$threads" 2>&1 | awk '/^cycles: render/ {print $3}'
}

skelray_render() {  # SPP SEED OUT -> seconds (the EXR's renderTime, plus denoiseTime with --denoise)
  "$skelray" render "$skel" -o "$3" --spp "$1" --seed "$2" --width "$width" --height "$height" --threads "$threads" \
    --sun-angle 0 --filter "$filter" --filter-width "$filter_width" --color 0.7,0.66,0.6 --camera-pos "$pos" --look-at "$look" --fov "$fov" --aov none -q "${denoise[@]}"
  oiiotool --info -v "$3" | awk '/renderTime|skelray\/denoiseTime/ {t += $2} END {print t}'
}

echo "cycles_compare: $skel, ${width}x${height}, $spp spp, $threads threads, camera $pos -> $look (fov $fov), skelray filter $filter $filter_width${denoise:+, skelray --denoise}"
c1=$(cycles "$spp" 1 "$work/c1.exr")
c2=$(cycles "$spp" 2 "$work/c2.exr")
cn=$(noise "$work/c1.exr" "$work/c2.exr")
echo "  Cycles  $spp spp: ${c1} s, ${c2} s; noise $cn"
s1=$(skelray_render "$spp" 1 "$work/s1.exr")
s2=$(skelray_render "$spp" 2 "$work/s2.exr")
sn=$(noise "$work/s1.exr" "$work/s2.exr")
echo "  skelray $spp spp: ${s1} s, ${s2} s; noise $sn"
best_c=$(awk -v a="$c1" -v b="$c2" 'BEGIN {print (a < b ? a : b)}')
best_s=$(awk -v a="$s1" -v b="$s2" 'BEGIN {print (a < b ? a : b)}')
awk -v c="$best_c" -v s="$best_s" 'BEGIN {printf "  same samples: skelray %.2fx faster\n", c / s}'
# The fewest samples at which skelray's noise is no more than Cycles': the
# first power of two, then a bisection between it and its half.
measure() {  # SPP -> "seconds noise"
  local t1 t2
  t1=$(skelray_render "$1" 1 "$work/n1.exr")
  t2=$(skelray_render "$1" 2 "$work/n2.exr")
  echo "$(awk -v a="$t1" -v b="$t2" 'BEGIN {print (a < b ? a : b)}') $(noise "$work/n1.exr" "$work/n2.exr")"
}
below() { awk -v a="$1" -v b="$cn" 'BEGIN {exit !(a <= b)}'; }
lo=0
hi=""
for n in 1 2 4 8 16 32 64 128 256 512; do
  read -r t nn < <(measure "$n")
  echo "  skelray $n spp: ${t} s; noise $nn"
  if below "$nn"; then hi=$n; hi_t=$t; break; fi
  lo=$n
done
[ -n "$hi" ] || { echo "  equal noise: not reached up to 512 spp"; exit 0; }
while ((hi - lo > 1)); do
  mid=$(((lo + hi) / 2))
  read -r t nn < <(measure "$mid")
  echo "  skelray $mid spp: ${t} s; noise $nn"
  if below "$nn"; then hi=$mid; hi_t=$t; else lo=$mid; fi
done
awk -v c="$best_c" -v s="$hi_t" -v n="$hi" -v spp="$spp" \
  'BEGIN {printf "  equal noise: skelray at %d spp matches Cycles at %d spp, %.2fx faster\n", n, spp, c / s}'
