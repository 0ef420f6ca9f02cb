mode: wall               # wall | lockstep
ts: 0.01
fingers: [thumb, index, middle, ring, little, thumb_abduction]
duty_limit_pct: 100
rate_limit_pct_per_tick: 100
joint_guard: true
deadline_ts: 2           # sample periods
startup_grace_s: 10
recover_count: 5
status_period_s: 0.1
calibration:
  index: {deg_per_count: 1.44, min_deg: 0, max_deg: 110}
