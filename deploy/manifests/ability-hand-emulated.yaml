# The whole stack on an emulated PSYONIC Ability Hand: digitus-hand-emulator speaks the hand's
# UART API on a pseudo-terminal (plant_sim's hand with the Ability Hand parameters), the
# gateway drives it with the ability-hand backend (voltage mode, reply variant 2, stuffing),
# six GPC controllers with preview, the scripted grasp sequence. A demo and a test
# (tests/launch, launch_hand-ability-cyclonedds: 0 SAFE transitions, tracking within the
# simulated plant's bounds). docs/hardware.md.
#   digitus-launch deploy/manifests/ability-hand-emulated.yaml --duration 10 --report out/report.json
# For a real hand: drop the `hand` node and point --device at the adapter (docs/hardware.md).
description: six-DoF Ability Hand emulated on a pty, wall clock, ability-hand backend, GPC with preview
domain: 0
ts: ${TS:-0.01}   # the sample time the nodes run at (--set TS=0.001)
grace_s: 3
plant_csv: "${OUT_DIR}/plant.csv"
log_dir: "${OUT_DIR}/logs"
bin_dirs:
  - "${BUILD_DIR}/tools/digitus-hand-emulator"
  - "${BUILD_DIR}/nodes/gateway"
  - "${BUILD_DIR}/nodes/finger"
  - "${BUILD_DIR}/nodes/trajectory"
  - "${BUILD_DIR}/tools/digitus-sim"
nodes:
  # One-shot: the design model, the linearised physics of the Ability Hand parameter set.
  - name: model
    executable: digitus-sim
    args: [--scenario, seed-ramp, --controllers, gpc, --model, linear, --ts, "${TS:-0.01}",
           --hand, "${SOURCE_DIR}/plant_sim/config/hand_ability.yaml",
           --model-out, "${OUT_DIR}/finger-model.json"]
    bus_args: false
    oneshot: true
    critical: true
  # The hand: a pty linked at a fixed path; its CSV log is the plant log (energy). It stands
  # for hardware, whose replies the host's load cannot delay: real time above every node, so
  # that a late reply here is the link's fault the backend must handle, not the test machine's.
  - name: hand
    executable: digitus-hand-emulator
    realtime: {policy: fifo, priority: 26}
    args: [--link, "${OUT_DIR}/hand.pty", --log, "${OUT_DIR}/plant.csv",
           --hand, "${SOURCE_DIR}/plant_sim/config/hand_ability.yaml"]
    bus_args: false
    ready_log: "linked at"
    restart: never
    critical: true
  - name: controllers
    status_name: "finger_*"
    executable: digitus-finger
    ready_log: " up ("
    realtime: {policy: fifo, priority: 22}
    args: [--fingers, all, --model, "${OUT_DIR}/finger-model.json", --controller, gpc_preview]
    depends_on: [model]
    restart: on-failure
    max_restarts: 5
    backoff_s: 0.2
  - name: trajectory
    executable: digitus-trajectory
    ready_log: ": up ("
    realtime: {policy: fifo, priority: 21}
    args: [--script, "${SOURCE_DIR}/trajectory/config/demo_script.csv", --ts, "${TS:-0.01}"]
    depends_on: [controllers]
    restart: on-failure
  # The gateway owns the clock here (its backend ticks the hand): it starts last, once every
  # node has joined the bus, as digitus-plant does in hand-wall.yaml.
  - name: gateway
    executable: digitus-gateway
    ready_log: "mode, Ts"
    # cpu_latency_us 0: no CPU halts while the stack runs (PM QoS), so the tick's timer and the
    # chain's wake-ups do not wait for a halted vCPU to be woken (docs/realtime.md). Costs
    # power: a battery board sets a larger value or none.
    realtime: {policy: fifo, priority: 24, cpu_latency_us: 0}
    # The CPU watch: up to 10 ms more deadline for time a CPU did not run (a host's vCPU stop
    # under a controller, seen by a SCHED_FIFO 99 thread per CPU; a hung controller gets none),
    # so such a stop is not taken for a dead controller (docs/realtime.md "Machine stalls").
    # --set CPU_STALL_CREDIT=0 turns it off; it costs a ~5 us wake-up per min(1 ms, Ts/4) per CPU.
    args: [--mode, wall, --ts, "${TS:-0.01}", --cpu-stall-credit-s, "${CPU_STALL_CREDIT:-0.01}",
           --backend, ability-hand,
           --device, "${OUT_DIR}/hand.pty", --reply, "2", --stuffing, "on",
           --config, "${SOURCE_DIR}/tools/digitus-hand-emulator/config/gateway-emulated-link.yaml"]
    depends_on: [trajectory, hand]
    restart: never
    critical: true
