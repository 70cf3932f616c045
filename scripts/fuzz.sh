#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz) in ./build-fuzz with clang and
# runs each for a while with its dictionary and seed corpus: the .skel, .anim,
# .skin and .bvh loaders, the camera-path JSON (camera_path) and the view scripts
# (view_script).
#
#   scripts/fuzz.sh [SECONDS_PER_FUZZER]      (default 60)
#
# Needs clang and its compiler-rt (Debian 12: apt-get install clang libclang-rt-14-dev).
# The seed corpora are copied to a temporary work folder, so a run never
# writes into the repository; the sample files in ../shared/data (*.skel,
# *.anim, *.skin, *.bvh, *.json), where present, are read as extra seeds, and so are
# the past findings in tests/data/fuzz_regressions (by extension: .json for
# camera_path, .script for view_script, the fuzzer's name otherwise). Prints executions per
# second and total executions of each fuzzer; exits non-zero if any found a
# crash, timeout, leak or out-of-memory, printing the reproducer's path (the
# work folder is then kept).
#
# Environment: FUZZERS ("skel anim skin bvh camera_path view_script"), FUZZ_MAX_LEN (32768), FUZZ_WORK_DIR
# (default: a new mktemp -d folder), CXX (clang++), FUZZ_JOBS (nproc),
# SKELRAY_FUZZ_NO_CONTRACTS=1 (only sanitizer findings, no API-contract checks).
set -euo pipefail
cd "$(dirname "$0")/.."

secs="${1:-60}"
if ! [[ "$secs" =~ ^[0-9]+$ ]] || [ "$secs" -lt 1 ]; then
  echo "usage: $0 [SECONDS_PER_FUZZER]" >&2
  exit 2
fi
# Install clang and its runtime if missing (as root, like scripts/bootstrap.sh).
if ! command -v "${CXX:-clang++}" >/dev/null 2>&1 || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "install ok installed"; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq clang libclang-rt-14-dev
fi
fuzzers=(${FUZZERS:-skel anim skin bvh camera_path view_script})
# The file extension of a fuzzer's inputs.
ext_of() {
  case "$1" in
    camera_path) echo json ;;
    view_script) echo script ;;
    *) echo "$1" ;;
  esac
}
max_len="${FUZZ_MAX_LEN:-32768}"
build=build-fuzz

cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="${CXX:-clang++}" -DSKELRAY_FUZZ=ON -DSKELRAY_BUILD_TESTS=OFF \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"${FUZZ_JOBS:-$(nproc)}" --target $(printf 'fuzz_%s ' "${fuzzers[@]}")

work="${FUZZ_WORK_DIR:-$(mktemp -d "${TMPDIR:-/tmp}/skelray-fuzz.XXXXXX")}"
mkdir -p "$work"
echo "fuzz: work folder $work, ${secs}s per fuzzer, -max_len=$max_len"

export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
summary=()
for name in "${fuzzers[@]}"; do
  exe="$build/tests/fuzz/fuzz_$name"
  corpus="$work/corpus-$name"
  seeds="$work/seeds-$name"
  artifacts="$work/artifacts-$name"
  log="$work/fuzz_$name.log"
  rm -rf "$corpus" "$seeds" "$artifacts"
  mkdir -p "$corpus" "$seeds" "$artifacts"
  cp -r tests/fuzz/corpus/"$name"/. "$corpus"/
  ext=$(ext_of "$name")
  # Past findings are seeds too, so a fixed bug that comes back is found at once.
  [ -d tests/data/fuzz_regressions ] && find tests/data/fuzz_regressions -maxdepth 1 -type f -name "*.$ext" \
    -exec cp {} "$seeds"/ \;
  [ -d ../shared/data ] && find ../shared/data -maxdepth 1 -type f -name "*.$ext" -exec cp {} "$seeds"/ \;

  echo "fuzz: running fuzz_$name for ${secs}s (log: $log)"
  rc=0
  "$exe" "$corpus" "$seeds" -dict="tests/fuzz/$name.dict" -max_len="$max_len" -timeout=5 -rss_limit_mb=2048 \
         -max_total_time="$secs" -print_final_stats=1 -artifact_prefix="$artifacts/" >"$log" 2>&1 || rc=$?

  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  added=$(sed -n 's/^stat::new_units_added: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  line="fuzz_$name: ${execs:-?} executions, ${speed:-?} exec/s, ${added:-?} new units, ${cov:-cov: ?} (rc $rc)"
  echo "$line"
  summary+=("$line")
  mapfile -t found < <(find "$artifacts" -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' \
                                                   -o -name 'leak-*' -o -name 'slow-unit-*' \) | sort)
  if [ "$rc" -ne 0 ] || ((${#found[@]})); then
    echo "fuzz: fuzz_$name FAILED (rc $rc); last lines of $log:" >&2
    grep -E 'ERROR: |contract broken|runtime error|SUMMARY' "$log" | head -5 >&2 || true
    tail -n 25 "$log" >&2
    for f in "${found[@]}"; do
      echo "fuzz: reproducer: $f" >&2
      echo "fuzz:   rerun:    $exe $f" >&2
      echo "fuzz:   minimise: $exe -minimize_crash=1 -runs=20000 -exact_artifact_path=$f.min $f" >&2
    done
    failed+=("$name")
  fi
done

echo "fuzz: summary"
printf '  %s\n' "${summary[@]}"
if ((${#failed[@]})); then
  echo "fuzz: findings in: ${failed[*]} (work folder kept: $work)" >&2
  exit 1
fi
[ -z "${FUZZ_WORK_DIR:-}" ] && rm -rf "$work"
echo "fuzz: no findings"
