#!/usr/bin/env bash
# Label boards (docs/deploy.md): two-board.yaml across a network. Two network namespaces
# ("forearm" 10.200.0.1, "hand" 10.200.0.2) joined by a veth pair, addresses only inside them;
# each runs its board's part from the files `digitus-launch --board NAME --emit` wrote (its
# board.yaml: the units' command lines, node configs with real time, the board's DDS XML with
# unicast discovery only). Three runs, each with its own report per board:
#   clean    CLEAN_S (60) s at 100 Hz: 0 SAFE transitions outside machine stalls, six fingers;
#   degraded DEGRADED_S (30) s with LOSS (5 %) random loss on both receivers' INPUT (iptables
#            statistic) and DELAY_MS (2) added to what passes (NFQUEUE + nfq_delay: netem is
#            not available on these kernels; without NFQ_DELAY none, said): deadline
#            misses and SAFE transitions reported; the reliable GraspIntent recovers: every
#            change of grasp published while the hand read reached the hand board;
#   kill     the forearm namespace's processes SIGKILLed after KILL_AT_S (12) s: the hand's
#            controllers hold every finger (stale/no window), the gateway's last actuation is
#            0 duty for every finger, and every command the plant applied went through the
#            gateway (the plant's duty is the gateway's Actuation; the gateway's rejections
#            are reported).
# Multicast is checked off: no packet to 224.0.0.0/4 leaves either namespace (iptables counter).
# Usage: run_boards.sh DOMAIN. Env: LAUNCH, BUILD_DIR, DIGITUS_SOURCE_DIR, NFQ_DELAY. Root; skips (77)
# without root, ip netns or iptables.
set -euo pipefail
: "${LAUNCH:?}" "${BUILD_DIR:?}" "${DIGITUS_SOURCE_DIR:?}"
domain="$1"
check_report="$(cd "$(dirname "$0")/../support" && pwd)/check_report.py"
[ "$(id -u)" -eq 0 ] || { echo "SKIPPED: network namespaces need root"; exit 77; }
command -v iptables >/dev/null || { echo "SKIPPED: iptables missing (deploy/install-deps.sh)"; exit 77; }
ip netns list >/dev/null 2>&1 || { echo "SKIPPED: ip netns not usable"; exit 77; }
manifest="$DIGITUS_SOURCE_DIR/deploy/manifests/two-board.yaml"
clean_s="${CLEAN_S:-60}" degraded_s="${DEGRADED_S:-30}" kill_total_s="${KILL_S:-22}" kill_at_s="${KILL_AT_S:-12}"
loss="${LOSS:-0.05}"
work=$(mktemp -d /tmp/digitus-boards.XXXXXX)
fa="dgfa$$" hd="dghd$$"
cleanup() {
  for ns in "$fa" "$hd"; do
    if ip netns list | grep -qw "$ns"; then
      ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null || true
      ip netns del "$ns" 2>/dev/null || true
    fi
  done
  rm -rf /dev/shm/fastrtps_* 2>/dev/null || true
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The programs where the emitted files say they are (a board's /usr/bin).
mkdir -p "$work/bin"
for p in nodes/plant/digitus-plant nodes/gateway/digitus-gateway nodes/finger/digitus-finger \
         nodes/trajectory/digitus-trajectory nodes/intent/digitus-intent \
         nodes/emg_source/digitus-emg-source tools/digitus-sim/digitus-sim \
         tools/digitus-train/digitus-train; do
  [ -x "$BUILD_DIR/$p" ] || fail "$BUILD_DIR/$p not built"
  ln -s "$BUILD_DIR/$p" "$work/bin/"
done
for b in forearm hand; do
  "$LAUNCH" "$manifest" --board "$b" --emit "$work/$b" --etc-dir "$work/$b/etc" \
    --state-dir "$work/$b/state" --bin-dir "$work/bin" --domain "$domain" >/dev/null
  mkdir -p "$work/$b/state"
done

ip netns add "$fa"
ip netns add "$hd"
ip link add "vfa$$" type veth peer name "vhd$$"
ip link set "vfa$$" netns "$fa"
ip link set "vhd$$" netns "$hd"
ip -n "$fa" addr add 10.200.0.1/24 dev "vfa$$"
ip -n "$hd" addr add 10.200.0.2/24 dev "vhd$$"
for ns in "$fa" "$hd"; do
  ip -n "$ns" link set lo up
  ip netns exec "$ns" iptables -A OUTPUT -d 224.0.0.0/4 -j ACCEPT  # counts multicast sent
done
ip -n "$fa" link set "vfa$$" up
ip -n "$hd" link set "vhd$$" up

vendor_of() { sed -n 's/^DIGITUS_DDS=//p' "$work/$1/etc/board.env"; }
# run_board BOARD RUN DURATION: that board's digitus-launch in its namespace, in the background
# (its pid in last_pid).
run_board() {
  local b="$1" run="$2" d="$3" ns
  ns=$([ "$b" = forearm ] && echo "$fa" || echo "$hd")
  mkdir -p "$work/$run"
  ip netns exec "$ns" env -u ROS_DISCOVERY_SERVER \
    DIGITUS_DDS_PROFILE="$work/$b/etc/dds/{vendor}.xml" SKIP_DEFAULT_XML_FILE=1 \
    "$LAUNCH" "$work/$b/etc/board.yaml" --duration "$d" --monitor-dds "$(vendor_of "$b")" \
    --out-dir "$work/$b/state" --report "$work/$run/$b.json" --quiet \
    $([ "$b" = forearm ] && echo "--no-stall-watch --critical-fingers none") \
    >"$work/$run/$b.log" 2>&1 &
  last_pid=$!
}
# The forearm first (its set-up: synthetic EMG, training), the hand once the EMG source is up,
# so that the hand's clock (the plant) starts last, as on one machine (docs/realtime.md).
start_pair() {  # start_pair RUN DURATION: sets fa_pid, hd_pid
  local run="$1" d="$2"
  rm -rf "$work/forearm/state/logs" "$work/hand/state/logs" "$work/hand/state/plant-split.csv"
  run_board forearm "$run" $((d + 25))
  fa_pid=$last_pid
  for _ in $(seq 1 120); do
    grep -q "frames/s" "$work/forearm/state/logs/emg.log" 2>/dev/null && break
    sleep 0.5
  done
  grep -q "frames/s" "$work/forearm/state/logs/emg.log" 2>/dev/null || fail "$run: forearm EMG source not up"
  run_board hand "$run" "$d"
  hd_pid=$last_pid
}
stop_forearm() { ip netns pids "$fa" | xargs -r kill -TERM 2>/dev/null || true; }

summary() {  # summary RUN: one line per board from its report
  python3 - "$work/$1" "$1" <<'PY'
import json, os, sys
d, run = sys.argv[1], sys.argv[2]
for b in ("forearm", "hand"):
    p = os.path.join(d, b + ".json")
    if not os.path.exists(p): print(f"{run} {b}: no report"); continue
    r = json.load(open(p))
    f = r.get("fingers", {})
    miss = sum(v.get("deadline_misses", 0) or 0 for v in f.values())
    safe = sum(v.get("safe_transitions", 0) or 0 for v in f.values())
    lat = r.get("latency_us", {})
    i2c = lat.get("intent_to_command") or {}
    s2a = lat.get("state_to_actuation") or {}
    g = r.get("gateway", {})
    print(f"{run} {b}: exit {r.get('exit_code')}, fingers {len(f)}, deadline misses {miss} "
          f"(per finger {sorted((v.get('deadline_misses') or 0) for v in f.values())}), SAFE {safe}, "
          f"intents seen {i2c.get('count', 0)}, intent->command p50/p99 {i2c.get('p50')}/{i2c.get('p99')} us, "
          f"state->actuation p50/p99 {s2a.get('p50')}/{s2a.get('p99')} us, gateway {json.dumps(g.get('verdicts', g))}")
PY
}

# --- clean link ---------------------------------------------------------------------------
# The hand's run also covers its set-up (the model design, ~10 s): SETUP_S more.
setup_s="${SETUP_S:-15}"
start_pair clean $((clean_s + setup_s))
wait "$hd_pid" || { tail -30 "$work/clean/hand.log"; fail "clean: hand run failed"; }
stop_forearm; wait "$fa_pid" || true
summary clean | tee "$work/clean/summary.txt"
# Six fingers, no SAFE transition and no deadline miss outside machine stalls (a CPU that did
# not run at all, the hand launcher's StallWatch: the rule of every stack test,
# tests/support/check_report.py), no critical failure. On failure the hand launcher's summary
# (incidents, stalls) is shown.
python3 "$check_report" "$work/clean/hand.json" --fingers 6 --max-safe 0 --max-miss 0 --no-critical ||
  { sed -n '/^fingers$/,$p' "$work/clean/hand.log"; fail "clean link"; }

mc=$(for ns in "$fa" "$hd"; do ip netns exec "$ns" iptables -L OUTPUT -v -x -n | awk '/224.0.0.0/ {print $1}'; done | paste -sd/)
echo "clean: multicast packets sent forearm/hand: $mc"
[ "$mc" = "0/0" ] || fail "multicast left a board namespace: $mc"

# --- degraded link: loss and delay on both receivers -------------------------------------
# Loss: iptables statistic. Delay: what passes goes to NFQUEUE 0, where nfq_delay (this
# directory; netem is not in these kernels) holds each packet DELAY_MS before letting it go.
veth_of() { [ "$1" = "$fa" ] && echo "vfa$$" || echo "vhd$$"; }
for ns in "$fa" "$hd"; do
  ip netns exec "$ns" iptables -A INPUT -i "$(veth_of "$ns")" \
    -m statistic --mode random --probability "$loss" -j DROP
done
delay_ms="${DELAY_MS:-2}" nfq_pids=()
if [ -n "${NFQ_DELAY:-}" ] && [ "$delay_ms" != 0 ]; then
  for ns in "$fa" "$hd"; do
    ip netns exec "$ns" iptables -A INPUT -i "$(veth_of "$ns")" -j NFQUEUE --queue-num 0 --queue-bypass
    ip netns exec "$ns" "$NFQ_DELAY" --queue 0 --delay-ms "$delay_ms" > "$work/nfq-$ns.log" 2>&1 &
    nfq_pids+=($!)
  done
  for ns in "$fa" "$hd"; do
    for _ in $(seq 1 50); do grep -q ready "$work/nfq-$ns.log" 2>/dev/null && break; sleep 0.1; done
    grep -q ready "$work/nfq-$ns.log" || { cat "$work/nfq-$ns.log"; fail "nfq_delay did not start in $ns"; }
  done
  delay_note="$delay_ms ms added on both receivers (nfq_delay)"
else
  delay_note="NO added delay: nfq_delay not built (libnetfilter-queue-dev: deploy/install-deps.sh) or DELAY_MS=0"
fi
start_pair degraded $((degraded_s + setup_s))
wait "$hd_pid" || echo "degraded: hand launcher exit $? (reported, not a failure)"
stop_forearm; wait "$fa_pid" || true
if [ ${#nfq_pids[@]} -gt 0 ]; then
  kill -TERM "${nfq_pids[@]}" 2>/dev/null || true
  for p in "${nfq_pids[@]}"; do wait "$p" || true; done
  for ns in "$fa" "$hd"; do
    echo "degraded: $([ "$ns" = "$fa" ] && echo forearm || echo hand) receiver: $(tail -1 "$work/nfq-$ns.log")"
    ip netns exec "$ns" iptables -D INPUT -i "$(veth_of "$ns")" -j NFQUEUE --queue-num 0 --queue-bypass
  done
fi
drops=$(for ns in "$fa" "$hd"; do ip netns exec "$ns" iptables -L INPUT -v -x -n | awk '/statistic/ {print $1}'; done | paste -sd/)
echo "degraded: $loss loss, packets dropped forearm/hand $drops; $delay_note"
summary degraded | tee "$work/degraded/summary.txt"
python3 - "$work/degraded" <<'PY' || fail "degraded link: reliable intents"
import json, os, sys
d = sys.argv[1]
fa = json.load(open(os.path.join(d, "forearm.json")))
hd = json.load(open(os.path.join(d, "hand.json")))
n_fa = (fa["latency_us"].get("intent_to_command") or {}).get("count", 0)
n_hd = (hd["latency_us"].get("intent_to_command") or {}).get("count", 0)
print(f"degraded: intents with a command seen on the forearm {n_fa}, on the hand {n_hd}")
assert n_hd > 0, "no intent reached the hand board through the lossy link"
# The reliable topic recovers: every change of grasp the forearm's intent node published
# while the hand's monitor was reading (its seq range; the forearm's monitor reads it on the
# board itself, without the link) reached the hand board, as its own sample or as a later
# sample of the same grasp before the next change (keep last 1: a newer sample replaces one
# not yet repaired).
fi, hi = fa["intents"], hd["intents"]
lo, up = hi["first_seq"], hi["last_seq"]
fch = fi["changes"]
missed, later = [], []
window = 0
for i, (q, g) in enumerate(fch):
    if not (lo < q <= up):
        continue
    window += 1
    nxt = fch[i + 1][0] if i + 1 < len(fch) else float("inf")
    got = [hq for hq, hg in hi["changes"] if hg == g and q <= hq < nxt]
    if not got:
        missed.append([q, g])
    elif got[0] > q:
        later.append(got[0] - q)
span = up - lo + 1
print(f"degraded: GraspIntent (reliable, keep last 1) samples seq {lo}..{up}: {hi['samples']} of "
      f"{span} reached the hand ({span - hi['samples']} replaced by a newer one before repair or lost); "
      f"grasp changes {window}: {window - len(missed) - len(later)} with their own sample, "
      f"{len(later)} through a later sample (seq +{max(later) if later else 0} at most), missed {len(missed)} {missed}")
assert window > 0, "no grasp change while the hand board read intents"
assert not missed, f"grasp changes that never reached the hand board: {missed}"
PY
for ns in "$fa" "$hd"; do ip netns exec "$ns" iptables -D INPUT 1; done

# --- the forearm board dies ---------------------------------------------------------------
start_pair kill $((kill_total_s + setup_s))
for _ in $(seq 1 120); do  # the kill counts from the hand's plant start
  grep -q . "$work/hand/state/plant-split.csv" 2>/dev/null && break
  sleep 0.5
done
sleep "$kill_at_s"
ip netns pids "$fa" | xargs -r kill -9
echo "kill: forearm namespace processes SIGKILLed at ~${kill_at_s} s"
wait "$hd_pid" || echo "kill: hand launcher exit $? (reported)"
wait "$fa_pid" 2>/dev/null || true
summary kill | tee "$work/kill/summary.txt"
python3 - "$work/kill/hand.json" "$work/hand/state/plant-split.csv" "$work/hand/state/logs/controllers.log" <<'PY' || fail "forearm lost"
import csv, json, sys
r = json.load(open(sys.argv[1]))
text = r["nodes"]["controllers"].get("text") or ""
print(f"kill: controllers' last status: {text!r}")
# NodeStatus.text holds 127 characters: the six fingers' entries are cut after the fourth. The
# text names no running finger; the plant's duty below covers all six.
assert "hold" in text and "running" not in text, "a finger still runs after the trajectory was lost"
rows = list(csv.DictReader(open(sys.argv[2])))
t_end = max(float(x["t"]) for x in rows)
tail = [x for x in rows if float(x["t"]) > t_end - 2.0]
dmax = max(abs(float(x["duty"])) for x in tail)
fingers = sorted({x["finger"] for x in tail})
print(f"kill: |duty| applied by the plant over the last 2 s, fingers {fingers}: max {dmax:.3f} %")
assert len(fingers) == 6, fingers
assert dmax < 1e-9, "a finger is still driven after the trajectory was lost"
g = r.get("gateway", {})
print(f"kill: gateway verdicts {json.dumps(g.get('verdicts'))}")
PY
echo "PASS"
