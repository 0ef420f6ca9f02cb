#!/usr/bin/env bash
# digitus-launch --board/--emit/--install on deploy/manifests/two-board.yaml (docs/deploy.md):
# every board gets its node configs (the manifest's realtime: read here with Python's YAML, not
# with the launcher), env files, drop-ins, the DDS XML of its vendor with the peer addresses
# and multicast off; --install enables the units under a root; systemd-analyze verify reports
# nothing on them, and does report a broken unit (so the check can fail); bad input exits 2.
# Env: LAUNCH (digitus-launch), DIGITUS_SOURCE_DIR.
set -euo pipefail
: "${LAUNCH:?}" "${DIGITUS_SOURCE_DIR:?}"
manifest="$DIGITUS_SOURCE_DIR/deploy/manifests/two-board.yaml"
work=$(mktemp -d /tmp/digitus-emit.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for board in hand forearm; do
  "$LAUNCH" "$manifest" --board "$board" --emit "$work/$board" >"$work/$board.out"
done

# What the manifest says, read independently: per board its nodes, vendor, address, realtime.
python3 - "$manifest" "$work" <<'PY'
import os, sys, yaml
manifest, work = sys.argv[1], sys.argv[2]
m = yaml.safe_load(open(manifest))
boards = m["boards"]
addresses = sorted(b["address"] for b in boards.values())
nodes = {n["name"]: n for n in m["nodes"]}
def fail(msg):
    print("FAIL:", msg); sys.exit(1)
for board, spec in boards.items():
    etc = os.path.join(work, board, "etc")
    units = os.path.join(work, board, "units")
    vendor = spec["dds"]
    xml = open(os.path.join(etc, "dds", vendor + ".xml")).read()
    other = "fastdds" if vendor == "cyclonedds" else "cyclonedds"
    if os.path.exists(os.path.join(etc, "dds", other + ".xml")):
        fail(f"{board}: XML of {other}, which no node of the board runs")
    for a in addresses:
        if a not in xml: fail(f"{board}: peer {a} missing in {vendor}.xml")
    if vendor == "cyclonedds":
        if "<AllowMulticast>false</AllowMulticast>" not in xml: fail(f"{board}: multicast not off")
        if f'<NetworkInterface address="{spec["address"]}"/>' not in xml: fail(f"{board}: interface")
    else:
        if "<useBuiltinTransports>false</useBuiltinTransports>" not in xml: fail(f"{board}: builtin transports")
        wl = xml.split("<interfaceWhiteList>")[1].split("</interfaceWhiteList>")[0]
        if spec["address"] not in wl or any(a in wl for a in addresses if a != spec["address"]):
            fail(f"{board}: whitelist {wl!r}")
    env = dict(l.split("=", 1) for l in open(os.path.join(etc, "board.env")) if "=" in l and not l.startswith("#"))
    if env["DIGITUS_DDS"].strip() != vendor: fail(f"{board}: DIGITUS_DDS {env['DIGITUS_DDS']}")
    if env["DIGITUS_DDS_DOMAIN"].strip() != str(m.get("domain", 0)): fail(f"{board}: domain")
    mine = [n for n in m["nodes"] if n.get("board") == board]
    # board-less set-up steps the board's nodes need (transitively)
    need = set(); todo = [n["name"] for n in mine]
    while todo:
        for d in nodes[todo.pop()].get("depends_on", []):
            if "board" not in nodes[d] and d not in need: need.add(d); todo.append(d)
    expected = {n["name"] for n in mine} | need
    listed = [l.strip() for l in open(os.path.join(etc, "units.txt"))]
    got = {u[len("digitus@"):-len(".service")] for u in listed if u.startswith("digitus@")}
    if got != expected: fail(f"{board}: units {sorted(got)} != manifest {sorted(expected)}")
    if listed[-1] != "digitus.target": fail(f"{board}: digitus.target not enabled")
    for name in expected:
        n = nodes[name]
        e = open(os.path.join(etc, name + ".env")).read()
        if f"DIGITUS_EXEC=/usr/bin/{n['executable']}\n" not in e: fail(f"{name}: exec in {e!r}")
        args = e.split('DIGITUS_ARGS="')[1].split('"')[0].split(" ")
        want = [str(a) for a in n.get("args", [])]
        if args[:len(want)] != [a.replace("${OUT_DIR}", "/var/lib/digitus").replace("${TS:-0.01}", "0.01") for a in want]:
            fail(f"{name}: args {args} vs manifest {want}")
        rt = n.get("realtime")
        if n.get("bus_args", True):
            if args[len(want):] != ["--config", f"/etc/digitus/{name}.yaml"]: fail(f"{name}: --config")
            cfg = yaml.safe_load(open(os.path.join(etc, name + ".yaml")))["realtime"]
            if rt and (cfg["policy"] != rt["policy"] or cfg["priority"] != rt["priority"]):
                fail(f"{name}: realtime {cfg} != manifest {rt}")
            if not rt and cfg["policy"] != "inherit": fail(f"{name}: realtime {cfg} without one in the manifest")
        dropin = open(os.path.join(units, f"digitus@{name}.service.d", "10-manifest.conf")).read()
        for d in n.get("depends_on", []):
            if d in expected and f"Requires=digitus@{d}.service" not in dropin: fail(f"{name}: Requires {d}")
        if n.get("oneshot") and "Type=oneshot" not in dropin: fail(f"{name}: not oneshot")
    print(f"board {board}: {len(expected)} nodes, {vendor}, {spec['address']}: as the manifest says")
PY

# --install: files under the root, units enabled there.
root="$work/root"
"$LAUNCH" "$manifest" --board hand --install "$root" >/dev/null
for u in model gateway controllers plant; do
  [ -L "$root/etc/systemd/system/digitus.target.wants/digitus@$u.service" ] || fail "digitus@$u not enabled"
done
[ -L "$root/etc/systemd/system/multi-user.target.wants/digitus.target" ] || fail "digitus.target not enabled"
[ -f "$root/etc/digitus/dds/fastdds.xml" ] || fail "no XML under the root"

# systemd-analyze verify: nothing to report (it warns with rc 0: read its output).
verify() {  # verify UNITDIR UNITS...: the output of systemd-analyze verify
  local dir="$1"; shift
  SYSTEMD_UNIT_PATH="$dir:" systemd-analyze verify "$@" 2>&1 || true
}
mapfile -t hand_units < "$root/etc/digitus/units.txt"
out=$(verify "$root/etc/systemd/system" "${hand_units[@]}")
[ -z "$out" ] || fail "systemd-analyze verify (hand): $out"
mapfile -t fa_units < "$work/forearm/etc/units.txt"
out=$(verify "$work/forearm/units" "${fa_units[@]}")
[ -z "$out" ] || fail "systemd-analyze verify (forearm): $out"
echo "systemd-analyze verify: nothing reported on ${#hand_units[@]} + ${#fa_units[@]} units"
# ... and it does report a broken drop-in.
cp -r "$work/forearm/units" "$work/broken"
echo "Restart=sometimes" >> "$work/broken/digitus@emg.service.d/10-manifest.conf"
out=$(verify "$work/broken" digitus@emg.service)
[ -n "$out" ] || fail "systemd-analyze verify did not report Restart=sometimes"

# Bad input: exit 2 and a message naming what is wrong.
set +e
"$LAUNCH" "$manifest" --board elbow --emit "$work/x" 2>"$work/err"; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "elbow" "$work/err" || fail "unknown board: rc $rc $(cat "$work/err")"
sed '/address: 10.200.0.1/d' "$manifest" > "$work/noaddr.yaml"
set +e
"$LAUNCH" "$work/noaddr.yaml" --board hand --emit "$work/x" --set SOURCE_DIR=/ 2>"$work/err"; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "board 'forearm' has no 'address'" "$work/err" || fail "missing address: rc $rc $(cat "$work/err")"
set +e
"$LAUNCH" "$manifest" --emit "$work/x" 2>"$work/err"; rc=$?
set -e
[ "$rc" = 2 ] || fail "--emit without --board: rc $rc"
# An argument a unit's shell would split: refused, naming the node.
sed 's/--controller, gpc_preview/--controller, "gpc preview"/' "$manifest" > "$work/space.yaml"
set +e
"$LAUNCH" "$work/space.yaml" --board hand --emit "$work/x" 2>"$work/err"; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "node 'controllers', args: 'gpc preview' contains a space" "$work/err" ||
  fail "arg with a space: rc $rc $(cat "$work/err")"

# DDS Security (docs/security.md): with the manifest's security: on, the emitted files carry
# every bus node's credentials (byte for byte those digitus-pki made, the key readable by its
# owner only), each unit passes --security, and board.yaml points its launcher at them.
if [ -n "${PKI:-}" ]; then
  "$PKI" "$manifest" --out "$work/pki" >"$work/pki.out" 2>&1 || fail "digitus-pki: $(cat "$work/pki.out")"
  { cat "$manifest"; printf 'security:\n  dir: %s\n' "$work/pki"; } > "$work/secure.yaml"
  "$LAUNCH" "$work/secure.yaml" --board hand --emit "$work/secure" >/dev/null
  python3 - "$work/secure/etc" "$work/pki" <<'PY'
import filecmp, os, stat, sys, yaml
etc, pki = sys.argv[1], sys.argv[2]
def fail(msg):
    print("FAIL:", msg); sys.exit(1)
b = yaml.safe_load(open(os.path.join(etc, "board.yaml")))
if b.get("security", {}).get("dir") != "/etc/digitus/security": fail(f"board.yaml security: {b.get('security')}")
bus = [n["name"] for n in b["nodes"] if n.get("bus_args", True)]
if not bus: fail("no bus node on the hand board")
for n in bus:
    for f in ["identity_ca.pem", "cert.pem", "key.pem", "permissions_ca.pem", "governance.p7s", "permissions.p7s"]:
        got = os.path.join(etc, "security", n, f)
        if not os.path.isfile(got): fail(f"{n}: {f} not emitted")
        if not filecmp.cmp(got, os.path.join(pki, n, f), shallow=False): fail(f"{n}: {f} differs from digitus-pki's")
    mode = stat.S_IMODE(os.stat(os.path.join(etc, "security", n, "key.pem")).st_mode)
    if mode != 0o600: fail(f"{n}: key.pem mode {oct(mode)}, wanted 0600")
    env = open(os.path.join(etc, n + ".env")).read()
    if f"--security /etc/digitus/security/{n}" not in env: fail(f"{n}.env: no --security flag: {env}")
print(f"security: credentials of {len(bus)} bus nodes emitted ({', '.join(bus)}), keys 0600, --security in every unit")
PY
  # A bus node without credentials: refused, naming it.
  node=$(python3 -c "import yaml,sys; b=yaml.safe_load(open(sys.argv[1])); print([n['name'] for n in b['nodes'] if n.get('bus_args', True)][0])" "$work/secure/etc/board.yaml")
  mv "$work/pki/$node" "$work/pki/$node.away"
  set +e
  "$LAUNCH" "$work/secure.yaml" --board hand --emit "$work/y" 2>"$work/err"; rc=$?
  set -e
  [ "$rc" = 2 ] && grep -q "node '$node' has no credentials" "$work/err" ||
    fail "missing credentials: rc $rc $(cat "$work/err")"
else
  echo "SKIPPED part: no digitus-pki built (PKI unset): the security credentials are not checked"
fi
echo "PASS"
