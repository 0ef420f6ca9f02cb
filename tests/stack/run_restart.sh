#!/usr/bin/env bash
# run_restart.sh DOMAIN VENDOR_HAND VENDOR_CONTROL — kill -9 and restart of a real controller
# (issue 5): plant + gateway (wall mode, index and middle), digitus-trajectory replaying a set-
# point file (index ramps to 40 deg, middle to 60 deg, then both hold), one digitus-finger
# process per finger. kill -9 the index controller: index SAFE (zero duty), middle never SAFE
# and still tracking; start a new index controller: the gateway lets it take over (its
# sequence starts again), and it resumes without a jump: its first duties are small and the
# finger never moved more than two encoder counts through the whole kill and restart. A SAFE
# middle is excused only by a machine stall (the launcher's rules, stall_rules.sh).
# Hermetic like the other stack scripts. Needs PLANT, GATEWAY, TRAJECTORY, FINGER, SIM.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
source "$(dirname "$0")/../support/stall_rules.sh"
DOMAIN=$1 VA=$2 VB=$3
ISOLATION_GRACE_S=0.3
isolation_enter "$DOMAIN" restart
# The shipped manifests' priorities by role (docs/realtime.md "Start order and late joiners"):
# plant 24, gateway 23, controllers 22, trajectory 21.
RT_ROLE=(--rt-policy fifo --rt-priority)
fail() { echo "FAIL: $*"; exit 1; }
# rows FINGER: tick position duty of that finger in the plant log
rows() { awk -F, -v f="$1" 'NR > 1 && $2 == f { printf "%d %s %s\n", $1 / 0.01 + 0.5, $4, $5 }' plant.csv; }

"$SIM" --scenario seed-ramp --controllers gpc --model linear --model-out model.json > sim.log 2>&1 ||
  { cat sim.log; fail "digitus-sim"; }
printf 'time_s,index,middle\n0,0,0\n0.5,0,0\n1.5,40,60\n' > setpoints.csv
stall_watch_start 0.01  # machine stalls: the only excuse for a SAFE middle (stall_rules.sh)
start plant.log "$PLANT" "${RT_ROLE[@]}" 24 --dds "$VA" --mode wall --initial-deg 0 --log plant.csv
PL=$LAST
start gw.log "$GATEWAY" "${RT_ROLE[@]}" 23 --dds "$VA" --mode wall --fingers index,middle
start traj.log "$TRAJECTORY" "${RT_ROLE[@]}" 21 --dds "$VB" --setpoints setpoints.csv --fingers index,middle
start a1.log "$FINGER" "${RT_ROLE[@]}" 22 --dds "$VB" --finger index --model model.json --controller gpc_preview
A=$LAST
start b.log "$FINGER" "${RT_ROLE[@]}" 22 --dds "$VB" --finger middle --model model.json --controller gpc_preview
wait_for_line gw.log "finger index: mode 0 -> 1" 20 || exit 1
wait_for_line gw.log "finger middle: mode 0 -> 1" 20 || exit 1
sleep 3  # ramps done (1.5 s), holding
KILL_UP=$(cut -d' ' -f1 /proc/uptime)  # CLOCK_BOOTTIME: CLOCK_MONOTONIC on a machine that never slept
kill -9 "$A"
wait_for_line gw.log "finger index: mode 1 -> 2" 5 || fail "index did not go SAFE after its controller died"
sleep 1
START_UP=$(cut -d' ' -f1 /proc/uptime)
start a2.log "$FINGER" "${RT_ROLE[@]}" 22 --dds "$VB" --finger index --model model.json --controller gpc_preview
wait_for_line gw.log "finger index: mode 2 -> 1" 10 || fail "the restarted controller never took over"
sleep 2
kill -TERM "$PL"; wait "$PL"
grep "finger .*: mode" gw.log
safe_lines middle > judged.txt || exit 1
# When the kill and the restart were, on the plant's tick grid (to read the stalls by).
T0=$(plant_t0) || exit 1
awk -v t0="$T0" -v k="$KILL_UP" -v s="$START_UP" -v ts="$STALL_TS" \
  'BEGIN { printf "kill -9 at tick %d, restart at tick %d (+-1)\n", (k * 1e9 - t0) / (ts * 1e9), (s * 1e9 - t0) / (ts * 1e9) }'
stall_judge middle judged.txt  # middle never SAFE but where a machine stall explains it

SAFE_TICK=$(grep "finger index: mode 1 -> 2" gw.log | head -1 | grep -o 'at tick [0-9]*' | grep -o '[0-9]*$')
BACK_TICK=$(grep "finger index: mode 2 -> 1" gw.log | head -1 | grep -o 'at tick [0-9]*' | grep -o '[0-9]*$')
echo "index SAFE at tick $SAFE_TICK, active again at tick $BACK_TICK"
# Zero duty from the SAFE tick until the gateway re-activated the finger.
nz=$(rows index | awk -v a="$SAFE_TICK" -v b="$BACK_TICK" '$1 > a && $1 < b && $3 + 0 != 0' | wc -l)
[[ $nz -eq 0 ]] || fail "$nz ticks with a non-zero index duty while SAFE"
# No jump: through kill and restart, index stays within 2 counts of where it was 50 ticks
# before SAFE; the first 20 applied duties after the take-over are small (bumpless: the new
# controller starts from the measured position and duty 0).
rows index | awk -v a="$SAFE_TICK" -v b="$BACK_TICK" '
  function abs(x) { return x < 0 ? -x : x }
  $1 == a - 50 { y0 = $2 }
  $1 >= a - 50 && y0 != "" { d = abs($2 - y0); if (d > dmax) dmax = d; last = $2 }
  $1 > b && $1 <= b + 20 { if (abs($3) > umax) umax = abs($3); n++ }
  END { printf "index: largest move %.2f deg from tick %d to the end (limit 2.88), largest |duty| in the 20 ticks after take-over %.2f %% (limit 10), final %.2f deg\n", dmax, a - 50, umax, last
        exit !(y0 != "" && n == 20 && dmax <= 2.88 + 1e-9 && umax <= 10 && abs(last - 40) <= 3) }' ||
  fail "the restart was not bumpless (or index no longer at its set point)"
rows middle | awk '
  function abs(x) { return x < 0 ? -x : x }
  $1 >= 200 { e = abs($2 - 60); if (e > emax) emax = e; n++ }
  END { printf "middle: largest error from 2 s to the end %.2f deg over %d ticks (limit 3)\n", emax, n; exit !(n > 100 && emax <= 3) }' ||
  fail "middle did not keep tracking"
echo "ok: kill -9 -> SAFE, other finger unaffected, restart -> bumpless take-over"
