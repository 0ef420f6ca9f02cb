#!/usr/bin/env bash
# run_intent_stack.sh DOMAIN SCENARIO VENDOR_SOURCE VENDOR_INTENT — the classifier-node tests,
# hermetic as the bus tests (tests/bus/run_isolated.sh): own domain id, loopback-only
# settings, a private network namespace when root (unshare -n), scratch cwd, every child
# reaped, new Fast DDS /dev/shm files removed. Needs EMG_SOURCE, INTENT, PROBE, TRAIN.
#   failover: primary (strength 20) + standby (10); kill -9 the primary; the standby must
#             take intent/grasp over within the lease (200 ms) + slack.
#   swap:     old classifier (lda, 10) running; start a new one (knn, 30): it takes over,
#             the old one stays alive but silent on the bus, nothing else restarts.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 SCENARIO=$2 VS=$3 VI=$4 GAP_MS=${5:-700}
isolation_enter "$DOMAIN" intent
alive() { kill -0 "$1" 2>/dev/null || { echo "FAIL: $2 (pid $1) is not running"; exit 1; }; }

# Models trained on synthetic EMG (a different seed than the source plays).
"$TRAIN" --make-synthetic train.csv --seed 3 --synthetic-reps 2 2>train.log || exit 1
"$TRAIN" --train train.csv --format csv --classifier lda --model lda.json >>train.log 2>&1 || exit 1
"$TRAIN" --train train.csv --format csv --classifier knn --model knn.json >>train.log 2>&1 || exit 1

# Real time as hand-emg.yaml gives the EMG chain (FIFO 10; when root): a SCHED_OTHER intent
# node on a loaded machine can pause past the 200 ms lease and hand ownership back and forth.
RT=()
[[ $(id -u) -eq 0 ]] && RT=(--rt-policy fifo --rt-priority 10)
start source.log "$EMG_SOURCE" --dds "$VS" --seed 11 "${RT[@]}"
SRC=$LAST
case $SCENARIO in
failover)
  start probe.log "$PROBE" --dds "$VS" --expect primary,standby --max-switch-gap-ms "$GAP_MS" \
    --after-s 1.0 --timeout-s 40 "${RT[@]}"
  PR=$LAST
  wait_for_line probe.log LISTENING 20 || exit 1
  start primary.log "$INTENT" --dds "$VI" --model lda.json --classifier lda --strength 20 --source primary "${RT[@]}"
  P1=$LAST
  wait_for_line probe.log "READY primary" 20 || exit 1
  start standby.log "$INTENT" --dds "$VI" --model lda.json --classifier lda --strength 10 --source standby "${RT[@]}"
  wait_for_line standby.log "power\|tripod\|lateral\|pinch\|hook\|open" 20 || exit 1
  # The standby must be matched with the probe before the kill, or the gap measures discovery.
  wait_for_line standby.log "readers matched: 1" 20 || exit 1
  sleep 1.0  # both alive: the probe must still see only the primary
  alive "$P1" primary
  kill -9 "$P1"
  echo "killed the primary (kill -9)"
  wait "$PR"; rc=$?
  cat probe.log
  alive "$SRC" "the EMG source" ;;
swap)
  start probe.log "$PROBE" --dds "$VS" --expect old,new --max-switch-gap-ms 300 \
    --after-s 1.5 --timeout-s 40 "${RT[@]}"
  PR=$LAST
  wait_for_line probe.log LISTENING 20 || exit 1
  start old.log "$INTENT" --dds "$VI" --model lda.json --classifier lda --strength 10 --source old "${RT[@]}"
  OLD=$LAST
  wait_for_line probe.log "READY old" 20 || exit 1
  start new.log "$INTENT" --dds "$VI" --model knn.json --classifier knn --strength 30 --source new "${RT[@]}"
  NEW=$LAST
  wait "$PR"; rc=$?
  cat probe.log
  alive "$OLD" "the replaced classifier"
  alive "$NEW" "the new classifier"
  alive "$SRC" "the EMG source"
  # The old one keeps classifying (hot standby) while the bus delivers only the new one.
  grep -q "READY old" probe.log && ! grep -q "FAIL" probe.log || rc=1
  kill -TERM "$OLD" "$NEW"
  wait "$OLD" || { echo "FAIL: old classifier exit code $?"; rc=1; }
  wait "$NEW" || { echo "FAIL: new classifier exit code $?"; rc=1; }
  grep -h "intents" old.log new.log ;;
*) echo "unknown scenario $SCENARIO"; exit 2 ;;
esac
exit $rc
