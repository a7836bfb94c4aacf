# Wrist singularity: the tool points straight down (approach axis parallel to the base axis)
# and the end effector moves along -x over the base axis, where the wrist roll and the base
# yaw turn the tool about the same line. Position and the tool's pointing (wx, wy) are
# tracked; the turn about the vertical (wz) is free.
name: wrist
robot: lynx
start: [0, 0, 0, pi/2, 0]         # [rad]; end effector at (0.187325, 0, 0.15425) m, pointing down
dt: 0.01                          # [s]
duration: 8.0                     # [s]
reference:
  type: line
  velocity: [-0.04, 0.0, 0.0]     # [m/s]: over the base axis at t = 4.7 s
weights: [1, 1, 1, 1, 1, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
benchmark:                  # a scenario of `lynx-qp bench`
  singular: true
  note: >-
    Tool pointing down, carried over the base axis (4.2-5.2 s within 2 cm of it), where the
    wrist roll and the base yaw turn the tool about the same line. Past the axis the
    pointing-down pose is reachable only outside the joint limits (the nearest configuration
    inside them, tool down, is 16 cm away at the end): pinv breaks the position limits 596
    times; the QP and mink keep them and stop (no return time: the reference never comes back).
