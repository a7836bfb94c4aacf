# Pose waypoints on the Panda: the TCP visits three poses (positions [m] in the base frame,
# orientations relative to the start's, in the tool's own axes) with minimum-jerk timing, and
# rests at each; all six axes weighted.
name: panda_pose_waypoints
robot:
  file: ../examples/arms/panda.urdf
  end_effector: panda_hand_tcp
start: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]   # Franka's "ready" pose [rad]; TCP at (0.307, 0, 0.487) m
dt: 0.01
duration: 9.0
reference:
  type: pose_waypoints
  interpolation: smooth
  frame: start
  poses:
    - {position: [0.35, 0.10, 0.45], rpy: [0, pi/8, 0]}       # forward, left, down; tilted 22.5 degrees
    - {position: [0.35, -0.10, 0.45], rpy: [0, pi/8, pi/3]}   # across to the right, turned 60 degrees
    - {position: [0.307, 0.0, 0.487], quaternion: [1, 0, 0, 0]}   # back to the start pose
  times: [3.0, 6.0, 9.0]
weights: [1, 1, 1, 1, 1, 1]
controller:
  type: qp
  gain: 10
plant: kinematic
