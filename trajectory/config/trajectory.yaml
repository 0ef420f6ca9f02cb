# Settings of the trajectory generator (digitus-trajectory; docs/trajectory.md). All optional;
# these are the built-in defaults. The grasp library is a separate file (grasps.yaml).
ts: 0.01                         # sample time, s (the controllers' Ts)
window: 24                       # set points per window: w(k) + 20 future (paper 4.2) + 3 ticks of slack
min_confidence: 0.0              # GraspIntents below this confidence are ignored
script_lookahead_s: -1           # --script events requested this early; < 0: (window - 1) * ts
replan_tolerance_deg: 5.0        # held finger this far from its set point: replan from measured
replan_tolerance_moving_deg: 20.0  # the same mid-transition
initial_deg: {thumb: 0, index: 0, middle: 0, ring: 0, little: 0, thumb_abduction: 0}
