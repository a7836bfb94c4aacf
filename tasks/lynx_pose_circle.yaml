# A pose circle on the 5-joint Lynx, holding a pen: the pen's tip (the TCP, 2 cm beyond the
# end effector and turned 0.3 rad about it) draws a 4 cm horizontal circle in 12 s while the
# pen tilts 30 degrees and turns +90 and -90 degrees about its own axis and back. Five joints
# reach only the orientations whose pen axis lies in the arm's vertical plane, so the tilt is
# about the axis across that plane and the whole orientation turns with the tip's azimuth about
# the base (follow_azimuth): every pose of the path is one the Lynx can take, and all six axes
# are weighted.
name: lynx_pose_circle
robot: lynx
tool:
  position: [0, 0, 0.02]              # [m], along the end effector's z (the approach)
  rpy: [0, 0, 0.3]                    # turned 0.3 rad about it: at q5 = -0.3 the pen is square
start: [0, 0.1, 0.3, 1.2, -0.3]       # [rad]; the pen points down (1.7 degrees off), its tip at (0.18455, 0, 0.06061) m
dt: 0.01
duration: 12.0
reference:
  type: circle
  center: [0.14455, 0.0, 0.06061]     # [m]: 4 cm toward the base from the start tip
  radius: 0.04
  normal: [0, 0, 1]
  period: 12.0
  orientation:
    type: waypoints
    frame: start                      # relative to the start orientation, in the pen's own axes
    follow_azimuth: true              # and turned about the base z axis with the tip's azimuth
    interpolation: smooth
    rotations:
      - rpy: [0, -pi/6, 0]                       # tilted 30 degrees about the pen's y (across the arm's plane)
      - quaternion: [0.6830, -0.1830, -0.1830, 0.6830]  # tilted, then turned +90 degrees about the pen's axis
      - rpy: [0, -pi/6, 0]
      - quaternion: [0.6830, 0.1830, -0.1830, -0.6830]  # tilted, then turned -90 degrees
      - rpy: [0, -pi/6, 0]
      - rpy: [0, 0, 0]                            # back to the start orientation
    times: [1.5, 3.5, 5.5, 7.5, 9.5, 12.0]
weights: [1, 1, 1, 1, 1, 1]
controller:
  type: qp
  closed_loop: true
  gain: 30
plant: kinematic
benchmark:                  # a scenario of `lynx-qp bench`
  singular: false
  note: >-
    The pose circle on the 5-joint Lynx: a pen's tip on a 4 cm circle while the pen tilts 30
    degrees and turns +-90 degrees about its axis, every pose one the Lynx can take. The QP,
    pinv, mink and pink agree to 0.3 um and 5e-9 rad; DLS's constant damping costs 0.5 mm.
    Drake's DiffIK asks J v = alpha V on all six axes, which five joints meet only for a command
    exactly in their range: the closed loop's never is (by rounding), so it is stuck (alpha 0)
    from the first step.
