# Start exactly at the course's singular configuration (arm straight up, end effector on the
# base axis; the position Jacobian has rank 1) and move sideways and forward at once, along
# directions the arm has lost there.
name: singular_start
robot: lynx
start: [0, 0, -pi/2, 0, 0]        # [rad]; angles may be written like pi/2
dt: 0.01                          # [s]
duration: 4.0                     # [s]
reference:
  type: line
  velocity: [0.02, 0.02, 0.0]     # [m/s]
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
