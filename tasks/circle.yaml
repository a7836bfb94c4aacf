# The course's circle: a 3 cm circle in the vertical y-z plane in front of the arm, drawn
# twice (period 5 s, 10 s), with the start orientation held about the base y axis (the
# course's orientation constraint: wx and wz free).
name: circle
robot: lynx                  # the built-in Lynx; or an arm file, relative to this file
start: [0, 0, 0, 0, 0]       # [rad]; the end effector is at (0.255325, 0, 0.22225) m
dt: 0.01                     # control period [s]
duration: 10.0               # [s]
reference:
  type: circle
  center: [0.255325, 0.0, 0.19225]   # [m], base frame: 3 cm below the start
  radius: 0.03                       # [m]
  normal: [1, 0, 0]                  # the circle turns right-handed about +x
  period: 5.0                        # [s] per turn
weights: [1, 1, 1, 0, 1, 0]  # vx vy vz wx wy wz; 0 (or null) = unconstrained, the course's NaN
controller:
  type: qp                   # pinv | dls | qp | mink
  closed_loop: true          # false: the course's open loop (the reference's twist only)
  gain: 10                   # closed-loop gain [1/s]
plant: kinematic             # kinematic (q += dq dt) | mujoco
benchmark:                  # a scenario of `lynx-qp bench`
  singular: false
  note: >-
    The course's circle: no singularity, the accuracy reference. The QP and pinv agree to 1e-7
    m. mink's orientation error is smaller (6e-5 against 1.4e-3 rad) because it holds the
    tool's own y axis, the QP the y component of the base-frame rotation vector, which the free
    turns about x and z disturb. mink's step is about 5x the QP's: it updates MuJoCo's
    kinematics and builds its QP in Python every step.
