# The hand side of the simulated hand for digitus-commission (docs/commissioning.md): the
# plant and the gateway, in lockstep (deterministic: the commissioned experiment is then the
# offline one of `digitus-sim --scenario identify`, sample for sample). digitus-commission
# starts it once per posture and sets the variables:
#   FINGERS (the commissioned fingers: the gateway waits for no one else), POSTURE,
#   HAND_FILE (the plant_sim hand file in that posture), TICKS (0: no limit), TS, INITIAL_DEG.
#   digitus-commission deploy/manifests/commission-sim.yaml --fingers index --out out/commission \
#       --json out/commission/report.json
description: simulated hand side (plant + gateway, lockstep) for commissioning
domain: 0
ts: ${TS:-0.01}   # the sample time the nodes run at (--set TS=0.001)
grace_s: 3
log_dir: "${OUT_DIR}/logs"
bin_dirs:
  - "${BUILD_DIR}/nodes/plant"
  - "${BUILD_DIR}/nodes/gateway"
nodes:
  - name: gateway
    executable: digitus-gateway
    args: [--mode, lockstep, --ts, "${TS:-0.01}", --fingers, "${FINGERS:-index}"]
    critical: true
  - name: plant
    executable: digitus-plant
    args: [--mode, lockstep, --ts, "${TS:-0.01}", --ticks, "${TICKS:-0}",
           --hand, "${HAND_FILE}", --initial-deg, "${INITIAL_DEG:-55}",
           --log, "${OUT_DIR}/plant-${POSTURE:-palm_perpendicular}.csv"]
    depends_on: [gateway]
    critical: true
