#!/usr/bin/env bash
# run_security.sh DOMAIN SCENARIO VENDOR_A [VENDOR_B] — one DDS Security scenario
# (docs/security.md) with the real executables, hermetic as tests/bus/run_isolated.sh (own
# domain id, loopback only, private network namespace when root, scratch directory, children
# stopped by pid). Needs PKI, PLANT, GATEWAY, COMMANDER, TOPIC_TOOL (and LAUNCH, SOURCE_DIR,
# BUILD_DIR for "stack"). Exit 77 (skipped) only when a vendor's security plugins are missing.
#   intruder  : no credentials: writes every protected topic, reads the state -> nothing
#   wrongrole : the intent node's credentials cannot write finger/command
#   revoked   : an expired and a revoked certificate are refused
#   cross     : secured plant+gateway on VENDOR_A, secured controller on VENDOR_B
#   stack     : the whole hand (tests/security/hand-secure.yaml) secured via digitus-launch
set -uo pipefail
source "$(dirname "$0")/../support/dds_isolation.sh" "$@"
shift
DOMAIN=$1 SCENARIO=$2 VA=$3 VB=${4:-$3}
ISOLATION_GRACE_S=0.3
HERE=$(cd "$(dirname "$0")" && pwd)  # before isolation_enter changes the directory
isolation_enter "$DOMAIN" security
fail() { echo "FAIL: $*"; exit 1; }

# Skip (77) only when a vendor cannot load its security plugins: probe each used vendor with
# a throw-away identity and look for the plugin-loading error, nothing else.
# Identities, each tagged with the vendor it runs on (digitus-pki puts every Fast DDS GUID
# above every Cyclone one, the order cross-vendor handshakes need: docs/security.md). The
# readers: watch on VA, watchb on VB.
make_pki() {  # make_pki DIR VENDOR_OF_A VENDOR_OF_B [digitus-pki args...]
  local dir=$1 a=$2 b=$3; shift 3
  "$PKI" --out "$dir" --identity gateway=gateway@$a --identity plant=plant@$a \
    --identity ctl=finger@$b --identity intent=intent@$b --identity watch=monitor@$a \
    --identity watchb=monitor@$b --identity button=estop@$b "$@" > pki.log 2>&1 ||
    { cat pki.log; fail "digitus-pki failed"; }
}
check_plugins() {
  for v in $(printf '%s\n' "$VA" "$VB" | sort -u); do
    out=$("$TOPIC_TOOL" --dds "$v" --security "${PKI_CHECK:-pki/watch}" echo system/gateway --count 1 --timeout-s 0.2 2>&1)
    if grep -qiE "plugin .*(missing|could not be loaded)|Could not load .*security|dlopen" <<<"$out"; then
      echo "SKIPPED: $v has no DDS Security plugins: $out"; exit 77
    fi
  done
}
# The gateway's commands counted by verdict (GatewayStatus.verdicts, every verdict): the sum.
commands_seen() {
  "$TOPIC_TOOL" --dds "$VA" --security pki/watch echo system/gateway --count 1 --timeout-s 10 \
    > status.json 2> status.err || { cat status.err; fail "no GatewayStatus (secured reader)"; }
  grep -o '"verdicts":\[[^]]*\]' status.json | grep -o '[0-9][0-9]*' | awk '{s += $1} END {print s + 0}'
}
# Of those, the accepted ones (Verdict kAccepted, kAcceptedSafe: forwarded to the plant),
# from the status.json commands_seen just read.
accepted_seen() {
  grep -o '"verdicts":\[[^]]*\]' status.json | grep -o '[0-9][0-9]*' | awk 'NR <= 2 {s += $1} END {print s + 0}'
}
start_hand() {  # secured plant + gateway (index, middle) on VA; identities plant$1, gateway$1
  rm -f plant.csv
  start plant.log "$PLANT" --dds "$VA" --security pki/plant${1:-} --mode wall --initial-deg 50 --log plant.csv
  PL=$LAST
  start gw.log "$GATEWAY" --dds "$VA" --security pki/gateway${1:-} --fingers index,middle
  GW=$LAST
  wait_for_line gw.log "mode, Ts" 20 || fail "the secured gateway did not start"
}
# A secured controller with the finger role must get through (the test can fail): commands
# counted and its duty at the plant.
positive_control() {
  local before=$1
  start ctl.log "$COMMANDER" --dds "$VB" --security pki/ctl --fingers index --id 1 --duty 5
  CTL=$LAST
  wait_for_line ctl.log "sent index" 20 || fail "the secured controller did not run"
  sleep 1.5
  local after ok; after=$(commands_seen); ok=$(accepted_seen)
  echo "positive control: the gateway counted $before -> $after commands with the secured" \
    "controller, $ok accepted (forwarded to the plant)"
  (( after > before + 20 && ok > 20 )) || fail "the secured controller's commands did not reach the gateway"
  if [[ $SCENARIO == intruder ]]; then
    # The intruder still writes plant/actuation (duty 77): a secured reader sees the
    # gateway's actuations, never the intruder's.
    "$TOPIC_TOOL" --dds "$VA" --security pki/watch echo plant/actuation --timeout-s 5 > act.json 2>&1
    local total bad; total=$(grep -c '"duty_pct"' act.json); bad=$(grep -c '"duty_pct":\[77' act.json)
    echo "secured reader of plant/actuation: $total samples, $bad with the intruder's duty 77"
    (( total > 20 )) || { head -n 3 act.json; fail "the secured reader saw too few actuations to tell"; }
    (( bad == 0 )) || fail "the intruder's actuation was delivered"
  fi
  kill -TERM "$CTL" 2>/dev/null; wait "$CTL" 2>/dev/null
}
expect_refused() {  # expect_refused LOG RC_WANTED PATTERN cmd... : exits RC with PATTERN
  local log=$1 want=$2 pat=$3; shift 3
  timeout 20 "$@" > "$log" 2>&1; local rc=$?
  if [[ $rc -ne $want ]] || ! grep -q -- "$pat" "$log"; then
    cat "$log"; fail "'$*' exited $rc, wanted $want with '$pat'"
  fi
  echo "refused (exit $rc): $(grep -m1 -- "$pat" "$log")"
}

case $SCENARIO in
intruder)
  make_pki pki "$VA" "$VB"; check_plugins
  start_hand
  # The intruder: the same tools without credentials, on every protected topic. (A
  # controller without credentials never even sends: it cannot read the state it answers.)
  start rogue_cmd.log "$TOPIC_TOOL" --dds "$VB" pub finger/command \
    '{"finger": 1, "controller_id": 9, "duty_pct": 5}' --rate 100 --count 0
  start rogue_cmd2.log "$TOPIC_TOOL" --dds "$VB" pub finger/command \
    '{"finger": 2, "controller_id": 9, "duty_pct": 5}' --rate 100 --count 0
  start rogue_act.log "$TOPIC_TOOL" --dds "$VB" pub plant/actuation \
    '{"tick": 1, "duty_pct": [77, 77, 77, 77, 77, 77]}' --rate 100 --count 0
  start rogue_grasp.log "$TOPIC_TOOL" --dds "$VB" pub intent/grasp \
    '{"grasp_id": 3, "grasp_name": "rogue", "confidence": 1}' --rate 20 --count 0
  start rogue_estop.log "$TOPIC_TOOL" --dds "$VB" pub system/estop \
    '{"engaged": true, "source": "rogue"}' --rate 10 --count 0
  sleep 3
  for p in "${PIDS[@]:2}"; do kill -0 "$p" || fail "an intruder process died (see its log)"; done
  n=$(commands_seen)
  echo "gateway: $n commands counted while the intruder wrote finger/command for 3 s"
  [[ $n -eq 0 ]] || fail "the gateway received the intruder's commands"
  grep -q "estop\|emergency" gw.log && { grep -i "estop\|emergency" gw.log; fail "the intruder's e-stop reached the gateway"; }
  for t in intent/grasp system/estop; do
    if "$TOPIC_TOOL" --dds "$VA" --security pki/watch echo "$t" --count 1 --timeout-s 2 > seen.json 2>/dev/null; then
      cat seen.json; fail "a secured reader received the intruder's $t"
    fi
    echo "secured reader of $t: nothing from the intruder"
  done
  # Reading: the intruder gets no state; a secured reader does (same moment, same writer).
  if "$TOPIC_TOOL" --dds "$VB" echo finger/state --count 1 --timeout-s 4 > stolen.json 2>&1; then
    cat stolen.json; fail "a participant without credentials read finger/state"
  fi
  echo "intruder reading finger/state: $(tail -n 1 stolen.json)"
  "$TOPIC_TOOL" --dds "$VB" --security pki/watchb echo finger/state --count 1 --timeout-s 10 > state.json 2>&1 ||
    { cat state.json; fail "a secured reader got no finger/state (the test cannot tell)"; }
  echo "secured reader of finger/state: $(head -c 80 state.json)..."
  positive_control "$n"
  # The secured e-stop writer and intent node do reach a secured reader.
  start g.log "$TOPIC_TOOL" --dds "$VB" --security pki/intent pub intent/grasp '{"grasp_id": 1}' --rate 20 --count 0
  "$TOPIC_TOOL" --dds "$VA" --security pki/watch echo intent/grasp --count 1 --timeout-s 10 > grasp.json 2>&1 ||
    { cat grasp.json; fail "the intent node's intent/grasp did not arrive"; }
  echo "ok: without credentials nothing is written or read; with them, everything flows" ;;
wrongrole)
  make_pki pki "$VA" "$VB"; check_plugins
  start_hand
  # The intent node's identity, valid and signed, may not write finger/command.
  expect_refused intent_cmd.log 1 "finger/command" \
    "$COMMANDER" --dds "$VB" --security pki/intent --fingers index --id 7 --duty 5
  expect_refused intent_pub.log 1 "finger/command" \
    "$TOPIC_TOOL" --dds "$VB" --security pki/intent pub finger/command '{"finger": 1, "duty_pct": 5}' --count 1
  # ...nor a controller intent/grasp, nor anyone but the gateway finger/state.
  expect_refused ctl_grasp.log 1 "intent/grasp" \
    "$TOPIC_TOOL" --dds "$VB" --security pki/ctl pub intent/grasp '{"grasp_id": 1}' --count 1
  expect_refused ctl_state.log 1 "finger/state" \
    "$TOPIC_TOOL" --dds "$VB" --security pki/ctl pub finger/state '{"finger": 1}' --count 1
  n=$(commands_seen)
  echo "gateway: $n commands counted"
  [[ $n -eq 0 ]] || fail "commands reached the gateway without a finger controller's permission"
  positive_control "$n"
  echo "ok: each identity writes only its role's topics" ;;
revoked)
  make_pki pki "$VA" "$VB" --identity old=finger@$VB --expired old --identity gone=finger@$VB --revoke gone
  check_plugins
  start_hand
  # Expired: the vendor refuses the identity when the participant is created (exit 1).
  expect_refused old.log 1 "refused the credentials" \
    "$COMMANDER" --dds "$VB" --security pki/old --fingers index --id 3 --duty 5
  # Revoked (listed in identity_crl.pem): refused locally, or at least by the gateway.
  timeout 6 "$COMMANDER" --dds "$VB" --security pki/gone --fingers index --id 4 --duty 5 > gone.log 2>&1
  rc=$?
  echo "revoked identity: exit $rc ($(grep -m1 -E "refused|error" gone.log || echo "ran, unmatched"))"
  [[ $rc -eq 1 || $rc -eq 124 ]] || { cat gone.log; fail "revoked identity: unexpected exit $rc"; }
  # A stolen revoked identity carries no CRL: it starts, but the gateway (which has the CRL)
  # refuses it in the handshake.
  cp -r pki/gone stolen && rm stolen/identity_crl.pem
  timeout 6 "$COMMANDER" --dds "$VB" --security stolen --fingers index --id 5 --duty 5 > stolen.log 2>&1
  rc=$?
  echo "revoked identity without the CRL: exit $rc (124: ran until stopped, never matched)"
  [[ $rc -eq 124 ]] || { cat stolen.log; fail "the revoked identity without CRL did not run (the test shows nothing)"; }
  grep -q "sent index" stolen.log && fail "the revoked identity received the state"
  n=$(commands_seen)
  echo "gateway: $n commands counted from the expired and the revoked identity"
  [[ $n -eq 0 ]] || fail "the gateway accepted commands of a refused identity"
  # The control without the CRL too: a valid identity that lacks it is accepted, so the
  # stolen one was refused for its revocation.
  rm pki/ctl/identity_crl.pem
  positive_control "$n"
  echo "ok: an expired and a revoked certificate are refused" ;;
cross)
  # The order that fails: identities made for the other vendor's GUID class (the "x" ones),
  # so the Fast DDS participants are below the Cyclone ones. Same-vendor pairs still work.
  make_pki pki "$VA" "$VB" --identity plantx=plant@$VB --identity gatewayx=gateway@$VB \
    --identity ctlx=finger@$VA
  check_plugins
  start_hand x
  start wrongctl.log "$COMMANDER" --dds "$VB" --security pki/ctlx --fingers index --id 1 --duty 5
  WC=$LAST
  sleep 5
  kill -0 "$WC" || { cat wrongctl.log; fail "the controller died"; }
  n=$(commands_seen)
  echo "Fast DDS GUID below Cyclone's: the gateway counted $n commands across vendors" \
    "($(grep -c "sent index" wrongctl.log) states reached the controller)"
  grep -h -m1 "handshake" *.log | cut -c1-130
  [[ $n -eq 0 ]] || fail "the GUID order documented as failing worked (docs/security.md is wrong)"
  for p in "$WC" "$GW" "$PL"; do kill -TERM "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  # The order digitus-pki makes: works.
  start_hand
  n=$(commands_seen)
  [[ $n -eq 0 ]] || fail "commands before any controller"
  positive_control "$n"
  "$TOPIC_TOOL" --dds "$VB" --security pki/watchb echo finger/state --count 1 --timeout-s 10 > state.json 2>&1 ||
    { cat state.json; fail "no finger/state across vendors"; }
  echo "ok: secured $VA plant+gateway and $VB controller and reader interoperate" ;;
stack)
  # digitus-pki from the manifest, then the whole hand through digitus-launch, secured.
  M="$HERE/hand-secure.yaml"
  "$PKI" "$M" --out-dir out --build-dir "$BUILD_DIR" > pki.log 2>&1 || { cat pki.log; fail "digitus-pki $M"; }
  PKI_CHECK=out/pki/monitor check_plugins
  start launch.log "$LAUNCH" "$M" --dds "$VA" --domain "$DOMAIN" --duration 10 --out-dir out \
    --build-dir "$BUILD_DIR" --report report.json --quiet --critical-fingers none
  LA=$LAST
  # No probe joins during the run: a participant joining a running 100 Hz loop delays it
  # (docs/realtime.md); reading without credentials is the intruder scenario's.
  wait "$LA"; rc=$?
  cat launch.log | tail -n 30
  [[ $rc -eq 0 ]] || fail "digitus-launch exited $rc"
  for n in gateway controllers trajectory plant; do
    grep -q "started $n .*--security out/pki/$n" launch.log || fail "$n was not started with its credentials"
  done
  # From the report: six fingers, states seen by the (secured) monitor, no SAFE transition
  # and no deadline miss outside machine stalls (the launcher's StallWatch, as tests/launch
  # run_launch.sh).
  grep "state_to_actuation" launch.log || true
  python3 "$CHECK_REPORT" report.json --fingers 6 --min-states $((6 * 100)) --max-safe 0 \
    --max-miss 0 ||
    fail "the secured stack (report above)"
  echo "ok: the whole stack ran secured on $VA, 0 SAFE transitions and 0 misses outside machine stalls" ;;
*) echo "unknown scenario $SCENARIO"; exit 2 ;;
esac
