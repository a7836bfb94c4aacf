# Playback of a recorded pose file on the Panda: tasks/poses/panda_figure_eight.csv (t, x, y, z,
# qw, qx, qy, qz at 10 Hz), resampled to dt (positions linearly, rotations by SLERP); all six
# axes weighted. Time 0 is the file's first row.
name: panda_pose_file
robot:
  file: ../examples/arms/panda.urdf
  end_effector: panda_hand_tcp
start: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]   # Franka's "ready" pose [rad]: the file's first pose
dt: 0.01
duration: 8.0
reference:
  type: pose_file
  file: poses/panda_figure_eight.csv   # relative to this task file
weights: [1, 1, 1, 1, 1, 1]
controller:
  type: qp
  gain: 10
plant: kinematic
