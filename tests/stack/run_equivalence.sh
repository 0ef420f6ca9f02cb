#!/usr/bin/env bash
# run_equivalence.sh DOMAIN VENDOR_HAND VENDOR_CONTROL [CONTROLLER [freeze]] — lockstep
# equivalence (issue 5): the
# paper's seed ramp on the index finger, once offline (digitus-sim, one process, no bus) and
# once distributed (digitus-plant + digitus-gateway on VENDOR_HAND, digitus-trajectory
# replaying the same reference + digitus-finger on VENDOR_CONTROL, all in lockstep), must give
# the same set point, position and duty at every tick, to 1e-9: the transport must not change
# the control. Hermetic like the other stack scripts. Needs SIM, PLANT, GATEWAY, TRAJECTORY,
# FINGER in the environment. With `freeze`, the controller, the trajectory and the gateway are
# each stopped (SIGSTOP) for 0.3 s during the run, past the command lease (100 ms): a loaded
# machine on purpose, which lockstep must not notice (docs/gateway.md, liveliness).
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 VA=$2 VB=$3 CONTROLLER=${4:-gpc_preview} FREEZE=${5:-}
[[ -z $FREEZE || $FREEZE == freeze ]] || { echo "run_equivalence.sh: 5th argument '$FREEZE': allowed 'freeze' or none"; exit 2; }
ISOLATION_GRACE_S=0.3
isolation_enter "$DOMAIN" equivalence
fail() { echo "FAIL: $*"; exit 1; }

# Offline: the model is identified from the simulated PRBS experiment (the default); the
# gateway's duty rules sit between controller and plant as in the stack (--gateway-limits); the
# reference is written as a set-point file, the run as CSV (t, w, y_<c>, u_<c>).
"$SIM" --scenario seed-ramp --finger index --controllers "$CONTROLLER" --gateway-limits --model-out model.json \
  --setpoints-out setpoints.csv --csv offline > sim.log 2>&1 || { cat sim.log; fail "digitus-sim"; }
TICKS=$(($(wc -l < offline/seed-ramp.csv) - 1))
echo "offline: $TICKS ticks"; grep -A2 "^controller" sim.log

start gw.log "$GATEWAY" --dds "$VA" --mode lockstep --fingers index
GW=$LAST
start traj.log "$TRAJECTORY" --dds "$VB" --setpoints setpoints.csv --fingers index
TR=$LAST
start finger.log "$FINGER" --dds "$VB" --finger index --model model.json --controller "$CONTROLLER" --lockstep
FG=$LAST
wait_for_line finger.log "up (" 20 || exit 1
wait_for_line traj.log "up (" 20 || exit 1
"$PLANT" --dds "$VA" --mode lockstep --ticks "$TICKS" --initial-deg 0 --log plant.csv > plant.log 2>&1 &
PL=$!
PIDS+=("$PL")
if [[ $FREEZE == freeze ]]; then
  # From tick ~200 on (a quiet machine runs ~1 tick per ms in lockstep), 0.1 s apart.
  for _ in $(seq 1500); do (($(wc -l < plant.csv 2>/dev/null || echo 0) > 1200)) && break; sleep 0.02; done
  for p in "$FG" "$TR" "$GW"; do
    kill -STOP "$p"; sleep 0.3; kill -CONT "$p"; sleep 0.1
  done
  # Each stop must have fallen inside the run, or the test saw nothing.
  kill -0 "$PL" 2>/dev/null || fail "the lockstep run ended before the last freeze: nothing was tested"
fi
for _ in $(seq 600); do kill -0 "$PL" 2>/dev/null || break; sleep 0.1; done
kill -0 "$PL" 2>/dev/null && fail "the lockstep plant did not finish $TICKS ticks in 60 s"
wait "$PL" || fail "digitus-plant exited with an error"
cat plant.log

# Tick by tick: offline row k+2 (after the header) against the plant's index row of tick k.
awk -F, 'NR > 1 && $2 == "index" { print $3 "," $4 "," $5 }' plant.csv > distributed.csv
awk -F, 'NR > 1 { print $2 "," $3 "," $4 }' offline/seed-ramp.csv > offline.csv
[[ $(wc -l < distributed.csv) -eq $TICKS ]] ||
  fail "the plant logged $(wc -l < distributed.csv) index ticks, offline has $TICKS"
paste -d, offline.csv distributed.csv | awk -F, -v tol=1e-9 '
  function abs(x) { return x < 0 ? -x : x }
  { k = NR - 1
    dw = abs($1 - $4); dy = abs($2 - $5); du = abs($3 - $6)
    if ($4 == "") { dw = 0; unknown++ }  # the plant logs w from the windows it saw: a
                                          # window it has not yet received is no fault
    if (dw > mw) mw = dw; if (dy > my) my = dy; if (du > mu) mu = du
    if ((dw > tol || dy > tol || du > tol) && bad++ < 5)
      printf "tick %d: offline w %s y %s u %s, distributed w %s y %s u %s\n", k, $1, $2, $3, $4, $5, $6
    if (abs($3) > 0.5) moving++ }
  END { printf "ticks %d, max |dw| %.3g (w unknown at the plant on %d ticks), max |dy| %.3g deg, max |du| %.3g %%, ticks with |u| > 0.5 %%: %d, mismatches %d\n", NR, mw, unknown, my, mu, moving, bad
        exit (bad > 0 || moving < 100 || unknown > 10) }' || fail "the distributed run differs from the offline one"
if [[ $FREEZE == freeze ]]; then
  # The controller's 0.3 s stop outlived its lease: the gateway saw it (and kept the finger).
  grep "lost liveliness: counted" gw.log || fail "the gateway saw no liveliness loss: the freeze did not outlast the lease"
  ! grep -q "finger index: mode 1 -> 2" gw.log || fail "index went SAFE in lockstep"
fi
echo "ok: distributed lockstep == offline digitus-sim, sample for sample (1e-9)${FREEZE:+, through a 0.3 s stop of the controller, the trajectory and the gateway}"
