#!/usr/bin/env bash
# The main job: install what is missing, build, then
#  1. the paper's pipeline offline on the simulated finger (identification experiment, Table 1,
#     seed-ramp test with PID, PI, GPC, GPC with preview): out/seed-ramp.{json,csv}, figures;
#  2. the whole stack on localhost: the six-DoF simulated hand, gateway, per-finger GPC and
#     trajectory as separate DDS processes under digitus-launch, a scripted grasp sequence;
#     the run report (table + out/report.json) and per-finger plots in out/plots;
#  3. the full chain on localhost: synthetic EMG -> intent classifier (LDA trained at start-up)
#     -> trajectory -> per-finger GPC -> gateway -> hand, a scripted gesture sequence; the run
#     report with the intent-to-command and intent-to-motion latencies (out/report-emg.json)
#     and plots in out/plots-emg;
#  4. commissioning one finger on the live stack (docs/commissioning.md): digitus-commission
#     starts the simulated hand side (plant + gateway), runs the PRBS experiment on the index
#     finger through the gateway in three postures, identifies ARX/OE/PEM/N4SID and prints the
#     Table 1 of that finger (out/commission/: logs, model file, table, plots, report.json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default
mkdir -p out
build/tools/digitus-sim/digitus-sim --scenario seed-ramp --json out/seed-ramp.json --csv out --plot out
# Domains of their own, so that the demo never meets another DDS application on this host.
build/tools/digitus-launch/digitus-launch deploy/manifests/hand-wall.yaml --domain 42 \
  --duration 12 --report out/report.json --plot out/plots
build/tools/digitus-launch/digitus-launch deploy/manifests/hand-emg.yaml --domain 43 \
  --duration 15 --report out/report-emg.json --plot out/plots-emg
build/tools/digitus-commission/digitus-commission deploy/manifests/commission-sim.yaml \
  --domain 44 --fingers index --out out/commission --json out/commission/report.json --quiet
