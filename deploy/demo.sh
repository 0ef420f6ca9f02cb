#!/usr/bin/env bash
# The main job: install what is missing, build, and run the paper's seed-ramp experiment on the
# simulated finger with four controllers (PID, PI, GPC, GPC with preview). Writes out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
mkdir -p out
build/tools/digitus-sim/digitus-sim --scenario seed-ramp --json out/seed-ramp.json --csv out --plot out
