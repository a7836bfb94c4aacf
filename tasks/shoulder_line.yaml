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
  note: >-
    The -x line over the base axis (4.7-5.5 s within 2 cm of it), then behind the base. Past
    the axis the reference is reachable only outside the joint limits (the nearest
    configuration inside them ends 9 cm away): pinv follows it by breaking the position limits
    488 times; the QP and mink keep them, stop pressed against them, and cannot recover (no
    return time: the reference never comes back).
