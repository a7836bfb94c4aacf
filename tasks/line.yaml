# The course's straight line: from q = 0 the end effector moves at 1 cm/s along -x for 5 s,
# toward the base, far from any singularity (an accuracy reference). Position only: the
# orientation is free (weights 0 on wx wy wz).
name: line
robot: lynx
start: [0, 0, 0, 0, 0]            # [rad]; end effector at (0.255325, 0, 0.22225) m
dt: 0.01                          # [s]
duration: 5.0                     # [s]
reference:
  type: line
  velocity: [-0.01, 0.0, 0.0]     # [m/s], base frame; or `to: [x, y, z]` [m]
weights: [1, 1, 1, 0, 0, 0]       # vx vy vz wx wy wz
controller:
  type: qp
  closed_loop: true
  gain: 10                        # [1/s]
benchmark:                  # a scenario of `lynx-qp bench`
  singular: false
  note: >-
    The course's line: no singularity, the accuracy reference. QP, pinv and mink agree to 2e-8
    m; DLS's constant damping costs 0.2 mm.
