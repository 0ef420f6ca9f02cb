mode: lockstep
ts: 0.01
fingers: [index, middle]
duty_limit_pct: 80
rate_limit_pct_per_tick: 20
joint_guard: true
deadline_ts: 2
startup_grace_s: 5
recover_count: 3
calibration:
  index: {deg_per_count: 1.44, min_deg: 0, max_deg: 110}
  middle: {deg_per_count: 0.72, min_deg: 0, max_deg: 100}
