#!/usr/bin/env bash
# bench_stack.sh [BUILD_DIR] [SECONDS] [VENDOR] — benchmark, not a test (issue 5): the whole
# six-DoF stack of deploy/manifests/hand-wall.yaml (plant, gateway, six GPC-with-preview
# controllers in one digitus-finger, trajectory; real processes on DDS) in wall mode, for
# SECONDS (default 60) at Ts = 10 ms (100 Hz) and then at Ts = 1 ms (1 kHz), under
# digitus-launch. Prints, per rate: deadline misses (per finger, the gateway's; per node),
# per-node step time, CPU use of each node, the latencies FingerState -> Actuation and
# GraspIntent -> MotorCommand (p50/p99), the plant's overruns. Reports in OUT (default
# out/bench-stack). Loopback only in a private network namespace and SCHED_FIFO 20 when root,
# domain 90. Targets: zero deadline misses at 100 Hz, state->actuation p99 < 1 ms at 100 Hz.
set -uo pipefail
# The hermetic frame of the multi-process tests: private loopback namespace when root, clean
# DDS environment, a scratch cwd, RT (SCHED_FIFO 20 when allowed).
source "$(dirname "$0")/../../tests/support/dds_isolation.sh" "$@"
shift
HERE=$(cd "$(dirname "$0")" && pwd)
SRC=$(cd "$HERE/../.." && pwd)
B=$(cd "${1:-$SRC/build}" && pwd) SEC=${2:-60} V=${3:-cyclonedds}
OUT=${OUT:-$SRC/out/bench-stack}
mkdir -p "$OUT" && OUT=$(cd "$OUT" && pwd)  # absolute: isolation_enter changes the cwd
isolation_enter 90 bench-stack
echo "host: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), vendor $V, ${SEC} s per rate," \
  "real time from the manifest's realtime: entries"
for TS in 0.01 0.001; do
  HZ=$(awk -v t="$TS" 'BEGIN { printf "%d", 1 / t + 0.5 }')
  R="$OUT/$HZ-hz"
  rm -rf "$R"; mkdir -p "$R"
  echo
  echo "===== wall mode, Ts $TS s ($HZ Hz), $SEC s"
  "$B/tools/digitus-launch/digitus-launch" "$SRC/deploy/manifests/hand-wall.yaml" \
    --build-dir "$B" --out-dir "$R" --dds "$V" --domain 90 --set TS="$TS" --duration "$SEC" \
    --report "$R/report.json" --quiet
  echo "rc $?; node summaries (from their logs):"
  grep -h "stopped" "$R"/logs/*.log | sed 's/^/  /'
done
echo
echo "reports: $OUT/{100,1000}-hz/report.json"
