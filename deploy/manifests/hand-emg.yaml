# The full chain on one machine, one vendor (--dds, else the nodes' default), wall clock:
# synthetic EMG -> intent classifier (LDA trained at start-up) -> trajectory -> GPC with
# preview per finger -> gateway -> simulated hand. The demo's second run (deploy/demo.sh):
#   digitus-launch deploy/manifests/hand-emg.yaml --duration 15 --report out/report-emg.json --plot out/plots-emg
# The report's latency_us.intent_to_command and intent_to_motion measure the chain from a
# new GraspIntent to the first command acting on it and to the first finger moving (docs/launch.md).
description: six-DoF hand driven by EMG (synthetic) through the classifier, wall clock, GPC with preview
domain: 0
ts: ${TS:-0.01}   # the sample time the nodes run at (--set TS=0.001)
grace_s: 3
plant_csv: "${OUT_DIR}/plant-emg.csv"
log_dir: "${OUT_DIR}/logs-emg"
bin_dirs:
  - "${BUILD_DIR}/nodes/plant"
  - "${BUILD_DIR}/nodes/gateway"
  - "${BUILD_DIR}/nodes/finger"
  - "${BUILD_DIR}/nodes/trajectory"
  - "${BUILD_DIR}/nodes/intent"
  - "${BUILD_DIR}/nodes/emg_source"
  - "${BUILD_DIR}/tools/digitus-sim"
  - "${BUILD_DIR}/tools/digitus-train"
nodes:
  # One-shots: the design model of the controllers (the plant's linearised physics), a
  # synthetic EMG recording (8 channels, classes 1..6) and the LDA classifier trained on it.
  - name: model
    executable: digitus-sim
    args: [--scenario, seed-ramp, --controllers, gpc, --model, linear, --ts, "${TS:-0.01}",
           --model-out, "${OUT_DIR}/finger-model-emg.json"]
    bus_args: false
    oneshot: true
    critical: true
  - name: emg-data
    executable: digitus-train
    args: [--make-synthetic, "${OUT_DIR}/emg-synthetic-emg.csv", --synthetic-classes, "6"]
    bus_args: false
    oneshot: true
    critical: true
  - name: intent-model
    executable: digitus-train
    args: [--train, "${OUT_DIR}/emg-synthetic-emg.csv", --format, csv, --classifier, lda,
           --model, "${OUT_DIR}/intent-model-emg.json"]
    depends_on: [emg-data]
    bus_args: false
    oneshot: true
    critical: true
  - name: plant
    executable: digitus-plant
    # The clock starts last, once every node has joined the bus: a participant that joins
    # a running 100 Hz loop delays it (Fast DDS: commands 10-20 ms late; docs/realtime.md).
    depends_on: [emg]
    # cpu_latency_us 0: no CPU halts while the stack runs (PM QoS), so the tick's timer and the
    # chain's wake-ups do not wait for a halted vCPU to be woken (docs/realtime.md). Costs
    # power: a battery board sets a larger value or none.
    realtime: {policy: fifo, priority: 24, cpu_latency_us: 0}
    args: [--mode, wall, --ts, "${TS:-0.01}", --log, "${OUT_DIR}/plant-emg.csv"]
    restart: never
    critical: true
  - name: gateway
    executable: digitus-gateway
    ready_log: "mode, Ts"
    # The CPU watch: up to 10 ms more deadline for time a CPU did not run (a host's vCPU stop
    # under a controller, seen by a SCHED_FIFO 99 thread per CPU; a hung controller gets none),
    # so such a stop is not taken for a dead controller (docs/realtime.md "Machine stalls").
    # --set CPU_STALL_CREDIT=0 turns it off; it costs a ~5 us wake-up per min(1 ms, Ts/4) per CPU.
    realtime: {policy: fifo, priority: 23}
    args: [--mode, wall, --ts, "${TS:-0.01}", --cpu-stall-credit-s, "${CPU_STALL_CREDIT:-0.01}"]
    restart: on-failure
    max_restarts: 3
    critical: true
  - name: controllers
    status_name: "finger_*"   # digitus-finger names itself finger_<fingers>
    executable: digitus-finger
    ready_log: " up ("
    realtime: {policy: fifo, priority: 22}
    args: [--fingers, all, --model, "${OUT_DIR}/finger-model-emg.json", --controller, gpc_preview]
    depends_on: [model, gateway]
    restart: on-failure
    max_restarts: 5
    backoff_s: 0.2
  - name: trajectory
    executable: digitus-trajectory   # grasps from intent/grasp (no --script)
    args: [--ts, "${TS:-0.01}"]
    ready_log: ": up ("
    realtime: {policy: fifo, priority: 21}
    depends_on: [controllers]
    restart: on-failure
  - name: intent
    executable: digitus-intent
    ready_log: "strength"
    realtime: {policy: fifo, priority: 10}
    args: [--model, "${OUT_DIR}/intent-model-emg.json", --classifier, lda, --strength, "20"]
    status_name: "intent*"
    depends_on: [intent-model, trajectory]
    restart: on-failure
  # The gesture script, label:seconds (intent/config/gesture_grasp_map.yaml ->
  # trajectory/config/grasps.yaml): 1 rest = open, 2 fist = power (all six fingers close,
  # thumb abduction to 80 deg), 3 wrist flexion = tripod, 4 wrist extension = lateral (straight
  # from tripod: the thumb abduction swings 75 -> 10 deg), 5 radial deviation = pinch: four
  # grasps, seven grasp changes, 12 s; the source loops the script in a longer run.
  - name: emg
    executable: digitus-emg-source
    ready_log: "frames/s"
    realtime: {policy: fifo, priority: 10}
    args: [--script, "1:1,2:2,1:1.5,3:2,4:2,1:1.5,5:1.5,1:0.5"]
    status_name: "emg*"
    depends_on: [intent]
    restart: on-failure
