# The demo (deploy/manifests/hand-wall.yaml) with DDS Security on (docs/security.md): every
# bus node runs with --security ${OUT_DIR}/pki/<node>, the launcher's monitor with
# ${OUT_DIR}/pki/monitor. Make the credentials first, then run:
#   digitus-pki tests/security/hand-secure.yaml --out-dir out
#   digitus-launch tests/security/hand-secure.yaml --out-dir out --duration 10 --report out/r.json
# tests/security (security_stack_*) runs it on each vendor.
security:
  enabled: "${SECURITY:-on}"
  dir: "${OUT_DIR}/pki"
  estop_writers: [estop_button]   # an identity of its own (digitus-topic pub system/estop)
description: six-DoF hand, wall clock, DDS Security on, scripted grasp sequence, GPC with preview per finger
domain: 0
ts: ${TS:-0.01}   # the sample time the nodes run at (--set TS=0.001)
grace_s: 3
plant_csv: "${OUT_DIR}/plant-secure.csv"
log_dir: "${OUT_DIR}/logs-secure"
bin_dirs:
  - "${BUILD_DIR}/nodes/plant"
  - "${BUILD_DIR}/nodes/gateway"
  - "${BUILD_DIR}/nodes/finger"
  - "${BUILD_DIR}/nodes/trajectory"
  - "${BUILD_DIR}/tools/digitus-sim"
nodes:
  # One-shot: the design model the controllers load (the plant's linearised physics).
  - name: model
    executable: digitus-sim
    args: [--scenario, seed-ramp, --controllers, gpc, --model, linear, --ts, "${TS:-0.01}",
           --model-out, "${OUT_DIR}/finger-model.json"]
    bus_args: false
    oneshot: true
    critical: true
  - name: plant
    executable: digitus-plant
    # The clock starts last, once every node has joined the bus: a participant that joins
    # a running 100 Hz loop delays it (Fast DDS: commands 10-20 ms late; docs/realtime.md).
    depends_on: [trajectory]
    # cpu_latency_us 0: no CPU halts while the stack runs (PM QoS), so the tick's timer and the
    # chain's wake-ups do not wait for a halted vCPU to be woken (docs/realtime.md). Costs
    # power: a battery board sets a larger value or none.
    realtime: {policy: fifo, priority: 24, cpu_latency_us: 0}
    args: [--mode, wall, --ts, "${TS:-0.01}", --log, "${OUT_DIR}/plant-secure.csv"]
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
    args: [--fingers, all, --model, "${OUT_DIR}/finger-model.json", --controller, gpc_preview]
    depends_on: [model, gateway]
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
