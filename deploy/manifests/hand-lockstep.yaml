# The demo in lockstep: the plant publishes SimClock{k}, waits for Actuation{k}, then steps.
# Deterministic and faster than real time; the run ends when the plant has done --ticks.
#   digitus-launch deploy/manifests/hand-lockstep.yaml --report out/report-lockstep.json
description: six-DoF hand, lockstep clock, scripted grasp sequence, GPC with preview per finger
domain: 0
ts: ${TS:-0.01}   # the sample time the nodes run at (--set TS=0.001)
grace_s: 3
plant_csv: "${OUT_DIR}/plant-lockstep.csv"
log_dir: "${OUT_DIR}/logs-lockstep"
bin_dirs:
  - "${BUILD_DIR}/nodes/plant"
  - "${BUILD_DIR}/nodes/gateway"
  - "${BUILD_DIR}/nodes/finger"
  - "${BUILD_DIR}/nodes/trajectory"
  - "${BUILD_DIR}/tools/digitus-sim"
nodes:
  - name: model
    executable: digitus-sim
    args: [--scenario, seed-ramp, --controllers, gpc, --model, linear, --ts, "${TS:-0.01}",
           --model-out, "${OUT_DIR}/finger-model.json"]
    bus_args: false
    oneshot: true
    critical: true
  - name: gateway
    executable: digitus-gateway
    args: [--mode, lockstep, --ts, "${TS:-0.01}"]
    critical: true
  - name: controllers
    status_name: "finger_*"   # digitus-finger names itself finger_<fingers>
    executable: digitus-finger
    args: [--fingers, all, --model, "${OUT_DIR}/finger-model.json", --controller, gpc_preview,
           --lockstep]
    depends_on: [model, gateway]
    critical: true
  - name: trajectory
    executable: digitus-trajectory
    args: [--script, "${SOURCE_DIR}/trajectory/config/demo_script.csv", --ts, "${TS:-0.01}"]
    depends_on: [controllers]
    critical: true
  # Last: the clock starts once everybody listens. Its clean exit after --ticks ends the
  # run ("always" is not wanted here: a finished plant is the end of the experiment).
  - name: plant
    executable: digitus-plant
    args: [--mode, lockstep, --ts, "${TS:-0.01}", --ticks, "800", --log, "${OUT_DIR}/plant-lockstep.csv"]
    depends_on: [gateway, controllers, trajectory]
    critical: true
    ends_run: true
