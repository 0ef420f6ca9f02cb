#!/usr/bin/env bash
# run_launch.sh DOMAIN SCENARIO — the real digitus-launch, hermetic like tests/bus/run_isolated.sh:
# its own domain id, loopback only (a private network namespace when root), a scratch
# directory, Fast DDS shared-memory files removed. Needs LAUNCH, PROBE in the environment.
#   standins: sleep / crashing script / SIGTERM-ignoring script: restarts, kill path, logs
#   sigint:   SIGINT to the launcher stops every child
#   monitor:  digitus-bus-probe writers (Fast DDS and Cyclone DDS) -> the report
#   hand-MODE-VENDOR: a shipped manifest with the real nodes (hand-wall, hand-lockstep,
#             hand-emg; split = two-board.yaml; ability = ability-hand-emulated.yaml), tolerances as arguments
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 SCENARIO=$2
isolation_enter "$DOMAIN" launch
LPID=
isolation_on_exit() {  # a launcher still running (a failed check): its own stop path ends
  [[ -n "$LPID" ]] || return 0  # its children; SIGKILL only if it does not within 10 s
  kill -INT "$LPID" 2>/dev/null
  for _ in $(seq 100); do kill -0 "$LPID" 2>/dev/null || break; sleep 0.1; done
  kill -9 "$LPID" 2>/dev/null
  wait "$LPID" 2>/dev/null
}
fail() { echo "FAIL: $*"; exit 1; }
dead() {  # dead PIDFILE...: every pid written there is gone
  for f in "$@"; do
    [[ -s $f ]] || fail "no pid in $f"
    local p; p=$(cat "$f")
    kill -0 "$p" 2>/dev/null && fail "process $p ($f) still alive"
  done
  return 0
}

cat > standins.yaml <<YAML
description: stand-ins for the launcher test
grace_s: 0.5
nodes:
  - name: sleeper
    executable: sh
    args: [-c, "echo \$\$ > $WORK/sleeper.pid; echo sleeping; exec sleep 60"]
    bus_args: false
  - name: crasher
    executable: sh
    args: [-c, "echo about to crash; exit 3"]
    bus_args: false
    restart: on-failure
    max_restarts: 2
    backoff_s: 0.1
    depends_on: [sleeper]
  - name: stubborn
    executable: sh
    args: [-c, "trap '' TERM; sleep 60 & echo \$! > $WORK/grandchild.pid; echo \$\$ > $WORK/stubborn.pid; echo READY; while :; do sleep 0.05; done"]
    bus_args: false
    ready_log: READY
YAML

case $SCENARIO in
standins)
  "$LAUNCH" standins.yaml --no-monitor --duration 2 --report report.json > out.log 2>&1
  rc=$?
  cat out.log
  [[ $rc -eq 1 ]] || fail "exit $rc, wanted 1 (crasher failed for good)"
  grep -q '^\[sleeper\] sleeping' out.log || fail "no prefixed line"
  grep -q '^\[crasher\] about to crash' out.log || fail "no crasher line"
  grep -q 'stubborn ignored SIGTERM' out.log || fail "no SIGKILL path"
  [[ $(grep -c '^about to crash' logs/crasher.log) -eq 3 ]] || fail "crasher log: wanted 3 runs"
  grep -q sleeping logs/sleeper.log || fail "no sleeper log file"
  tr -d ' \n' < report.json > flat.json
  grep -q '"crasher":{[^}]*"restarts":2' flat.json || fail "report: crasher restarts != 2"
  grep -q '"stubborn":{[^}]*"restarts":0' flat.json || fail "report: stubborn restarts"
  grep -q '"latency_us"' flat.json && grep -q '"fingers"' flat.json || fail "report keys"
  dead sleeper.pid stubborn.pid grandchild.pid
  echo "standins ok" ;;
sigint)  # the stand-ins without the crasher: the run ends by SIGINT only
  sed '/- name: crasher/,/depends_on: \[sleeper\]/d' standins.yaml > sigint.yaml
  "$LAUNCH" sigint.yaml --no-monitor > out.log 2>&1 &
  LPID=$!
  for _ in $(seq 100); do [[ -s stubborn.pid && -s sleeper.pid ]] && break; sleep 0.05; done
  kill -INT "$LPID"
  wait "$LPID"; rc=$?; LPID=
  cat out.log
  grep -q 'stop requested' out.log || fail "SIGINT not seen"
  [[ $rc -eq 0 ]] || fail "exit $rc, wanted 0"
  grep -q crasher out.log && fail "the crasher was not removed"
  dead sleeper.pid stubborn.pid grandchild.pid
  echo "sigint ok" ;;
monitor)
  cat > probes.yaml <<YAML
description: probe writers on both vendors, the monitor on Cyclone DDS
nodes:
  - name: states
    executable: $PROBE
    args: [--role, writer, --topic, finger/state, --period-ms, "10", --timeout-s, "30"]
    dds: fastdds
  - name: status
    executable: $PROBE
    args: [--role, writer, --topic, system/status, --period-ms, "50", --timeout-s, "30"]
    dds: cyclonedds
    status_name: node_0
YAML
  "$LAUNCH" probes.yaml --domain "$DOMAIN" --monitor-dds cyclonedds --duration 4 \
    --report report.json > out.log 2>&1
  rc=$?
  cat out.log; cat report.json
  # No gateway in this run: every finger with states never became ACTIVE, and the critical
  # fingers (by default all those with states) fail the run with exit 1, each named.
  [[ $rc -eq 1 ]] || fail "exit $rc, wanted 1 (critical fingers never ACTIVE)"
  for f in index thumb_abduction; do
    grep -q "FAIL: critical finger $f: never became ACTIVE" out.log || fail "$f not named"
  done
  grep -q -- "--dds fastdds --domain $DOMAIN" out.log || fail "bus flags not passed"
  tr -d ' \n' < report.json > flat.json
  grep -Eq '"index":{[^}]*"states":[1-9]' flat.json || fail "no FingerState seen by the monitor"
  # (the probe's NodeStatus numbers are a function of its sequence, tests/bus/probe/samples.hpp)
  grep -Eq '"status":\{[^}]*"step_us":\{"max":-?[0-9.]+,"p50":-?[0-9.]+,"p99":-?[0-9.]+\}' flat.json ||
    fail "NodeStatus of node_0 not matched to the node 'status'"
  grep -q '"node_1":' flat.json || fail "other NodeStatus instances not reported"
  echo "monitor ok" ;;
realtime-*)  # realtime-VENDOR: the launcher at SCHED_FIFO 10 (when root): no child inherits it; a node's
  # manifest realtime: entry reaches the node as --rt-* flags, and every thread of the node,
  # the DDS vendor's too, runs at that setting; a non-node entry gets its setting before exec.
  cat > rt.yaml <<YAML
description: real-time settings per manifest entry
grace_s: 1
nodes:
  - name: plain
    executable: sh
    args: [-c, "echo \$\$ > $WORK/plain.pid; exec sleep 30"]
    bus_args: false
  - name: batch
    executable: sh
    args: [-c, "echo \$\$ > $WORK/batch.pid; exec sleep 30"]
    bus_args: false
    realtime: {policy: batch}
  - name: plant   # a real node behind a shell that records its pid (the bus flags follow "sh")
    executable: sh
    args: [-c, "echo \$\$ > $WORK/plant.pid; exec $PLANT --mode wall \"\$@\"", sh]
    realtime: {policy: fifo, priority: 21, cpus: [0]}
    ready_log: "realtime:"
YAML
  LAUNCH_RT=()
  [[ $(id -u) -eq 0 ]] && LAUNCH_RT=(chrt -f 10)  # the launcher's own policy, to not inherit
  # No fixed duration: the checks below run while the nodes are up, however slowly a loaded
  # machine starts them, and SIGINT ends the run (the launcher's own stop path).
  "${LAUNCH_RT[@]}" "$LAUNCH" rt.yaml --no-monitor --dds "${SCENARIO#realtime-}" --domain "$DOMAIN" \
    --duration 120 > out.log 2>&1 &
  LPID=$!
  for _ in $(seq 1200); do
    [[ -s plain.pid && -s batch.pid && -s plant.pid ]] && grep -q 'realtime:' logs/plant.log 2>/dev/null && break
    sleep 0.05
  done
  sleep 1  # the participant and its threads exist by now
  policy() { chrt -p "$1" | sed -n 's/.*scheduling policy: //p'; }
  prio() { chrt -p "$1" | sed -n 's/.*scheduling priority: //p'; }
  [[ $(policy "$(cat plain.pid)") == SCHED_OTHER ]] || fail "plain child: $(chrt -p "$(cat plain.pid)")"
  [[ $(policy "$(cat batch.pid)") == SCHED_BATCH ]] || fail "batch child: $(chrt -p "$(cat batch.pid)")"
  PP=$(cat plant.pid)
  grep 'realtime:' logs/plant.log
  if [[ $(id -u) -eq 0 ]]; then
    # Every thread at the node's setting, but the log's writer thread (digitus-log): output is
    # not real time, it runs at SCHED_OTHER on the node's CPUs (nodes/runtime/log_sink.hpp).
    n=0 logs=0
    for tid in $(ls /proc/"$PP"/task); do
      comm=$(cat /proc/"$PP"/task/"$tid"/comm)
      if [[ $comm == digitus-log ]]; then
        [[ $(policy "$tid") == SCHED_OTHER ]] || fail "plant log thread $tid: $(chrt -p "$tid")"
        logs=$((logs + 1))
      else
        [[ $(policy "$tid") == SCHED_FIFO && $(prio "$tid") == 21 ]] ||
          fail "plant thread $tid ($comm): $(chrt -p "$tid")"
        n=$((n + 1))
      fi
      [[ $(taskset -pc "$tid" | sed 's/.*: //') == 0 ]] || fail "plant thread $tid: $(taskset -pc "$tid")"
    done
    ((n >= 3)) || fail "the plant has $n threads; wanted its loop and the vendor's threads"
    ((logs == 1)) || fail "the plant has $logs log writer threads; wanted 1"
    echo "all $n threads of the plant at SCHED_FIFO 21 on cpu 0, its log writer at SCHED_OTHER"
  else
    grep -q 'NOT applied' logs/plant.log || fail "not root, but no 'NOT applied' line"
  fi
  kill -INT "$LPID"
  wait "$LPID"; rc=$?; LPID=
  cat out.log
  [[ $rc -eq 0 ]] || fail "launcher exit $rc"
  grep -q -- '--rt-policy fifo --rt-priority 21 --rt-cpus 0' out.log logs/plant.log ||
    fail "the node's flags were not passed"
  echo "realtime ok" ;;
cpustop-*)  # cpustop-VENDOR: the gateway's CPU watch (GatewayCore::credit_stall, docs/realtime.md).
  # hand-wall.yaml at 1 kHz with the controllers on CPU 1 and every other node on CPU 0, and
  # CPU 1 taken 8 times for 4 ms by a SCHED_FIFO 99 spin (tests/support/stop_cpu.py: what a
  # host's vCPU stop looks like from inside) while the fingers are ACTIVE. The controllers
  # answer 4 ms late, 2 ms past the 2 Ts deadline. Run twice: without the CPU watch
  # (CPU_STALL_CREDIT=0) the gateway takes that for dead controllers (SAFE transitions of cause
  # deadline, one per finger and stop: 48 or more); with it (0.01, the manifest's) the time CPU
  # 1 did not run is credited: at most a quarter of those, and none of any cause outside
  # machine stalls. Not 0: what the credit does not cover by design still goes SAFE, and the
  # host adds such stops at random (CPU 1 alone for 10-18 ms in two quiet runs: 6 deadline
  # SAFE each; the whole machine for 41 ms, longer than the 20 ms liveliness lease at 1 kHz,
  # in a loaded one: 6 liveliness SAFE, docs/realtime.md).
  [[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root (SCHED_FIFO 99 for the CPU stops and the CPU watch)"; exit 77; }
  (( $(nproc) >= 2 )) || { echo "SKIP: needs two CPUs (one stopped, one running the gateway)"; exit 77; }
  VENDOR=${SCENARIO#cpustop-}
  sed -e 's/priority: 22}/priority: 22, cpus: [1]}/' \
      -e 's/priority: \(2[134]\)\(, cpu_latency_us: 0\)\{0,1\}}/priority: \1\2, cpus: [0]}/' \
      "$DIGITUS_SOURCE_DIR/deploy/manifests/hand-wall.yaml" > cpustop.yaml
  [[ $(grep -c 'cpus: \[1\]' cpustop.yaml) -eq 1 && $(grep -c 'cpus: \[0\]' cpustop.yaml) -eq 3 &&
     $(grep -c 'cpu-stall-credit-s, "${CPU_STALL_CREDIT' cpustop.yaml) -eq 1 ]] ||
    fail "hand-wall.yaml changed: the test's edits did not apply (cpustop.yaml below)
$(cat cpustop.yaml)"
  STOPPER="$(dirname "$CHECK_REPORT")/stop_cpu.py"
  # safe_of REPORT [KEY]: SAFE transitions of all fingers, less KEY's (those in stalls)
  safe_of() { python3 -c 'import json,sys; k=sys.argv[2:]; print(sum((f.get("safe_transitions") or 0) - (f.get(k[0]) or 0 if k else 0) for f in json.load(open(sys.argv[1]))["fingers"].values()))' "$@"; }
  for CREDIT in 0 0.01; do
    rm -rf out logs
    "$LAUNCH" cpustop.yaml --domain "$DOMAIN" --dds "$VENDOR" --build-dir "$BUILD_DIR" --quiet \
      --set TS=0.001 --set CPU_STALL_CREDIT=$CREDIT --duration 12 --critical-fingers none \
      --report "report-$CREDIT.json" > "out-$CREDIT.log" 2>&1 &
    LPID=$!
    # The stops begin once the clock runs (the plant starts last) and every finger is ACTIVE.
    for _ in $(seq 600); do
      grep -q 'thumb_abduction: mode 0 -> 1' out/logs/gateway.log 2>/dev/null && break
      kill -0 "$LPID" 2>/dev/null || break
      sleep 0.05
    done
    python3 "$STOPPER" 1 --start 2 --every 0.5 --for 4 --count 8 > "stop-$CREDIT.out" 2>&1 &
    SPID=$!
    PIDS+=("$SPID")
    wait "$LPID"; rc=$?; LPID=
    wait "$SPID"; src=$?
    cat "out-$CREDIT.log" "stop-$CREDIT.out"
    grep -h 'CPU watch\|CPU stalls credited' out/logs/gateway.log || true
    [[ $rc -eq 0 ]] || fail "credit $CREDIT: launcher exit $rc"
    [[ $src -eq 0 ]] && grep -q '^stops 8 ' "stop-$CREDIT.out" || fail "credit $CREDIT: the stops did not all run"
    SAFE=$(safe_of "report-$CREDIT.json") || fail "credit $CREDIT: no report"
    OUTSIDE=$(safe_of "report-$CREDIT.json" safe_transitions_in_stalls)
    DL=$(grep -c 'mode 1 -> 2 (cause deadline)' out/logs/gateway.log)
    echo "credit $CREDIT: $SAFE SAFE transitions (raw), $DL of cause deadline, $OUTSIDE outside machine stalls"
    if [[ $CREDIT == 0 ]]; then
      ((DL >= 8)) || fail "without the CPU watch the 8 stops made $DL deadline SAFE transitions: the test shows nothing"
      grep -q 'CPU watch' out/logs/gateway.log && fail "credit 0 started a CPU watch"
      DL0=$DL
    else
      grep -q 'CPU watch: a SCHED_FIFO 99 thread on each of' out/logs/gateway.log || fail "no CPU watch"
      ((4 * DL <= DL0 && OUTSIDE == 0)) || { tail -n 40 out/logs/gateway.log
        fail "with the CPU watch: $DL deadline SAFE transitions (wanted at most $DL0 / 4), $OUTSIDE outside stalls (wanted 0)"; }
    fi
  done
  echo "cpustop ok" ;;
hand-*)  # hand-lockstep-fastdds, hand-wall-cyclonedds, two-board ...: the real nodes
  # (BUILD_DIR holds them), six DoF, the manifest's grasp sequence, tolerances in the args.
  read -r _ MODE VENDOR <<<"${SCENARIO//-/ }"
  MAX_RMSE=$3 MAX_ERR=$4 MAX_SAFE=${5:-0}
  M="$DIGITUS_SOURCE_DIR/deploy/manifests/hand-$MODE.yaml"
  [[ $MODE == split ]] && M="$DIGITUS_SOURCE_DIR/deploy/manifests/two-board.yaml"
  [[ $MODE == ability ]] && M="$DIGITUS_SOURCE_DIR/deploy/manifests/ability-hand-emulated.yaml"
  FLAGS=(--domain "$DOMAIN" --build-dir "$BUILD_DIR" --report report.json --quiet)
  # Wall clock: the run ends at 10 s whatever the fingers are doing, so a SAFE episode in its
  # last ticks (a machine stall, counted below with its cause) cannot recover before the end;
  # the launcher's end-of-run rule (--critical-fingers) is for users, the checks below apply
  # the stall attribution. Lockstep keeps the rule (every finger must end ACTIVE).
  [[ $MODE == wall || $MODE == split || $MODE == emg || $MODE == ability ]] && FLAGS+=(--duration 10 --critical-fingers none)
  [[ $VENDOR != mixed ]] && FLAGS+=(--dds "$VENDOR")
  # Real time comes from the manifests' realtime: entries (the launcher itself and its
  # one-shot jobs run at SCHED_OTHER).
  # FREEZE_MS (wall clock): machine stalls made on purpose, tests/support/freeze_nodes.py
  # stops every node (not the launcher) for FREEZE_MS, 10 times 0.5 s apart from 3 s on. The
  # launcher's stall watch does not see them, so nothing is excused: 0 SAFE transitions, and
  # at most two deadline misses per freeze beside the usual MAX_MISS.
  "$LAUNCH" "$M" "${FLAGS[@]}" > out.log 2>&1 &
  LPID=$!
  if [[ -n ${FREEZE_MS:-} ]]; then
    python3 "$(dirname "$CHECK_REPORT")/freeze_nodes.py" "$LPID" --for "$FREEZE_MS" \
      --only "${FREEZE_ONLY:-}" > freeze.out 2>&1 &
    FPID=$!
    PIDS+=("$FPID")
  fi
  wait "$LPID"; rc=$?; LPID=
  cat out.log
  if [[ -n ${FREEZE_MS:-} ]]; then
    wait "$FPID"; cat freeze.out
    grep -q '^freezes 10 ' freeze.out || fail "the freezes did not all run"
    grep -h 'ticks not published' out/logs*/*.log || true  # a plant later than Ts skips (docs/realtime.md)
  fi
  [[ $rc -eq 0 ]] || fail "launcher exit $rc"
  # Per finger: rmse, max_abs_error below the tolerances; energy known; no ACTIVE->SAFE
  # transition except those a machine stall explains (a CPU that did not run at all: the
  # launcher's StallWatch, docs/realtime.md; they are printed); (wall clock) at most MAX_MISS
  # deadline misses outside machine stalls and the start-up (0 unless the environment says
  # otherwise: misses are measured by the writers' stamps, docs/realtime.md); no restart.
  grep -E '^machine stalls|MACHINE STALL' out.log || true
  RULES=(--fingers 6 --max-rmse "$MAX_RMSE" --max-err "$MAX_ERR" --max-safe "$MAX_SAFE" --tracking --no-restarts)
  MISS=${MAX_MISS:-0}
  [[ -n ${FREEZE_MS:-} ]] && MISS=$((MISS + 20))  # a freeze longer than Ts: two ticks late or skipped
  [[ $MODE != lockstep ]] && RULES+=(--max-miss "$MISS")
  # EMG-driven: the chain's latencies measured.
  [[ $MODE == split || $MODE == emg ]] && RULES+=(--latency intent_to_command --latency intent_to_motion)
  # On failure: the report, and every node's log tail (holds and their reasons, restarts).
  python3 "$CHECK_REPORT" report.json "${RULES[@]}" || {
    cat report.json
    for f in out/logs*/*.log; do [[ -f $f ]] && { echo "----- $f (tail)"; tail -n 25 "$f"; }; done
    exit 1
  }
  echo "$SCENARIO ok (rmse <= $MAX_RMSE deg, max error <= $MAX_ERR deg on six fingers)" ;;
*) echo "unknown scenario $SCENARIO"; exit 2 ;;
esac
