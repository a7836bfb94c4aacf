# A pose circle: the Panda's TCP draws a 4 cm horizontal circle in 12 s while the tool tilts
# 30 degrees, turns +90 and -90 degrees about the start tool axis and back, and comes back (orientation
# waypoints by SLERP, minimum-jerk timing); all six axes weighted.
name: panda_pose_circle
robot:
  file: ../examples/arms/panda.urdf   # relative to this task file
  end_effector: panda_hand_tcp
start: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]   # Franka's "ready" pose [rad]
dt: 0.01
duration: 12.0
reference:
  type: circle
  center: [0.26702, 0.0, 0.48687]    # [m]: 4 cm behind the start TCP (x 0.30702), which the circle starts at
  radius: 0.04
  normal: [0, 0, 1]
  period: 12.0
  orientation:
    type: waypoints
    frame: start                     # relative to the start orientation, R = R_start R
    interpolation: smooth
    rotations:                       # rpy [rad]: R = Rz(yaw) Ry(pitch) Rx(roll)
      - rpy: [0, pi/6, 0]            # tilted 30 degrees
      - rpy: [0, pi/6, pi/2]         # turned +90 degrees about the start tool axis
      - rpy: [0, pi/6, 0]
      - rpy: [0, pi/6, -pi/2]        # and -90 degrees
      - rpy: [0, pi/6, 0]
      - rpy: [0, 0, 0]               # back to the start orientation
    times: [1.5, 3.5, 5.5, 7.5, 9.5, 12.0]
weights: [1, 1, 1, 1, 1, 1]
controller:
  type: qp
  closed_loop: true
  gain: 100        # [1/s] = 1 / dt: each step removes the last step's error (the turns' curvature
                   # leaves 8 um per step; the error is that over gain x dt: 27 um at gain 30)
plant: kinematic
benchmark:                  # a scenario of `lynx-qp bench`
  singular: false
  note: >-
    The pose circle: the Panda's TCP on a 4 cm circle while the tool tilts 30 degrees and turns
    +-90 degrees about its axis (12 s, all six axes, gain 1 / dt): orientation tracking along
    a path. The QP, pinv, mink, pink and Drake's DiffIK agree to 0.02 um and 1e-9 rad (the
    error left is the turns' curvature over a period); DLS's constant damping costs 0.1 mm.
