#!/usr/bin/env bash
# run_kill_trajectory.sh DOMAIN VENDOR — wall mode (real time at 10 ms): power grasp, then the
# stand-in hand SIGKILLs digitus-trajectory at 1.8 s; every finger must hold (drift and per-tick
# step <= 2 deg, no motion spike) and digitus-finger must flag "stale trajectory window".
# Hermetic like run_stack.sh. Needs FINGER, TRAJECTORY, HAND.
set -uo pipefail
if [[ "${1:-}" != "--inside" ]]; then
  if [[ $(id -u) -eq 0 ]] && command -v ip >/dev/null && unshare -n true 2>/dev/null; then
    exec unshare -n -- bash "$0" --inside "$@"
  fi
  echo "note: not root, or no unshare/ip: running without a private network namespace"
  exec bash "$0" --inside "$@"
fi
shift
DOMAIN=$1 V=$2
[[ $(id -u) -eq 0 ]] && ip link set lo up 2>/dev/null
unset ROS_DISCOVERY_SERVER CYCLONEDDS_URI FASTRTPS_DEFAULT_PROFILES_FILE DIGITUS_DDS DIGITUS_DDS_PROFILE
export SKIP_DEFAULT_XML_FILE=1 DIGITUS_DDS_DOMAIN=$DOMAIN
WORK=$(mktemp -d /tmp/digitus-ctl-test.XXXXXX)
cd "$WORK" || exit 1
SHM_BEFORE=$(ls /dev/shm 2>/dev/null | sort)
PIDS=()
cleanup() {
  local rc=$?
  set +e
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
  sleep 0.5
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  comm -13 <(echo "$SHM_BEFORE") <(ls /dev/shm 2>/dev/null | sort) |
    grep -E '^(sem\.)?(fastrtps_|fast_datasharing_)' | while read -r f; do rm -f "/dev/shm/$f"; done
  if [[ $rc -ne 0 ]]; then
    for l in *.log; do echo "--- $l"; tail -20 "$l"; done
  fi
  rm -rf "$WORK"
  exit $rc
}
trap cleanup EXIT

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
