# Shoulder singularity: the course's -x line continued through the base axis. From q = 0 the
# end effector moves at 5 cm/s along -x; at t = 5.1 s it passes over the base (x = 0), where
# the base yaw stops moving it and the sideways direction is lost. The base's range (+-1.4 rad)
# cannot turn the arm around, so past the axis the arm must reach backwards.
name: shoulder_line
robot: lynx
start: [0, 0, 0, 0, 0]            # [rad]
dt: 0.01                          # [s]
duration: 8.0                     # [s]
reference:
  type: line
  velocity: [-0.05, 0.0, 0.0]     # [m/s]
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
benchmark:                  # a scenario of `lynx-qp bench`
  singular: true
  returns_at: 5.5             # [s]: the reference is back in the reachable, non-singular region
  note: >-
    The -x line over the base axis (4.7-5.5 s within 2 cm of it): the base yaw loses the sideways direction there, and past the axis the arm must lean back.
