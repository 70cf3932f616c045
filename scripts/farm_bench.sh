#!/usr/bin/env bash
# Figures for farm-scale sequences (issue 17), printed, never asserted:
#   1. seconds per frame of the skinned wasp walk at 1280x720, 16 spp, every
#      EXR layer, with the write pipeline and with --no-pipeline, and each
#      against the render alone;
#   2. start-up: a 16x16 render from start to exit and to its first tile
#      (the first JSON progress event), `skelray --help` and `skelray info`;
#   3. with --slurm (a cluster up, scripts/slurm_cluster.sh), a 48-frame
#      turntable rendered locally and through `skelray submit` in 4 tasks.
# Usage: scripts/farm_bench.sh [--slurm] [BIN [FRAMES]]  (BIN: build/tracer/skelray)
set -euo pipefail
cd "$(dirname "$0")/.."
slurm=0
if [ "${1:-}" = "--slurm" ]; then
  slurm=1
  shift
fi
bin=$(realpath "${1:-build/tracer/skelray}")
frames=${2:-8}
data=${SKELRAY_DATA_DIR:-$(realpath ../shared/data)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

now() { date +%s.%N; }
# Wall seconds of a command (its output discarded).
wall() {
  local t0 t1
  t0=$(now)
  "$@" > /dev/null 2>&1
  t1=$(now)
  calc "$t1 - $t0"
}
calc() { awk "BEGIN { print $1 }"; }
median3() { printf '%s\n' "$@" | sort -g | sed -n 2p; }

echo "== machine: $(nproc) cores; $bin"
echo "== 1. wasp walk, 1280x720, 16 spp, every layer, $frames frames"
# On all cores, and with one core left to the writer (--threads N-1): where
# render and write both fill every core, overlapping them cannot help.
threads_list=(0)
(($(nproc) > 1)) && threads_list+=($(($(nproc) - 1)))
for threads in "${threads_list[@]}"; do
for mode in pipeline no-pipeline; do
  extra=(--threads "$threads")
  [ "$mode" = no-pipeline ] && extra+=(--no-pipeline)
  out="$work/$mode-$threads"
  line=$("$bin" render "$data/wasp.skel" --anim "$data/wasp_walk.anim" --skin "$data/wasp.skin" \
    -o "$out/w.####.exr" --width 1280 --height 720 --spp 16 --aov all --frames "0-$((frames - 1))" \
    "${extra[@]}" 2>&1 | tail -1)
  total=$(sed -E 's/.* skipped in ([0-9.]+) s .*/\1/' <<< "$line")
  render=$(sed -E 's/.*render ([0-9.]+) s, write.*/\1/' <<< "$line")
  write=$(sed -E 's/.*write ([0-9.]+) s.*/\1/' <<< "$line")
  per=$(calc "$total / $frames")
  printf '%-12s --threads %d: %.3f s per frame (render alone %.3f s, write %.3f s): %.2fx the render\n' \
    "$mode" "$threads" "$per" "$render" "$write" "$(calc "$per / $render")"
done
done

echo "== 2. start-up"
help=() info=() still=() first=()
for i in 1 2 3; do
  help+=("$(wall "$bin" --help)")
  info+=("$(wall "$bin" info "$data/test.skel")")
  still+=("$(wall "$bin" render "$data/test.skel" -o "$work/s$i.png" --width 16 --height 16 --spp 1 -q)")
  # To the first tile: the first progress event of a 2-frame 16x16 turntable.
  t0=$(now)
  "$bin" render "$data/test.skel" -o "$work/f$i/f.####.png" --turntable 2 --width 16 --height 16 --spp 1 -q \
    --progress-format json | while read -r l; do
    if [[ $l == *'"progress"'* ]]; then
      calc "$(now) - $t0" > "$work/first$i"
      break
    fi
  done || true
  first+=("$(cat "$work/first$i")")
done
printf 'skelray --help          %.3f s (median of 3)\n' "$(median3 "${help[@]}")"
printf 'skelray info test.skel  %.3f s\n' "$(median3 "${info[@]}")"
printf 'render 16x16, to exit   %.3f s\n' "$(median3 "${still[@]}")"
printf 'render, to first tile   %.3f s\n' "$(median3 "${first[@]}")"

if ((slurm)); then
  echo "== 3. 48-frame turntable, 640x360, 16 spp: local vs Slurm, 4 tasks"
  args=(render "$data/dragon.skel" --turntable 48 --width 640 --height 360 --spp 16 -q)
  t_local=$(wall "$bin" "${args[@]}" -o "$work/local/t.####.png")
  t0=$(now)
  "$bin" submit --engine slurm --frames-per-task 12 --wait -- "${args[@]}" -o "$work/farm/t.####.png" > /dev/null
  t_farm=$(calc "$(now) - $t0")
  printf 'local %.2f s, Slurm (4 tasks, submit to assembled) %.2f s: %.2f s of overhead per task\n' \
    "$t_local" "$t_farm" "$(calc "($t_farm - $t_local) / 4")"
  differ=0
  for f in "$work"/local/t.*.png; do cmp -s "$f" "$work/farm/$(basename "$f")" || differ=$((differ + 1)); done
  echo "frames differing between the two: $differ"
fi
