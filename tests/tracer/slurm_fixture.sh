#!/usr/bin/env bash
# The CTest fixture of the farm tests: `setup DIR` starts the single-node
# Slurm of scripts/slurm_cluster.sh in DIR (or $SKELRAY_SLURM_DIR), unless
# one runs there already (.ci/run starts it first); `cleanup DIR` stops it
# only if setup started it.
#
# Where Slurm is not installed, setup writes the reason to DIR/unavailable
# and succeeds, so the tests skip with it; with SKELRAY_REQUIRE_SLURM=1
# (CI) it fails instead. Any other failure to start fails the fixture.
set -uo pipefail
(($# == 2)) || {
  echo "usage: $0 setup|cleanup DIR" >&2
  exit 2
}
here=$(cd "$(dirname "$0")" && pwd)
cluster=$here/../../scripts/slurm_cluster.sh
dir=${SKELRAY_SLURM_DIR:-$2}
mkdir -p -- "$dir"
owned=$dir/started-by-fixture

case "$1" in
  setup)
    rm -f -- "$dir/unavailable"
    out=$(bash "$cluster" start "$dir" 2>&1)
    rc=$?
    echo "$out"
    if ((rc == 0)); then
      # A cluster that was up already belongs to whoever started it.
      grep -q "already running" <<<"$out" || : >"$owned"
      exit 0
    fi
    if ((rc == 3)) && [ "${SKELRAY_REQUIRE_SLURM:-0}" != 1 ]; then
      grep -m1 "not installed" <<<"$out" >"$dir/unavailable"
      exit 0
    fi
    exit 1
    ;;
  cleanup)
    if [ -e "$owned" ]; then
      bash "$cluster" stop "$dir"
      rm -f -- "$owned"
    fi
    exit 0
    ;;
  *)
    echo "usage: $0 setup|cleanup DIR" >&2
    exit 2
    ;;
esac
