#!/usr/bin/env bash
# The Debian packages (docs/deploy.md, cmake/DigitusPackage.cmake): cpack from the build tree,
# lintian (no errors), dpkg -i of digitus and digitus-dev on this machine (root), the installed
# /usr/bin/digitus-sim --scenario seed-ramp, find_package(digitus) from a downstream project
# (tests/package/consumer) that configures, links and runs, then dpkg -r: nothing left.
# Skips (77) when not root or when a digitus package is already installed (it is not ours
# to remove). Env: BUILD_DIR (the build tree), DIGITUS_SOURCE_DIR.
set -euo pipefail
: "${BUILD_DIR:?}" "${DIGITUS_SOURCE_DIR:?}"
if [ "$(id -u)" -ne 0 ]; then echo "SKIPPED: dpkg -i needs root"; exit 77; fi
for p in digitus digitus-dev; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    echo "SKIPPED: package $p is already installed on this machine"; exit 77
  fi
done
command -v lintian >/dev/null || { echo "FAIL: lintian missing (deploy/install-deps.sh)"; exit 1; }
work=$(mktemp -d /tmp/digitus-package.XXXXXX)
installed=0
cleanup() {
  if [ "$installed" = 1 ]; then dpkg -r digitus-dev digitus >/dev/null 2>&1 || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
t0=$SECONDS

(cd "$BUILD_DIR" && cpack -G DEB --config CPackConfig.cmake -B "$work/packages") >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log"; fail "cpack"; }
deb_nodes=$(ls "$work"/packages/digitus_*.deb)
deb_dev=$(ls "$work"/packages/digitus-dev_*.deb)
echo "cpack: $(basename "$deb_nodes") $(du -h "$deb_nodes" | cut -f1), $(basename "$deb_dev") $(du -h "$deb_dev" | cut -f1) ($((SECONDS - t0)) s)"
depends=$(dpkg-deb -f "$deb_nodes" Depends)
echo "digitus Depends: $depends"
# shlibdeps filled it: the DDS libraries the nodes link are named.
for lib in libddsc0debian libfastrtps2.9 libyaml-cpp0.7; do
  grep -q "$lib" <<<"$depends" || fail "Depends of digitus lacks $lib: $depends"
done

t1=$SECONDS
lintian --no-tag-display-limit "$deb_nodes" "$deb_dev" >"$work/lintian.log" 2>&1 || true
echo "lintian ($((SECONDS - t1)) s): $(grep -c '^E:' "$work/lintian.log" || true) errors, $(grep -c '^W:' "$work/lintian.log" || true) warnings"
grep '^W:' "$work/lintian.log" | sed 's/^/  /' | sort | uniq -c | sort -rn | head -20 || true
if grep -q '^E:' "$work/lintian.log"; then grep '^E:' "$work/lintian.log"; fail "lintian errors"; fi

installed=1
dpkg -i "$deb_nodes" "$deb_dev" >"$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log"; fail "dpkg -i"; }
[ -x /usr/bin/digitus-sim ] || fail "/usr/bin/digitus-sim not installed"
[ -f /usr/share/digitus/systemd/digitus@.service ] || fail "unit template not installed"
t2=$SECONDS
(cd "$work" && /usr/bin/digitus-sim --scenario seed-ramp --json "$work/seed-ramp.json") >"$work/sim.log" 2>&1 ||
  { tail -20 "$work/sim.log"; fail "installed digitus-sim --scenario seed-ramp"; }
python3 - "$work/seed-ramp.json" <<'PY' || fail "seed-ramp report"
import json, math, sys
r = json.load(open(sys.argv[1]))
runs = r["runs"]
for c in ("pid", "gpc_preview"):
    m = runs[c]["metrics"] if "metrics" in runs[c] else runs[c]
    v = m.get("iae", m.get("whole", {}).get("iae"))
    assert v is not None and math.isfinite(v) and v > 0, (c, v)
print("installed digitus-sim seed-ramp: controllers", ", ".join(sorted(runs)))
PY
echo "installed digitus-sim --scenario seed-ramp: $((SECONDS - t2)) s"

t3=$SECONDS
cmake -S "$DIGITUS_SOURCE_DIR/tests/package/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release >"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "consumer configure"; }
grep -q "digitus_DIR:PATH=/usr/lib/x86_64-linux-gnu/cmake/digitus\|digitus_DIR:PATH=/usr/lib/cmake/digitus" \
  "$work/consumer/CMakeCache.txt" || fail "find_package(digitus) did not use the installed package: $(grep digitus_DIR "$work/consumer/CMakeCache.txt")"
cmake --build "$work/consumer" >>"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "consumer build"; }
"$work/consumer/consumer" || fail "consumer run"
echo "consumer: configured, linked and ran against the package in $((SECONDS - t3)) s"

dpkg -r digitus-dev digitus >"$work/dpkg-r.log" 2>&1 || { cat "$work/dpkg-r.log"; fail "dpkg -r"; }
installed=0
[ ! -e /usr/bin/digitus-sim ] || fail "/usr/bin/digitus-sim left after dpkg -r"
[ ! -e /usr/share/digitus/systemd ] || fail "/usr/share/digitus left after dpkg -r"
echo "PASS ($((SECONDS - t0)) s in all)"
