# digitus-plant, lockstep demo (docs/plant-node.md)
mode: lockstep
ts: 0.01
ticks: 600
seed: 7
initial_deg: [5, 10, 10, 10, 10, 0]
log: out/plant.csv
fingers: [thumb, index, middle, ring, little, thumb_abduction]
hold_ticks: 2
status_period_s: 0.1
lockstep_announce_s: 0.2
startup_wait_s: 10
name: plant
