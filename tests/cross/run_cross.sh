#!/usr/bin/env bash
# Label cross (docs/deploy.md): the aarch64 digitus-finger under qemu-user against a native
# plant, gateway and trajectory (tests/cross/cross-finger.yaml), over Cyclone DDS and, with the
# IP_MULTICAST_IF shim preloaded into the emulated program, over Fast DDS. Builds only what it
# runs: digitus-finger for aarch64 (preset aarch64's toolchain, BUILD_DIR/cross-aarch64) and
# the shim. Exits 77 (skipped) without the cross toolchain, qemu or the :arm64 packages
# (deploy/install-cross.sh). Passes when every finger becomes ACTIVE and none ends SAFE
# (digitus-launch --critical-fingers all) with the emulated controller.
# Usage: run_cross.sh DOMAIN VENDOR...   Env: BUILD_DIR, LAUNCH, DIGITUS_SOURCE_DIR,
# CROSS_DURATION (s, default 8).
set -euo pipefail
: "${BUILD_DIR:?}" "${LAUNCH:?}" "${DIGITUS_SOURCE_DIR:?}"
domain="$1"; shift
vendors=("$@")
qemu=$(command -v qemu-aarch64-static || true)
for need in aarch64-linux-gnu-g++ aarch64-linux-gnu-gcc; do
  command -v "$need" >/dev/null || { echo "SKIPPED: $need missing (bash deploy/install-cross.sh)"; exit 77; }
done
[ -n "$qemu" ] || { echo "SKIPPED: qemu-aarch64-static missing (bash deploy/install-cross.sh)"; exit 77; }
for lib in libddsc.so libfastrtps.so libyaml-cpp.so.0.7; do
  [ -e "/usr/lib/aarch64-linux-gnu/$lib" ] || { echo "SKIPPED: $lib:arm64 missing (bash deploy/install-cross.sh)"; exit 77; }
done
cross="$BUILD_DIR/cross-aarch64"
t0=$SECONDS
cmake -S "$DIGITUS_SOURCE_DIR" -B "$cross" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  --toolchain "$DIGITUS_SOURCE_DIR/cmake/toolchain-aarch64.cmake" \
  -DBUILD_TESTING=OFF -DDIGITUS_BUILD_BENCH=OFF >"$cross.configure.log" 2>&1 ||
  { tail -30 "$cross.configure.log"; echo "FAIL: cross configure"; exit 1; }
nice -n 10 cmake --build "$cross" -j2 --target digitus-finger >"$cross.build.log" 2>&1 ||
  { tail -30 "$cross.build.log"; echo "FAIL: cross build of digitus-finger"; exit 1; }
aarch64-linux-gnu-gcc -shared -fPIC -O2 -o "$cross/qemu_multicast_if_shim.so" \
  "$DIGITUS_SOURCE_DIR/tests/cross/qemu_multicast_if_shim.c" -ldl
file "$cross/nodes/finger/digitus-finger" | grep -q "ARM aarch64" ||
  { echo "FAIL: $cross/nodes/finger/digitus-finger is not an aarch64 program"; exit 1; }
echo "cross configure + build of digitus-finger: $((SECONDS - t0)) s"

work=$(mktemp -d /tmp/digitus-cross.XXXXXX)
trap 'rm -rf "$work"' EXIT
rc=0
for v in "${vendors[@]}"; do
  qenv="DIGITUS_EMULATED=1"
  [ "$v" = fastdds ] && qenv="LD_PRELOAD=$cross/qemu_multicast_if_shim.so"
  cmd=("$LAUNCH" "$DIGITUS_SOURCE_DIR/tests/cross/cross-finger.yaml" --dds "$v" --domain "$domain"
       --duration "${CROSS_DURATION:-8}" --out-dir "$work/$v" --report "$work/$v/report.json"
       --set "CROSS_DIR=$cross" --set "QEMU=$qemu" --set "QEMU_ENV=$qenv"
       --build-dir "$BUILD_DIR" --quiet --no-stall-watch)
  mkdir -p "$work/$v"
  export DIGITUS_DDS_PROFILE="$DIGITUS_SOURCE_DIR/deploy/dds/{vendor}-loopback.xml"
  unset ROS_DISCOVERY_SERVER
  set +e
  if [ "$(id -u)" -eq 0 ]; then
    unshare -n bash -c 'ip link set lo up && exec "$@"' _ "${cmd[@]}" >"$work/$v/launch.log" 2>&1
  else
    "${cmd[@]}" >"$work/$v/launch.log" 2>&1
  fi
  r=$?
  set -e
  python3 - "$work/$v/report.json" "$v" <<'PY' || r=1
import json, sys
r = json.load(open(sys.argv[1]))
f = r.get("fingers", {})
print(f"{sys.argv[2]}: emulated aarch64 controllers, {len(f)} fingers; per finger rmse deg, "
      "misses, SAFE: " + ", ".join(f"{k} {v.get('rmse', float('nan')):.2f}/{v.get('deadline_misses')}/{v.get('safe_transitions')}" for k, v in sorted(f.items())))
n = r.get("nodes", {}).get("controllers", {})
print(f"{sys.argv[2]}: controllers step_us {n.get('step_us')}, cpu {n.get('cpu_pct')} %; state->actuation {r.get('latency_us', {}).get('state_to_actuation')}")
if len(f) == 0: sys.exit(1)
PY
  if [ "$r" -ne 0 ]; then
    echo "FAIL: $v (rc $r)"; tail -40 "$work/$v/launch.log"; rc=1
  fi
done
exit $rc
