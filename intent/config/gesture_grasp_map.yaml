# Gesture -> grasp map of the intent node (digitus::intent::GraspMap).
# label: the class label the user trained (here the UCI "EMG data for gestures" classes);
# gesture: a name for reports ("rest" marks the rest class);
# grasp: one of open, power, spherical, tripod, pinch, lateral, hook, point (rest = open).
# Edit the right-hand side to give a trained gesture another grasp of the trajectory node.
gestures:
  - {label: 1, gesture: rest, grasp: open}
  - {label: 2, gesture: fist, grasp: power}
  - {label: 3, gesture: wrist_flexion, grasp: tripod}
  - {label: 4, gesture: wrist_extension, grasp: lateral}
  - {label: 5, gesture: radial_deviation, grasp: pinch}
  - {label: 6, gesture: ulnar_deviation, grasp: hook}
  - {label: 7, gesture: extended_palm, grasp: point}
