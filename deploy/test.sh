#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every CTest test (unit,
# integration, interop, slow). Extra arguments go to ctest (e.g. -L unit).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
ctest --preset default "$@"
