# Two boards, run on one machine today: "forearm" (intent + trajectory) and "hand"
# (controllers + gateway + plant). Each board has its own vendor profile; on real boards
# use deploy/dds/{vendor}-multiboard.xml (unicast peers) and start each board's part with
# the systemd units of deploy/systemd. Mixed vendors: forearm on Cyclone, hand on Fast DDS.
#   digitus-launch deploy/manifests/two-board.yaml --duration 10 --report out/report-split.json
# One board's files (node configs, env files, units, DDS XML with unicast discovery to the
# other board's address): digitus-launch two-board.yaml --board hand --emit DIR (docs/deploy.md).
description: forearm board (EMG, intent, trajectory) + hand board (controllers, gateway, plant)
domain: 0
ts: ${TS:-0.01}   # the sample time the nodes run at (--set TS=0.001)
plant_csv: "${OUT_DIR}/plant-split.csv"
log_dir: "${OUT_DIR}/logs-split"
bin_dirs:
  - "${BUILD_DIR}/nodes/plant"
  - "${BUILD_DIR}/nodes/gateway"
  - "${BUILD_DIR}/nodes/finger"
  - "${BUILD_DIR}/nodes/trajectory"
  - "${BUILD_DIR}/nodes/intent"
  - "${BUILD_DIR}/nodes/emg_source"
  - "${BUILD_DIR}/tools/digitus-sim"
  - "${BUILD_DIR}/tools/digitus-train"
boards:
  forearm:
    dds: cyclonedds
    dds_profile: "${SOURCE_DIR}/deploy/dds/{vendor}-loopback.xml"
    address: 10.200.0.1
  hand:
    dds: fastdds
    dds_profile: "${SOURCE_DIR}/deploy/dds/{vendor}-loopback.xml"
    address: 10.200.0.2
nodes:
  # hand board
  - name: model
    executable: digitus-sim
    args: [--scenario, seed-ramp, --controllers, gpc, --model, linear, --ts, "${TS:-0.01}",
           --model-out, "${OUT_DIR}/finger-model.json"]
    bus_args: false
    oneshot: true
    critical: true
  - name: plant
    board: hand
    executable: digitus-plant
    # The clock starts last, once every node has joined the bus: a participant that joins
    # a running 100 Hz loop delays it (Fast DDS: commands 10-20 ms late; docs/realtime.md).
    depends_on: [emg]
    realtime: {policy: fifo, priority: 24}
    args: [--mode, wall, --ts, "${TS:-0.01}", --log, "${OUT_DIR}/plant-split.csv"]
    critical: true
  - name: gateway
    board: hand
    executable: digitus-gateway
    ready_log: "mode, Ts"
    realtime: {policy: fifo, priority: 23}
    args: [--mode, wall, --ts, "${TS:-0.01}"]
    restart: on-failure
    critical: true
  - name: controllers
    status_name: "finger_*"   # digitus-finger names itself finger_<fingers>
    board: hand
    executable: digitus-finger
    ready_log: " up ("
    realtime: {policy: fifo, priority: 22}
    # The trajectory is on the other board: waiting for the window of each tick would hold
    # every command by the link's round trip (2 ms each way: state->actuation p50 0.9 -> 4.9 ms,
    # docs/deploy.md "Figures: boards"). The newest window, aligned, still holds the whole
    # preview; a new intent's plan reaches the commands one tick later.
    args: [--fingers, all, --model, "${OUT_DIR}/finger-model.json", --controller, gpc_preview,
           --window-wait-s, "0"]
    depends_on: [model, gateway]
    restart: on-failure
    max_restarts: 5
  # forearm board: synthetic EMG -> intent classifier (LDA trained at start-up on a synthetic
  # recording) -> GraspIntent -> trajectory. Gesture script label:seconds (1 rest/open,
  # 2 fist/power, 3 tripod, 5 pinch; intent/config/gesture_grasp_map.yaml).
  - name: emg-data
    executable: digitus-train
    args: [--make-synthetic, "${OUT_DIR}/emg-synthetic.csv", --synthetic-classes, "6"]
    bus_args: false
    oneshot: true
    critical: true
  - name: intent-model
    executable: digitus-train
    args: [--train, "${OUT_DIR}/emg-synthetic.csv", --format, csv, --classifier, lda,
           --model, "${OUT_DIR}/intent-model.json"]
    depends_on: [emg-data]
    bus_args: false
    oneshot: true
    critical: true
  - name: trajectory
    board: forearm
    executable: digitus-trajectory
    ready_log: ": up ("
    realtime: {policy: fifo, priority: 21}
    args: [--ts, "${TS:-0.01}"]
    depends_on: [controllers]
    restart: on-failure
  - name: intent
    board: forearm
    executable: digitus-intent
    ready_log: "strength"
    realtime: {policy: fifo, priority: 10}
    args: [--model, "${OUT_DIR}/intent-model.json", --classifier, lda]
    status_name: "intent*"
    depends_on: [intent-model, trajectory]
    restart: on-failure
  - name: emg
    board: forearm
    executable: digitus-emg-source
    ready_log: "frames/s"
    realtime: {policy: fifo, priority: 10}
    args: [--script, "1:1,2:2.5,1:2,3:2.5,1:1,5:2.5,1:2"]
    status_name: "emg*"
    depends_on: [intent]
    restart: on-failure
