#!/usr/bin/env bash
# bench_stack.sh [--load N] [--manifests hand-wall,hand-emg] [--rates 0.01,0.001]
#                [--dispatch thread|listener] [--security] [BUILD_DIR] [SECONDS] [VENDOR]
# A benchmark, not a test (issue 10): the whole six-DoF stack under digitus-launch in wall
# mode, real processes on DDS, for SECONDS (default 60) per case. Cases: every manifest
# (hand-wall: scripted grasps; hand-emg: the full EMG chain, its training one-shots run during
# the start) at every sample time (100 Hz and 1 kHz), each with N SCHED_OTHER busy loops
# running for the whole case (--load N, default 0). Real time comes from the manifests'
# realtime: entries; --dispatch sets DIGITUS_DISPATCH for every node (docs/realtime.md).
# --security runs hand-wall with DDS Security (tests/security/hand-secure.yaml, credentials
# from digitus-pki in the case's directory; docs/security.md); other manifests are refused.
# Prints each run's table and, at the end, one line per case: ticks, deadline misses per
# finger (max; outside machine stalls), SAFE transitions, state->actuation p50/p99, machine
# stalls, the gateway's stale commands, UDP datagrams the kernel dropped. Reports in OUT
# (default out/bench-stack). Loopback only in a private network namespace when root, domain 90.
# Targets (issue 10), 60 s per case on 2 cores: 100 Hz quiet and loaded: 0 misses, 0 SAFE,
# state->actuation p99 < 1 ms; 1 kHz quiet and loaded: 0 SAFE, < 1 miss per 10,000 ticks.
set -uo pipefail
source "$(dirname "$0")/../../tests/support/dds_isolation.sh" "$@"
shift
LOAD=0 MANIFESTS=hand-wall,hand-emg RATES=0.01,0.001 DISPATCH= SECURITY=
while [[ ${1:-} == --* ]]; do
  case $1 in
  --load) LOAD=$2; shift 2 ;;
  --manifests) MANIFESTS=$2; shift 2 ;;
  --rates) RATES=$2; shift 2 ;;
  --dispatch) DISPATCH=$2; shift 2 ;;
  --security) SECURITY=-secure; shift ;;
  *) echo "bench_stack.sh: unknown option $1 (allowed: --load N, --manifests a,b, --rates" \
       "ts,ts, --dispatch thread|listener, --security)"; exit 2 ;;
  esac
done
[[ $LOAD =~ ^[0-9]+$ ]] || { echo "bench_stack.sh: --load wants a count, got '$LOAD'"; exit 2; }
# Datagrams the kernel dropped at a full receive buffer or for lack of memory (RcvbufErrors +
# MemErrors of /proc/net/snmp: this network namespace's, udp(7)); a best-effort sample lost.
udp_drops() {
  awk '/^Udp:/ { if (!h) { for (i = 2; i <= NF; i++) c[$i] = i; h = 1 } else
       { print $c["RcvbufErrors"] + $c["MemErrors"]; exit } }' /proc/net/snmp
}
HERE=$(cd "$(dirname "$0")" && pwd)
SRC=$(cd "$HERE/../.." && pwd)
B=$(cd "${1:-$SRC/build}" && pwd) SEC=${2:-60} V=${3:-cyclonedds}
OUT=${OUT:-$SRC/out/bench-stack}
mkdir -p "$OUT" && OUT=$(cd "$OUT" && pwd)  # absolute: isolation_enter changes the cwd
isolation_enter 90 bench-stack
[[ -n $DISPATCH ]] && export DIGITUS_DISPATCH=$DISPATCH
LOADERS=()
isolation_on_exit() { for p in "${LOADERS[@]}"; do kill "$p" 2>/dev/null; done; }
echo "host: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), vendor $V, ${SEC} s per case," \
  "$LOAD busy loop(s), dispatch ${DISPATCH:-default}; real time from the manifests"
SUMMARY=()
for M in ${MANIFESTS//,/ }; do
  for TS in ${RATES//,/ }; do
    HZ=$(awk -v t="$TS" 'BEGIN { printf "%d", 1 / t + 0.5 }')
    R="$OUT/$M$SECURITY-$HZ-hz-load$LOAD"
    rm -rf "$R"; mkdir -p "$R"
    MF="$SRC/deploy/manifests/$M.yaml"
    if [[ -n $SECURITY ]]; then
      [[ $M == hand-wall ]] || { echo "bench_stack.sh: --security runs hand-wall only, not $M"; exit 2; }
      MF="$SRC/tests/security/hand-secure.yaml"
      "$B/tools/digitus-pki/digitus-pki" "$MF" --out-dir "$R" --build-dir "$B" > "$R/pki.log" 2>&1 ||
        { cat "$R/pki.log"; exit 1; }
    fi
    LOADERS=()
    for _ in $(seq 1 "$LOAD"); do  # SCHED_OTHER busy loops, stopped by pid after the case
      bash -c 'while :; do :; done' &
      LOADERS+=($!)
    done
    echo
    echo "===== $M$SECURITY, wall mode, Ts $TS s ($HZ Hz), $SEC s, $LOAD busy loop(s)"
    UDP0=$(udp_drops)
    "$B/tools/digitus-launch/digitus-launch" "$MF" \
      --build-dir "$B" --out-dir "$R" --dds "$V" --domain 90 --set TS="$TS" --duration "$SEC" \
      --report "$R/report.json" --quiet
    echo "rc $?; node summaries (from their logs):"
    DROPS=$(( $(udp_drops) - UDP0 ))
    grep -h "stopped" "$R"/logs*/*.log | sed 's/^/  /'
    for p in "${LOADERS[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
    LOADERS=()
    SUMMARY+=("$(python3 - "$R/report.json" "$M$SECURITY" "$HZ" "$LOAD" "$DROPS" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = list(r["fingers"].values())
def worst(k, minus=None):
    return max((v.get(k) or 0) - ((v.get(minus) or 0) if minus else 0) for v in f)
lat = r["latency_us"]["state_to_actuation"] or {}
mc = r.get("machine") or {}
print(f"{sys.argv[2]:9} {sys.argv[3]:>5} Hz, {sys.argv[4]} busy: ticks {worst('states')}, "
      f"misses/finger max {worst('deadline_misses')} "
      f"({worst('deadline_misses', 'deadline_misses_in_stalls')} outside machine stalls, "
      f"{worst('deadline_misses_at_start')} at start), SAFE/finger max "
      f"{worst('safe_transitions')} ({worst('safe_transitions', 'safe_transitions_in_stalls')} "
      f"outside stalls), state->actuation p50 {lat.get('p50') or 0:.0f} us p99 "
      f"{lat.get('p99') or 0:.0f} us, machine stalls {mc.get('count')} "
      f"(max {mc.get('max_ms') or 0:.1f} ms; kernel preemption "
      f"{mc.get('kernel_preemption') or 'unknown'}), gateway stale commands "
      f"{(r.get('gateway') or {}).get('stale_commands')} (all fingers), UDP receive drops "
      f"{sys.argv[5]}"
      + ("" if all(v.get("ever_active") for v in f) else
         f"; NOT CONTROLLED: {sum(not v.get('ever_active') for v in f)} finger(s) never ACTIVE"))
PY
)")
  done
done
echo
echo "===== summary ($V, ${SEC} s per case, dispatch ${DISPATCH:-default})"
printf '%s\n' "${SUMMARY[@]}"
echo "reports: $OUT/<manifest>-<Hz>-hz-load$LOAD/report.json"
