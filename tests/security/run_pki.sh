#!/usr/bin/env bash
# run_pki.sh — digitus-pki's output checked with openssl itself (not with digitus-pki's own
# code): certificates chain to the identity CA, documents carry the permissions CA's S/MIME
# signature, the governance protects what docs/security.md says, each topic's writers are
# exactly its roles, expiry and revocation are visible to openssl, bad input exits 2.
# Needs PKI, SOURCE_DIR, BUILD_DIR. Exit 77 without the openssl command.
set -uo pipefail
command -v openssl >/dev/null || { echo "SKIPPED: no openssl command (deploy/install-deps.sh)"; exit 77; }
W=$(mktemp -d /tmp/digitus-pki-test.XXXXXX)
trap 'rm -rf "$W"' EXIT
cd "$W" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
M="$SOURCE_DIR/tests/security/hand-secure.yaml"

"$PKI" "$M" --out-dir out --build-dir "$BUILD_DIR" --identity old=finger --expired old \
  --identity gone=finger --revoke gone --identity classifier=intent > pki.log 2>&1 ||
  { cat pki.log; fail "digitus-pki exited $?"; }
cat pki.log
P=out/pki
# The manifest's bus nodes, the monitor, the e-stop button; not the one-shot model fit.
for n in plant gateway controllers trajectory monitor estop_button old gone classifier; do
  for f in identity_ca.pem permissions_ca.pem governance.p7s cert.pem key.pem permissions.p7s; do
    [[ -s $P/$n/$f ]] || fail "$P/$n/$f missing"
  done
done
[[ -e $P/model ]] && fail "the non-bus node 'model' got an identity"

# Certificates: chain to the identity CA, CN = the node's name; the expired one is refused.
for n in plant gateway controllers trajectory monitor estop_button gone classifier; do
  openssl verify -CAfile $P/ca/identity_ca.pem $P/$n/cert.pem > v.log 2>&1 || { cat v.log; fail "$n: certificate does not verify"; }
  openssl x509 -in $P/$n/cert.pem -noout -subject | grep -q "CN *= *$n\b" || fail "$n: subject is not CN=$n"
  openssl x509 -in $P/$n/cert.pem -noout -checkend 86400 > /dev/null || fail "$n: expires within a day"
done
openssl verify -CAfile $P/ca/identity_ca.pem $P/old/cert.pem > v.log 2>&1 && fail "the expired certificate verifies"
grep -q "expired" v.log || { cat v.log; fail "old: not refused as expired"; }
echo "expired: $(grep -m1 error v.log)"
# Revocation: the CRL (in every directory) lists 'gone' only.
openssl verify -crl_check -CAfile $P/ca/identity_ca.pem -CRLfile $P/gateway/identity_crl.pem $P/gone/cert.pem > v.log 2>&1 &&
  fail "the revoked certificate verifies against the CRL"
grep -q "revoked" v.log || { cat v.log; fail "gone: not refused as revoked"; }
echo "revoked: $(grep -m1 error v.log)"
openssl verify -crl_check -CAfile $P/ca/identity_ca.pem -CRLfile $P/gateway/identity_crl.pem $P/gateway/cert.pem > /dev/null 2>&1 ||
  fail "a valid certificate is refused by the CRL"
cmp -s $P/gateway/identity_crl.pem $P/controllers/identity_crl.pem || fail "the CRL differs between nodes"

# Documents: S/MIME signed by the permissions CA (and not by the identity CA).
verify() { openssl smime -verify -text -in "$1" -CAfile "$2" -out "$3" 2> verify.err; }
verify $P/gateway/governance.p7s $P/ca/permissions_ca.pem gov.xml || { cat verify.err; fail "governance not signed by the permissions CA"; }
verify $P/gateway/governance.p7s $P/ca/identity_ca.pem /dev/null && fail "governance verifies against the identity CA"
tr -d ' \r\n' < gov.xml > gov.flat
for want in "<allow_unauthenticated_participants>false" "<enable_join_access_control>true" \
  "<discovery_protection_kind>ENCRYPT" "<liveliness_protection_kind>ENCRYPT"; do
  grep -q "$want" gov.flat || fail "governance lacks $want"
done
# Per topic: the first rule whose expression matches decides (DDS Security 1.1, 9.4.1.2.6).
rule_of() {
  awk -v t="$1" 'BEGIN { RS = "</topic_rule>" } {
      if (match($0, /<topic_expression>[^<]*<\/topic_expression>/)) {
        e = substr($0, RSTART + 18, RLENGTH - 37)
        pat = "^" e "$"; gsub(/\*/, ".*", pat)
        if (t ~ pat) { m = $0; gsub(/[ \r\n]/, "", m);
          sub(/.*<metadata_protection_kind>/, "", m); md = m; sub(/<.*/, "", md)
          sub(/.*<data_protection_kind>/, "", m); d = m; sub(/<.*/, "", d)
          print md "/" d; exit } } }' gov.xml
}
for t in finger/command plant/actuation intent/grasp system/estop; do
  [[ $(rule_of $t) == ENCRYPT/ENCRYPT ]] || fail "$t: protection $(rule_of $t), wanted ENCRYPT/ENCRYPT"
done
for t in finger/state trajectory/window system/status emg/frames hand/touch; do
  [[ $(rule_of $t) == SIGN/* ]] || fail "$t: protection $(rule_of $t), wanted metadata SIGN"
done
grep -q "<enable_write_access_control>false" gov.flat && fail "a topic rule without write access control"
echo "governance: $(for t in finger/command plant/actuation intent/grasp system/estop finger/state; do printf '%s=%s ' $t "$(rule_of $t)"; done)"

# Permissions: who may publish each protected topic, from the signed documents.
declare -A pubs
for n in plant gateway controllers trajectory monitor estop_button classifier; do
  verify $P/$n/permissions.p7s $P/ca/permissions_ca.pem $n.xml || { cat verify.err; fail "$n: permissions not signed"; }
  grep -q "<subject_name>CN=$n,O=Digitus</subject_name>" $n.xml || fail "$n: grant is not for CN=$n"
  grep -q "<default>DENY</default>" $n.xml || fail "$n: default is not DENY"
  topics=$(awk '/<publish>/,/<\/publish>/' $n.xml | grep -o '<topic>[^<]*' | sed 's/<topic>//')
  for t in finger/command plant/actuation finger/state intent/grasp system/estop; do
    for e in $topics; do
      pat="^${e//\*/.*}$"
      [[ $t =~ $pat ]] && pubs[$t]+="$n "
    done
  done
done
want() { [[ "${pubs[$1]:-}" == "$2" ]] || fail "writers of $1: '${pubs[$1]:-}', wanted '$2'"; echo "writers of $1: ${pubs[$1]}"; }
want finger/command "controllers "
want plant/actuation "gateway "
want finger/state "gateway "
want intent/grasp "classifier "
want system/estop "estop_button "

# Bad input: exit 2 with the reason.
bad() {  # bad PATTERN args...
  local pat=$1; shift
  "$PKI" "$@" > bad.log 2>&1; local rc=$?
  [[ $rc -eq 2 ]] && grep -q -- "$pat" bad.log || { cat bad.log; fail "'digitus-pki $*' exited $rc, wanted 2 with '$pat'"; }
  echo "bad input (exit 2): $(head -n 1 bad.log)"
}
bad "role 'pilot' is unknown" --out x --identity a=pilot
bad "wanted NAME=ROLE" --out x --identity justaname
bad "not an identity" --out x --identity a=finger --expired b
bad "cannot be opened" nosuch.yaml --out x
mkdir foreign && touch foreign/keep
bad "not made by digitus-pki" --out foreign --identity a=finger
[[ -e foreign/keep ]] || fail "a foreign directory was touched"
printf 'nodes:\n  - name: odd\n    executable: some-tool\n' > odd.yaml
bad "has no DDS Security role" odd.yaml --out x
bad "no identities" --out x
echo "ok: digitus-pki's output verified with openssl"
