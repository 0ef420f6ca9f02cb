# Digitus grasp library (docs/trajectory.md). Angles in degrees, 0 = open; times in seconds.
# This file is also compiled into digitus_trajectory as the default library.
#
# joint_limits: per-finger {min_deg, max_deg}; every target must lie inside. Omitted fingers
#   keep the defaults (thumb 0..90, index/middle/ring 0..110, little 0..100, thumb_abduction 0..90,
#   the end stops of the simulated hand).
# grasps: name -> {profile: linear | minimum_jerk, duration_s, target_deg: {all six fingers},
#   delay_s: {finger: s, ...} (optional, default 0)}. The eight names the intent side uses are
#   required: open, power, spherical, tripod, pinch, lateral, hook, point.
# aliases: other name -> grasp name.
#
# thumb_abduction: 0 = thumb in the palm plane beside the index (lateral), 90 = fully opposed.
# The delays sequence the thumb so it does not collide with the fingers: when closing, the
# abduction swings first and the thumb flexes after; when opening, the thumb extends first and
# the abduction swings back after.

joint_limits:
  thumb: {min_deg: 0, max_deg: 90}
  index: {min_deg: 0, max_deg: 110}
  middle: {min_deg: 0, max_deg: 110}
  ring: {min_deg: 0, max_deg: 110}
  little: {min_deg: 0, max_deg: 100}
  thumb_abduction: {min_deg: 0, max_deg: 90}

grasps:
  # Flat hand; also the rest posture.
  open:
    profile: minimum_jerk
    duration_s: 1.0
    target_deg: {thumb: 0, index: 0, middle: 0, ring: 0, little: 0, thumb_abduction: 0}
    delay_s: {thumb_abduction: 0.3}

  # Power / cylindrical: fingers wrap a cylinder, thumb opposed over them. The paper's seed
  # ramp: index 0 -> 100 deg in 1 s, linear (section 4.2).
  power:
    profile: linear
    duration_s: 1.0
    target_deg: {thumb: 60, index: 100, middle: 100, ring: 100, little: 95, thumb_abduction: 80}
    delay_s: {thumb: 0.25}

  # Spherical: fingers spread around a ball, partly flexed.
  spherical:
    profile: minimum_jerk
    duration_s: 1.0
    target_deg: {thumb: 50, index: 60, middle: 60, ring: 60, little: 55, thumb_abduction: 70}
    delay_s: {thumb: 0.2}

  # Tripod: thumb, index and middle pulps meet; ring and little tucked.
  tripod:
    profile: minimum_jerk
    duration_s: 0.8
    target_deg: {thumb: 45, index: 55, middle: 55, ring: 100, little: 95, thumb_abduction: 75}
    delay_s: {thumb: 0.2}

  # Pulp pinch: thumb and index pulps meet; the other fingers stay open.
  pinch:
    profile: minimum_jerk
    duration_s: 0.8
    target_deg: {thumb: 45, index: 60, middle: 0, ring: 0, little: 0, thumb_abduction: 70}
    delay_s: {thumb: 0.2}

  # Lateral / key: fingers flex first, then the thumb (in the palm plane) closes onto the side
  # of the index.
  lateral:
    profile: minimum_jerk
    duration_s: 1.0
    target_deg: {thumb: 45, index: 90, middle: 100, ring: 100, little: 95, thumb_abduction: 10}
    delay_s: {thumb: 0.5}

  # Hook: fingers curled (a bag handle), thumb out of the way.
  hook:
    profile: minimum_jerk
    duration_s: 0.8
    target_deg: {thumb: 0, index: 80, middle: 80, ring: 80, little: 80, thumb_abduction: 0}

  # Point: index extended, the other fingers closed, thumb over the middle.
  point:
    profile: minimum_jerk
    duration_s: 0.8
    target_deg: {thumb: 60, index: 0, middle: 100, ring: 100, little: 95, thumb_abduction: 40}
    delay_s: {thumb: 0.3}

aliases:
  rest: open
  cylindrical: power
  pulp_pinch: pinch
  key: lateral
