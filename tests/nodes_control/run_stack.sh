#!/usr/bin/env bash
# run_stack.sh DOMAIN CTL_VENDOR HAND_VENDOR — digitus-trajectory (--script) + digitus-finger
# (--fingers all --lockstep) + the stand-in hand (digitus-test-hand), real processes, hermetic:
# own domain id, loopback-only bus defaults, a private network namespace when root (unshare -n),
# a scratch directory, every child stopped, new Fast DDS /dev/shm files removed.
# Needs FINGER, TRAJECTORY, HAND (executables) in the environment.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 VCTL=$2 VHAND=$3
ISOLATION_GRACE_S=0.5
isolation_enter "$DOMAIN" ctl

"$HAND" --write-model model.json || exit 2
# Two grasps, every finger moving: power (linear ramps) at 0.2 s, spherical (minimum jerk) at
# 2.0 s; the final angles are the spherical targets of trajectory/config/grasps.yaml.
printf 'time_s,grasp\n0.2,power\n2.0,spherical\n' >script.csv

"$TRAJECTORY" --dds "$VCTL" --script script.csv >trajectory.log 2>&1 &
PIDS+=($!)
"$FINGER" --dds "$VCTL" --fingers all --model model.json --controller "${CONTROLLER:-gpc_preview}" --lockstep \
  >finger.log 2>&1 &
PIDS+=($!)
"$HAND" --dds "$VHAND" --fingers thumb,index,middle,ring,little,thumb_abduction --ticks 420 \
  --csv hand.csv --tolerance 3 --max-rmse 6 --max-missing 0 --equivalence model.json \
  --expect thumb=50,index=60,middle=60,ring=60,little=55,thumb_abduction=70
rc=$?
[[ $rc -ne 0 ]] && { echo "FAIL: stand-in hand exited $rc"; exit 1; }
# Every node stops cleanly on SIGTERM (exit 0).
for p in "${PIDS[@]}"; do kill -TERM "$p"; done
for p in "${PIDS[@]}"; do
  wait "$p"; prc=$?
  [[ $prc -ne 0 ]] && { echo "FAIL: node $p exited $prc on SIGTERM"; exit 1; }
done
PIDS=()
grep -q "up (" finger.log && grep -q "up (" trajectory.log || { echo "FAIL: no start-up lines"; exit 1; }
grep -h "stopped" finger.log trajectory.log
echo "PASS"
