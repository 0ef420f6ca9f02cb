#!/usr/bin/env bash
# run_isolated.sh DOMAIN SCENARIO VENDOR_A VENDOR_B — one bus scenario, hermetic:
# its own domain id, loopback-only settings, a private network namespace when root
# (unshare -n, only lo), a scratch working directory, every child reaped, and the Fast DDS
# shared-memory files it created removed. Needs PROBE (and TOPIC_TOOL, BENCH) in the env.
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 SCENARIO=$2 VA=$3 VB=$4
isolation_enter "$DOMAIN" bus

finish() {  # finish PID LOG : wait for a reader, show its output, return its status
  wait "$1"; local rc=$?
  cat "$2"
  return $rc
}
expect_fail() {  # expect_fail PATTERN cmd... : must exit non-zero with PATTERN on stderr/stdout
  local pat=$1; shift
  local out rc
  out=$("$@" 2>&1) && rc=0 || rc=$?
  if [[ $rc -eq 0 ]] || ! grep -q -- "$pat" <<<"$out"; then
    echo "FAIL: '$*' exited $rc, wanted non-zero with '$pat'; output:"; echo "$out"; return 1
  fi
  echo "ok (exit $rc): $(grep -m1 -- "$pat" <<<"$out")"
}

case $SCENARIO in
interop)  # every type, every key, VA writes, VB reads
  start reader.log "$PROBE" --dds "$VB" --role check --topic all --timeout-s 25
  R=$LAST
  start writer.log "$PROBE" --dds "$VA" --role writer --topic all --timeout-s 40
  finish $R reader.log ;;
batch)  # VA writes six keyed samples per round with Send::kBatch and flushes 150 ms later:
  # with a Cyclone writer they wait for the flush and arrive together; Fast DDS 2.9 has no
  # batching and sends each at once (docs/bus.md)
  HELD=$([[ $VA == cyclonedds ]] && echo yes || echo no)
  start reader.log "$PROBE" --dds "$VB" --role batch-reader --expect-held "$HELD" --timeout-s 25
  R=$LAST
  wait_for_line reader.log READY 20 || exit 1
  start writer.log "$PROBE" --dds "$VA" --role batch-writer --timeout-s 20
  finish $R reader.log ;;
fault)  # kill -9 the writer; deadline 50 ms, lease 100 ms, slack 150 ms
  Q=(--topic finger/command --topic-name test/fault --deadline-ms 50 --lease-ms 100)
  start reader.log "$PROBE" --dds "$VB" --role fault "${Q[@]}" --slack-ms 150 --timeout-s 25
  R=$LAST
  start writer.log "$PROBE" --dds "$VA" --role writer "${Q[@]}" --period-ms 10 --timeout-s 40
  W=$LAST
  wait_for_line reader.log READY 20 || exit 1
  sleep 0.5
  kill -9 "$W"
  finish $R reader.log ;;
teardown)  # a reader destroyed while its callback runs waits for it, in each vendor
  "$PROBE" --dds "$VA" --role teardown || exit 1
  "$PROBE" --dds "$VB" --role teardown ;;
owner)  # exclusive ownership: strong (20) dies, weak (10) takes the instance
  Q=(--topic finger/command --topic-name test/owner --exclusive --lease-ms 100 --only-key 1)
  start reader.log "$PROBE" --dds "$VB" --role owner "${Q[@]}" --slack-ms 500 --timeout-s 25
  R=$LAST
  start weak.log "$PROBE" --dds "$VA" --role writer "${Q[@]}" --strength 10 --period-ms 10 --timeout-s 40
  start strong.log "$PROBE" --dds "$VA" --role writer "${Q[@]}" --strength 20 --period-ms 10 --timeout-s 40
  S=$LAST
  wait_for_line reader.log READY 20 || exit 1
  kill -9 "$S"
  finish $R reader.log ;;
incompat)  # best-effort writer, reliable reader: an event and a log line naming RELIABILITY
  start reader.log "$PROBE" --dds "$VB" --role incompat --topic finger/state --reliable \
    --expect-policy RELIABILITY --timeout-s 20
  R=$LAST
  start writer.log "$PROBE" --dds "$VA" --role writer --topic finger/state --timeout-s 40
  finish $R reader.log || exit 1
  grep -q "incompatible QoS, policy RELIABILITY" reader.log || { echo "no log line"; exit 1; }
  # Exclusive reader, shared writer: OWNERSHIP; 10 ms requested vs 20 ms offered: DEADLINE.
  start reader2.log "$PROBE" --dds "$VB" --role incompat --topic sim/clock --exclusive \
    --expect-policy OWNERSHIP --timeout-s 20
  R=$LAST
  start writer2.log "$PROBE" --dds "$VA" --role writer --topic sim/clock --timeout-s 40
  finish $R reader2.log || exit 1
  start reader3.log "$PROBE" --dds "$VB" --role incompat --topic emg/frames --deadline-ms 10 \
    --expect-policy DEADLINE --timeout-s 20
  R=$LAST
  start writer3.log "$PROBE" --dds "$VA" --role writer --topic emg/frames --deadline-ms 20 --timeout-s 40
  finish $R reader3.log ;;
badconfig)
  printf '<?xml version="1.0"?>\n<not-a-profile><oops>\n' > broken.xml
  printf 'this is not xml at all\n' > garbage.xml
  printf '<CycloneDDS><Domain id="any"><Bogus>1</Bogus></Domain></CycloneDDS>\n' > cyclone-bad.xml
  set -e
  expect_fail "unknown DDS vendor 'opendds'" "$PROBE" --dds opendds --role bad-write
  expect_fail "allowed: 0..232" "$PROBE" --dds "$VA" --domain 233 --role bad-write
  expect_fail "allowed: 0..232" "$PROBE" --dds "$VB" --domain -1 --role bad-write
  for v in "$VA" "$VB"; do
    expect_fail "cannot be opened" "$PROBE" --dds "$v" --dds-profile /nonexistent/{vendor}.xml --role bad-write
    expect_fail "profile 'broken.xml' is not" "$PROBE" --dds "$v" --dds-profile broken.xml --role bad-write
    expect_fail "profile 'garbage.xml' is not" "$PROBE" --dds "$v" --dds-profile garbage.xml --role bad-write
    "$PROBE" --dds "$v" --role bad-write  # a sequence over its bound: kTooLong, nothing sent
  done
  expect_fail "rejected the configuration in 'cyclone-bad.xml'" "$PROBE" --dds cyclonedds \
    --dds-profile cyclone-bad.xml --role bad-write
  # The Cyclone file handed to Fast DDS (and the reverse) is refused, not half-used.
  expect_fail "is not" "$PROBE" --dds fastdds \
    --dds-profile "$DIGITUS_SOURCE_DIR/deploy/dds/cyclonedds-loopback.xml" --role bad-write
  expect_fail "is not a Cyclone configuration" "$PROBE" --dds cyclonedds \
    --dds-profile "$DIGITUS_SOURCE_DIR/deploy/dds/fastdds-loopback.xml" --role bad-write ;;
profiles)  # the loopback profiles of deploy/dds connect across vendors
  P="$DIGITUS_SOURCE_DIR/deploy/dds/{vendor}-loopback.xml"
  start reader.log "$PROBE" --dds "$VB" --dds-profile "$P" --role check --topic finger/state --timeout-s 20
  R=$LAST
  start writer.log "$PROBE" --dds "$VA" --dds-profile "$P" --role writer --topic finger/state --timeout-s 40
  finish $R reader.log || exit 1
  start reader2.log "$PROBE" --dds "$VA" --dds-profile "$P" --role check --topic trajectory/window --timeout-s 20
  R=$LAST
  start writer2.log "$PROBE" --dds "$VB" --dds-profile "$P" --role writer --topic trajectory/window --timeout-s 40
  finish $R reader2.log ;;
multiboard)  # two "boards": this namespace (10.200.0.1) and a child one (10.200.0.2) on a veth
  [[ $(id -u) -eq 0 ]] && command -v ip >/dev/null ||
    { echo "SKIP: needs root and ip for network namespaces"; exit 77; }
  ip link add dgt_a type veth peer name dgt_b || exit 1
  ip addr add 10.200.0.1/24 dev dgt_a && ip link set dgt_a up
  for v in fastdds cyclonedds; do  # board B's files: the same with the two addresses swapped
    sed -e 's/10\.200\.0\.1/@A@/g; s/10\.200\.0\.2/10.200.0.1/g; s/@A@/10.200.0.2/g' \
      "$DIGITUS_SOURCE_DIR/deploy/dds/$v-multiboard.xml" > "board-b-$v.xml"
  done
  unshare -n -- bash -c 'while ! ip link show dgt_b >/dev/null 2>&1; do sleep 0.02; done
    ip link set lo up; ip addr add 10.200.0.2/24 dev dgt_b; ip link set dgt_b up
    touch board-b-up
    exec "$0" --dds "$1" --dds-profile "board-b-{vendor}.xml" --role check \
      --topic trajectory/window --timeout-s 20' "$PROBE" "$VB" > reader.log 2>&1 &
  R=$!
  PIDS+=($R)
  for _ in $(seq 100); do  # wait until the child has its own namespace, then hand it dgt_b
    [[ "$(readlink /proc/$R/ns/net)" != "$(readlink /proc/$$/ns/net)" ]] && break
    sleep 0.02
  done
  ip link set dgt_b netns "$R" || exit 1
  for _ in $(seq 100); do [[ -e board-b-up ]] && break; sleep 0.02; done
  start writer.log "$PROBE" --dds "$VA" --dds-profile "$DIGITUS_SOURCE_DIR/deploy/dds/{vendor}-multiboard.xml" \
    --role writer --topic trajectory/window --timeout-s 40
  finish $R reader.log ;;
topic)  # digitus-topic: list, pub -> echo across vendors, hz, bad JSON
  set -e
  "$TOPIC_TOOL" list | tee list.log
  grep -q "finger/state" list.log
  start echo.log "$TOPIC_TOOL" --dds "$VB" echo finger/command --count 1 --timeout-s 20
  E=$LAST
  start pub.log "$TOPIC_TOOL" --dds "$VA" pub finger/command \
    '{"finger": 3, "tick": 42, "duty_pct": -12.5, "controller_id": 7}' --rate 50 --count 400
  P1=$LAST
  finish $E echo.log
  kill "$P1"
  grep -q '"duty_pct": *-12.5' echo.log && grep -q '"finger": *3' echo.log
  start hz.log "$TOPIC_TOOL" --dds "$VA" hz finger/command --window-s 1 --count 1 --timeout-s 20
  H=$LAST
  start pub2.log "$TOPIC_TOOL" --dds "$VB" pub finger/command '{"finger": 1}' --rate 100 --count 800
  finish $H hz.log
  grep -q "Hz" hz.log
  # hand/touch (HandTouch): listed, and its 30 raw values cross vendors unchanged
  grep -q "hand/touch" list.log
  start echo2.log "$TOPIC_TOOL" --dds "$VB" echo hand/touch --count 1 --timeout-s 20
  E2=$LAST
  start pub3.log "$TOPIC_TOOL" --dds "$VA" pub hand/touch \
    "{\"tick\": 9, \"raw\": [$(seq -s, 4066 4095)]}" --rate 50 --count 400
  P3=$LAST
  finish $E2 echo2.log
  kill "$P3"
  grep -q '"raw": *\[4066,4067,' echo2.log && grep -q '4095\]' echo2.log
  set +e
  expect_fail "exceeds its bound 64" "$TOPIC_TOOL" --dds "$VA" pub trajectory/window \
    "{\"setpoints_deg\": [$(seq -s, 1 65)]}" --count 1
  expect_fail "unknown field 'dutyy'" "$TOPIC_TOOL" --dds "$VA" pub finger/command '{"dutyy": 1}' --count 1
  expect_fail "unknown topic" "$TOPIC_TOOL" --dds "$VA" echo no/such/topic ;;
bench)  # digitus-bench-bus smoke: tiny run, JSON has every path and key
  set -e
  "$BENCH" --round-trips 100 --warmup 20 --base-domain "$DOMAIN" --json > bench.json
  cat bench.json
  # No python/jq on a bare Debian: check the shape with grep. 2 messages x 5 paths.
  for key in median_us p99_us p999_us; do
    n=$(grep -c "\"$key\"" bench.json)
    [[ $n -eq 10 ]] || { echo "FAIL: $n entries with $key, wanted 10"; exit 1; }
  done
  for path in udp fastdds cyclonedds fastdds_to_cyclonedds cyclonedds_to_fastdds; do
    [[ $(grep -c "\"$path\": {" bench.json) -eq 2 ]] || { echo "FAIL: path $path missing"; exit 1; }
  done
  grep -q '"finger_state"' bench.json && grep -q '"trajectory_window"' bench.json
  if grep -q '"median_us": 0[,.]' bench.json; then echo "FAIL: an empty path"; exit 1; fi
  echo "bench json ok" ;;
*) echo "unknown scenario $SCENARIO"; exit 2 ;;
esac
