#!/usr/bin/env bash
# The whole test suite (docs/testing.md), three stages, each failing the run on any failure:
#   1. default: install what is missing, build the default preset (build/), run every CTest
#      test (unit, integration, interop, slow, and the fuzz corpus replays);
#   2. asan: build-asan/ (gcc ASan + UBSan, -O1), only what the unit and fuzz tests run, then
#      `ctest --preset asan` (labels unit and fuzz);
#   3. tsan: build-tsan/ (gcc TSan, -O1), the unit tests whose code runs threads (bus,
#      runtime, launcher, nodes), `ctest --preset tsan`.
# Extra arguments go to the default stage's ctest (e.g. -L unit). DIGITUS_SANITIZERS=0 runs
# the default stage only (the quick local loop); DIGITUS_SANITIZERS=only skips it.
set -euo pipefail
cd "$(dirname "$0")/.."

sanitizers="${DIGITUS_SANITIZERS:-1}"
declare -a summary=()
stage() {  # stage <name> <command...>: runs it, timed; a failure ends the run
  local name="$1"
  shift
  local t0=$SECONDS
  echo "=== test.sh: stage $name: $*"
  "$@"
  summary+=("$name $((SECONDS - t0)) s")
  echo "=== test.sh: stage $name passed in $((SECONDS - t0)) s"
}
sanitizer_stage() {  # sanitizer_stage <preset>: configure, build its test targets, test
  cmake --preset "$1" >/dev/null
  cmake --build --preset "$1"
  ctest --preset "$1"
}

if [ "$sanitizers" != "only" ]; then
  stage default bash -c 'bash deploy/build.sh && ctest --preset default "$@"' _ "$@"
else
  bash deploy/install-deps.sh
fi
if [ "$sanitizers" != "0" ]; then
  stage asan sanitizer_stage asan
  stage tsan sanitizer_stage tsan
fi
echo "=== test.sh: all stages passed: ${summary[*]}"
