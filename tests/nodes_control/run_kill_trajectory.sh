#!/usr/bin/env bash
# run_kill_trajectory.sh DOMAIN VENDOR — wall mode (real time at 10 ms): power grasp, then the
# stand-in hand SIGKILLs digitus-trajectory at 1.8 s; every finger must hold (drift and per-tick
# step <= 2 deg, no motion spike) and digitus-finger must flag "stale trajectory window".
# Hermetic like run_stack.sh. Needs FINGER, TRAJECTORY, HAND.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 V=$2
ISOLATION_GRACE_S=0.5
isolation_enter "$DOMAIN" ctl

"$HAND" --write-model model.json || exit 2
printf 'time_s,grasp\n0.2,power\n' >script.csv
"$TRAJECTORY" --dds "$V" --script script.csv >trajectory.log 2>&1 &
TPID=$!
PIDS+=($TPID)
"$FINGER" --dds "$V" --fingers index,middle --model model.json >finger.log 2>&1 &
FPID=$!
PIDS+=($FPID)
"$HAND" --dds "$V" --wall --fingers index,middle --ticks 300 --kill-pid "$TPID" --kill-at-s 1.8 \
  --hold-tolerance 2 --max-missing 30 --expect index=100,middle=100 --tolerance 3
rc=$?
[[ $rc -ne 0 ]] && { echo "FAIL: stand-in hand exited $rc"; exit 1; }
wait "$TPID" 2>/dev/null
kill -TERM "$FPID"; wait "$FPID"; frc=$?
PIDS=()
[[ $frc -ne 0 ]] && { echo "FAIL: digitus-finger exited $frc on SIGTERM"; cat finger.log; exit 1; }
cat finger.log
grep -q "index: hold, stale trajectory window" finger.log || { echo "FAIL: no stale-window flag"; exit 1; }
echo "PASS"
