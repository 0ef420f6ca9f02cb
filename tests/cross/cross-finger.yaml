# The aarch64 digitus-finger under qemu-user against a native plant, gateway and trajectory
# (tests/cross/run_cross.sh, docs/deploy.md). --set CROSS_DIR=<aarch64 build> QEMU=<qemu>
# QEMU_ENV=<a guest variable, e.g. the Fast DDS shim's LD_PRELOAD> --dds <vendor>.
description: aarch64 digitus-finger (qemu-user) + native plant, gateway, trajectory
ts: 0.01
grace_s: 3
plant_csv: "${OUT_DIR}/plant.csv"
log_dir: "${OUT_DIR}/logs"
boards:
  host:
    dds_profile: "${SOURCE_DIR}/deploy/dds/{vendor}-loopback.xml"
nodes:
  - name: model
    executable: "${BUILD_DIR}/tools/digitus-sim/digitus-sim"
    args: [--scenario, seed-ramp, --controllers, gpc, --model, linear,
           --model-out, "${OUT_DIR}/finger-model.json"]
    bus_args: false
    oneshot: true
    critical: true
  - name: gateway
    board: host
    executable: "${BUILD_DIR}/nodes/gateway/digitus-gateway"
    ready_log: "mode, Ts"
    args: [--mode, wall, --ts, "0.01"]
    critical: true
  - name: controllers
    board: host
    status_name: "finger_*"
    # qemu -E sets a variable for the emulated program only (not for qemu itself).
    executable: "${QEMU}"
    args: [-E, "${QEMU_ENV:-DIGITUS_EMULATED=1}", "${CROSS_DIR}/nodes/finger/digitus-finger",
           --fingers, all, --model, "${OUT_DIR}/finger-model.json", --controller, gpc_preview]
    ready_log: " up ("
    ready_timeout_s: 60
    depends_on: [model, gateway]
    critical: true
  - name: trajectory
    board: host
    executable: "${BUILD_DIR}/nodes/trajectory/digitus-trajectory"
    ready_log: ": up ("
    args: [--script, "${SOURCE_DIR}/trajectory/config/demo_script.csv", --ts, "0.01"]
    depends_on: [controllers]
  - name: plant
    board: host
    executable: "${BUILD_DIR}/nodes/plant/digitus-plant"
    depends_on: [trajectory]
    args: [--mode, wall, --ts, "0.01", --log, "${OUT_DIR}/plant.csv"]
    critical: true
