#!/usr/bin/env bash
# run_stack.sh DOMAIN SCENARIO VENDOR_PLANT_GATEWAY VENDOR_COMMANDERS — one multi-process
# stack scenario, hermetic as tests/bus/run_isolated.sh: its own domain id, loopback-only
# settings, a private network namespace when root, a scratch directory, every child stopped,
# Fast DDS shared-memory files it created removed. Needs PLANT, GATEWAY, COMMANDER, TOPIC_TOOL.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
source "$(dirname "$0")/../support/stall_rules.sh"
DOMAIN=$1 SCENARIO=$2 VA=$3 VB=$4
ISOLATION_GRACE_S=0.3
isolation_enter "$DOMAIN" stack
stop_and_wait() {  # SIGTERM a node and wait for its clean exit
  kill -TERM "$1" 2>/dev/null; wait "$1"
}
fail() { echo "FAIL: $*"; exit 1; }
# RT (dds_isolation.sh): SCHED_FIFO 20 for the timed (wall) scenarios when allowed.
# The timed scenarios' set-up: plant + gateway (wall, index and middle) on VA, controller A
# (index, pid in $A) and B (middle) on VB, all real time; the plant's pid in $PL.
start_two_controllers() {
  stall_watch_start 0.01  # machine stalls (untouched_finger)
  start plant.log "$PLANT" "${RT[@]}" --dds "$VA" --mode wall --initial-deg 50 --log plant.csv
  PL=$LAST
  start gw.log "$GATEWAY" "${RT[@]}" --dds "$VA" --fingers index,middle
  start a.log "$COMMANDER" "${RT[@]}" --dds "$VB" --fingers index --id 1 --duty 5
  A=$LAST
  start b.log "$COMMANDER" "${RT[@]}" --dds "$VB" --fingers middle --id 2 --duty 5
}
# Until the gateway has taken a command of each finger (mode 0 -> 1): a controller's own
# "sent" line is not that, since a command written before the gateway's reader matched the
# writer is lost (in a loaded run no command of a Fast DDS controller had reached a Cyclone
# gateway 0.9 s after its first "sent" line: the SIGSTOP came before index was ever ACTIVE).
fingers_active() {
  local f
  for f in "$@"; do wait_for_line gw.log "finger $f: mode 0 -> 1" 20 || exit 1; done
}
# Rows of one finger in the plant log: tick duty (tick = t / Ts).
rows() { awk -F, -v f="$2" -v ts="$3" 'NR > 1 && $2 == f { printf "%d %s\n", $1 / ts + 0.5, $5 }' "$1"; }
# The finger the scenario leaves alone (middle, +-5 % from its controller B) is judged as the
# launcher's tests judge every finger: from its first command + 10 ticks (the start-up, as
# launch::kStartupTicks) to the end, every tick carries its duty (a gap: the plant applied 0
# because no fresh command came, a deadline miss), and it never goes SAFE (start-up included),
# except where a machine stall explains it (stall_rules.sh). untouched_finger FINGER
untouched_finger() {
  local f=$1 m0
  m0=$(rows plant.csv "$f" 0.01 | awk '$2 ~ /^-?5$/ { print $1; exit }')
  [[ -n $m0 ]] || fail "$f never got a command"
  echo "$f: commanded from tick $m0"
  { rows plant.csv "$f" 0.01 | awk -v m="$m0" '$1 >= m + 10 && $2 !~ /^-?5$/ { print "gap", $1 }'
    safe_lines "$f"
  } > judged.txt || exit 1
  stall_judge "$f" judged.txt
}

case $SCENARIO in
rogue)
  start plant.log "$PLANT" --dds "$VA" --mode wall --initial-deg 50 --log plant.csv
  PL=$LAST
  start gw.log "$GATEWAY" --dds "$VA" --fingers index,middle
  GW=$LAST
  start good.log "$COMMANDER" --dds "$VB" --fingers index --id 1 --duty 5
  # The first writer of a finger owns it: the good controller first, or the rogue could.
  fingers_active index
  start rogue.log "$COMMANDER" --dds "$VB" --fingers index,middle --id 9 --rogue
  wait_for_line rogue.log "sent middle" 20 || exit 1
  sleep 1.5
  "$TOPIC_TOOL" --dds "$VA" echo system/gateway --count 1 --timeout-s 10 > status.json || fail "no GatewayStatus"
  stop_and_wait "$PL"
  cat status.json
  inv=$(grep -o '"invalid_commands": *[0-9]*' status.json | grep -o '[0-9]*$')
  stale=$(grep -o '"stale_commands": *[0-9]*' status.json | grep -o '[0-9]*$')
  echo "gateway counted invalid=$inv stale=$stale"
  [[ ${inv:-0} -gt 100 && ${stale:-0} -gt 50 ]] || fail "rejections not counted"
  grep -q "rejected command" gw.log || fail "no rejection logged"
  # What reached the plant: only the valid duties (0, +-5 from the good controller, 3 from the
  # rogue's valid command), never 77, 150 or NaN.
  bad=$(awk -F, 'NR > 1 && $5 !~ /^-?(0|3|5)$/' plant.csv | wc -l)
  echo "plant rows: $(($(wc -l < plant.csv) - 1)), rows with a duty that was never valid: $bad"
  [[ $bad -eq 0 ]] || { awk -F, 'NR > 1 && $5 !~ /^-?(0|3|5)$/' plant.csv | head; fail "a rejected value reached the plant"; }
  grep -q ',middle,.*,3,' plant.csv || fail "the rogue's valid commands never arrived (test saw nothing)"
  grep -Eq ',index,.*,-?5,' plant.csv || fail "the good controller never reached the plant"
  echo "ok: every rejected command counted, none reached the plant" ;;
deadline)
  start_two_controllers
  fingers_active index middle
  sleep 1
  kill -9 "$A"
  sleep 1
  stop_and_wait "$PL"
  L=$(grep "sent index" a.log | tail -n 1 | awk '{print $3}')
  Z=$(rows plant.csv index 0.01 | awk -v l="$L" '$1 > l && $2 ~ /^-?0$/ { print $1; exit }')
  [[ -n "$Z" ]] || fail "index never went to zero duty after its controller died at tick $L"
  # Tick L+1 is the first one index does not answer; its deadline is 2 Ts after it.
  echo "index: last command for tick $L, first zero-duty tick $Z (deadline at tick $((L + 3)))"
  grep "finger index: mode" gw.log
  (( Z <= L + 4 )) || fail "SAFE later than 2 Ts after the deadline"
  untouched_finger middle
  echo "ok: SAFE within 2 Ts of the deadline, other finger unaffected" ;;
stall)  # SIGSTOP a controller -> its finger SAFE; SIGCONT -> it recovers (hysteresis)
  start_two_controllers
  fingers_active index middle
  sleep 0.5
  kill -STOP "$A"
  sleep 0.5
  L=$(grep "sent index" a.log | tail -n 1 | awk '{print $3}')
  kill -CONT "$A"
  sleep 1
  stop_and_wait "$PL"
  grep "finger index: mode" gw.log
  Z=$(rows plant.csv index 0.01 | awk -v l="$L" '$1 > l && $2 ~ /^-?0$/ { print $1; exit }')
  [[ -n "$Z" ]] || fail "index never went to zero duty while its controller was stopped"
  (( Z <= L + 4 )) || fail "SAFE at tick $Z, later than 2 Ts after the deadline (last command $L)"
  grep -q "finger index: mode 2 -> 1" gw.log || fail "index did not recover after SIGCONT"
  R=$(rows plant.csv index 0.01 | awk -v z="$Z" '$1 > z && $2 ~ /^-?5$/ { print $1; exit }')
  [[ -n "$R" ]] || fail "no duty on index after the recovery"
  echo "index: last command before SIGSTOP tick $L, SAFE (zero duty) from tick $Z, duty again from tick $R"
  untouched_finger middle
  echo "ok: SIGSTOP -> SAFE, SIGCONT -> recovered" ;;
liveliness)  # only liveliness can fire: the plant is stopped (no tick, so no tick deadline),
  # then one controller is killed: its writer's lease runs out, the gateway puts exactly the
  # fingers that writer owned SAFE, with cause liveliness; the other finger stays ACTIVE.
  start_two_controllers
  fingers_active index middle
  sleep 0.3
  kill -STOP "$PL"
  sleep 0.2  # the last tick's commands are in: nothing is pending any more
  before=$(grep -c "finger .*: mode" gw.log)
  kill -9 "$A"
  wait_for_line gw.log "finger index: mode 1 -> 2 (cause liveliness)" 5 ||
    { kill -CONT "$PL"; fail "index did not go SAFE on its writer's liveliness"; }
  sleep 0.5
  kill -TERM "$PL"; kill -CONT "$PL"; wait "$PL"  # stops on resuming: no catch-up of ticks
  grep "finger .*: mode" gw.log
  # While the plant was stopped, the only mode change is index's liveliness SAFE.
  changes=$(grep "finger .*: mode" gw.log | sed -n "$((before + 1)),\$p")
  first=$(head -n 1 <<<"$changes")
  [[ $first == *"finger index: mode 1 -> 2 (cause liveliness)"* ]] ||
    fail "the first mode change after the kill was not index's liveliness SAFE: $first"
  ! grep -q "finger middle: mode 1 -> 2" gw.log || fail "middle went SAFE: its writer is alive"
  echo "ok: liveliness alone (no tick) put exactly the dead writer's finger SAFE" ;;
estop)  # system/estop engaged: every finger at zero duty while the controllers keep going
  start plant.log "$PLANT" --dds "$VA" --mode wall --initial-deg 50 --log plant.csv
  PL=$LAST
  start gw.log "$GATEWAY" --dds "$VA" --fingers index,middle
  start a.log "$COMMANDER" --dds "$VB" --fingers index,middle --id 1 --duty 5
  fingers_active index middle
  sleep 0.5
  "$TOPIC_TOOL" --dds "$VB" pub system/estop '{"engaged": true, "seq": 1}' --count 20 --rate 20 > pub.log 2>&1 || fail "pub failed"
  wait_for_line gw.log "emergency stop ENGAGED" 10 || exit 1
  E=$(grep "sent index" a.log | tail -n 1 | awk '{print $3}')
  sleep 0.5
  stop_and_wait "$PL"
  after=$(rows plant.csv index 0.01 | awk -v e="$E" '$1 > e + 5 && $2 !~ /^-?0$/' | wc -l)
  after_m=$(rows plant.csv middle 0.01 | awk -v e="$E" '$1 > e + 5 && $2 !~ /^-?0$/' | wc -l)
  echo "e-stop seen by tick $E; rows with duty after it: index $after, middle $after_m"
  [[ $after -eq 0 && $after_m -eq 0 ]] || fail "duty after the emergency stop"
  echo "ok: emergency stop zeroes every finger" ;;
lockstep)
  start plant.log "$PLANT" --dds "$VA" --mode lockstep --ticks 300 --initial-deg 50 --log plant.csv
  PL=$LAST
  start gw.log "$GATEWAY" --dds "$VA" --mode lockstep --fingers index,middle
  start a.log "$COMMANDER" --dds "$VB" --fingers index --id 1 --duty 5
  start b.log "$COMMANDER" --dds "$VB" --fingers middle --id 2 --duty 5
  for _ in $(seq 400); do kill -0 "$PL" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$PL" 2>/dev/null && fail "lockstep plant did not finish 300 ticks in 40 s"
  wait "$PL" || fail "plant exited with an error"
  cat plant.log
  [[ $(($(wc -l < plant.csv) - 1)) -eq 1800 ]] || fail "expected 300 ticks x 6 fingers"
  for f in index middle; do  # every tick carries the command computed for it: +-5 by k/25
    bad=$(rows plant.csv $f 0.01 | awk '{ want = (int($1 / 25) % 2 == 0) ? "5" : "-5"; if ($2 != want) n++ } END { print n + 0 }')
    echo "$f: ticks whose duty is not the command for that tick: $bad"
    [[ $bad -eq 0 ]] || fail "lockstep lost or shifted a command"
  done
  grep -q "stale actuations 0" plant.log || fail "stale actuations in lockstep"
  echo "ok: lockstep, every tick's command applied to that tick" ;;
*) echo "unknown scenario $SCENARIO"; exit 2 ;;
esac
