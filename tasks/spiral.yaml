# The course's constant joint-velocity motion ("the spiral"): every joint turns at a fixed
# speed for 100 s from q = 0 and the end effector's path is recorded; no controller is
# involved. The speeds are chosen so that 100 s stays inside the joint limits (the course's
# simulator did not check them): q ends at [1.2, 1.0, -1.5, 1.5, 2.0] x 0.6.
name: spiral
robot: lynx
start: [0, 0, 0, 0, 0]            # [rad]
dt: 0.01                          # [s]
duration: 100.0                   # [s]
reference:
  type: joint_velocity
  dq: [0.0072, 0.006, -0.009, 0.009, 0.012]   # [rad/s], one per joint
