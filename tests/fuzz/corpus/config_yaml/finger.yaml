# digitus-finger settings (docs/finger-node.md). Every key is optional; these are the embedded
# defaults. Command-line --finger/--fingers/--controller/--lockstep override the file.
fingers: [index]
controller: gpc_preview    # gpc_preview | gpc | pid | pi
# ts: 0.01                 # default: the model file's sample time
preview: 20                # future set points after w(k) (paper section 4.2)
max_window_age: 5          # ticks; an older window is stale: safe hold
max_tick_gap: 2            # more skipped ticks than this: bumpless restart
window_wait_s: -1          # wall mode: wait for the window of tick k; -1 = Ts/2 (0 at Ts < 5 ms), 0 = never
lockstep: false
lockstep_wait_s: 1.0
state_timeout_s: -1        # no FingerState for this long: hold; -1 = 2 Ts (wall mode only)
status_period_s: 0.5
controller_id: 1
u_min: -100
u_max: 100
gpc: {n1: 1, n2: 50, nu: 10, alpha: 0.8, lambda: 1.0}
t_filter: [1.0, -1.6, 0.64]  # T = (1 - 0.8 z^-1)^2
