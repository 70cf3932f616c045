#!/usr/bin/env bash
# shellcheck disable=SC2317  # run_address/run_thread are called as "run_$1"
# Sanitizer builds and test runs, each in its own build folder:
#
#   scripts/sanitize.sh address   ASan+UBSan (+LSan), whole suite, build-asan
#   scripts/sanitize.sh thread    TSan, the render, sequence and view tests, build-tsan
#   scripts/sanitize.sh all       both (the default)
#
# Environment: JOBS (parallel build and test jobs, default 2),
#              TSAN_TESTS (ctest -R regex for the TSan run; the targets
#              built for it are TSAN_TARGETS),
#              TSAN_TBB_LIB (a folder holding a libtbb.so.12 built with
#              -fsanitize=thread, e.g. oneTBB 2021.8 configured with
#              -DTBB_SANITIZE=thread; put first on LD_LIBRARY_PATH for the
#              TSan tests. Without it TSan cannot see TBB's task hand-offs and
#              reports false races in every parallel_for body).
#
# Every sanitizer writes its reports to files under <build>/sanitizer-logs
# (log_path), so a report from a `skelray` child process that a test swallows
# (its stderr goes to a temporary file; some tests accept any nonzero exit)
# still fails the run. A sanitizer that stops a process exits with 99, an
# exit code no test expects. Exits non-zero if configure, build or any test
# fails, or if any sanitizer report was written.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
mode=${1:-all}
jobs=${JOBS:-2}
# TSan: one or a few tests of each parallel path (a still's tiles on TBB,
# --threads 1 against 2, a turntable, Ctrl-C, an animation, motion blur,
# the view's bands in process and the view in a window under xvfb-run,
# with a script, a DOF edit, a save and playback), and only the targets
# they need: under TSan each test takes 10-80 s, and the step must stay
# within about ten minutes on two cores.
tsan_tests=${TSAN_TESTS:-'^(skelray_cli_test\.cli_render\.EmptyPixelsArePremultipliedBlack|skelray_cli_test\.cli_determinism\.ThreadCountDoesNotChangeTheBytes|sequence_test\.ProgramTurntable\.WritesSkipsResumesAndForces|sequence_test\.ProgramInterrupt\.|sequence_test\.ProgramAnimation\.ExrFramesCarryFrameAndTime|sequence_test\.MotionBlur\.ShutterSweepsARotatingBar|chunk_test\.Pipeline\.|chunk_test\.JsonProgress\.EveryFrame|viewer_test\.ViewRender\.(SampleRangesAddUpToTheFullRender|TheSameViewGivesTheSamePixelsOnOneThreadOrTwo|TheProgressiveImageConvergesToTheSavedStill)|view_test\.View\.(TheScreenshotShowsTheSkeletonAsRenderDrawsIt|ADofSetInTheViewMovesThatJointAndNoOther|AnimationTimeInTheViewPosesAsARenderedFrame))'}
tsan_targets=${TSAN_TARGETS:-skelray skelray_cli_test sequence_test chunk_test viewer_test view_test}
supp="$root/tests/sanitizers"

case "$mode" in
  address | thread | all) ;;
  *)
    echo "usage: $0 [address|thread|all]" >&2
    exit 2
    ;;
esac

# Prints the reports under $1 (if any) and fails.
check_logs() {
  local logs=$1 found=0 f
  for f in "$logs"/*; do
    [ -e "$f" ] || continue
    found=1
    echo "==== sanitizer report: $f" >&2
    cat "$f" >&2
  done
  if ((found)); then
    echo "sanitize: sanitizer reports written under $logs" >&2
    return 1
  fi
}

# configure_build <folder> <sanitizers> [targets...]: every target when none
# are named. A compiler launcher (ccache) is taken from the environment
# (CMAKE_CXX_COMPILER_LAUNCHER, which CMake reads itself); none is needed.
configure_build() {
  local b=$1 s=$2
  shift 2
  cmake -S . -B "$b" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKELRAY_SANITIZE="$s"
  if (($#)); then
    cmake --build "$b" -j"$jobs" --target "$@"
  else
    cmake --build "$b" -j"$jobs"
  fi
}

run_address() {
  local b=build-asan logs
  logs="$root/$b/sanitizer-logs"
  # gtest_discover_tests runs the test programs at build time: same options.
  # intercept_tls_get_addr=0: GCC 12's runtime (and LLVM's before 17) takes a
  # dynamic TLS block whose start lies 16 bytes into a page for a pre-2.25
  # glibc block, reads a bogus range from the words before it, and LSan's
  # tracer dies at exit ("Tracer caught signal 11", google/sanitizers#1322,
  # fixed upstream in LLVM D147459). Mesa's dlopen'ed GL driver gives the view
  # tests such blocks; one failed in CI that way, with no leak in it.
  # LSan then skips dynamic TLS only; our thread_locals are static TLS.
  export ASAN_OPTIONS="detect_leaks=1:exitcode=99:log_path=$logs/asan:check_initialization_order=1:strict_string_checks=1:intercept_tls_get_addr=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=99:log_path=$logs/ubsan"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  rm -rf "$logs" && mkdir -p "$logs"
  configure_build "$b" address,undefined
  check_logs "$logs"
  local rc=0
  ctest --test-dir "$b" -j"$jobs" --output-on-failure || rc=$?
  check_logs "$logs" || rc=1
  return "$rc"
}

run_thread() {
  local b=build-tsan logs
  logs="$root/$b/sanitizer-logs"
  export TSAN_OPTIONS="suppressions=$supp/tsan.supp:exitcode=99:log_path=$logs/tsan:second_deadlock_stack=1:print_suppressions=0"
  rm -rf "$logs" && mkdir -p "$logs"
  # shellcheck disable=SC2086  # a list of target names
  configure_build "$b" thread $tsan_targets
  check_logs "$logs"
  if [ -n "${TSAN_TBB_LIB:-}" ]; then
    export LD_LIBRARY_PATH="$TSAN_TBB_LIB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  fi
  local rc=0
  ctest --test-dir "$b" -j"$jobs" -R "$tsan_tests" --output-on-failure || rc=$?
  check_logs "$logs" || rc=1
  return "$rc"
}

# Each mode in its own subshell, so its *SAN_OPTIONS stay its own, with
# errexit on inside it (never call run_mode from an if, && or || list: bash
# would ignore errexit in the subshell). "all" runs both and fails if either
# failed.
run_mode() {
  local rc
  set +e
  (
    set -e
    "run_$1"
  )
  rc=$?
  set -e
  if ((rc)); then
    echo "sanitize: $1 FAILED (exit $rc)" >&2
    status=1
  else
    echo "sanitize: $1 passed" >&2
  fi
}

status=0
if [ "$mode" = address ] || [ "$mode" = all ]; then
  run_mode address
fi
if [ "$mode" = thread ] || [ "$mode" = all ]; then
  run_mode thread
fi
exit "$status"
