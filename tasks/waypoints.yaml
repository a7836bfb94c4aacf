# Pick and place: from q = 0 through three points with the minimum-jerk timing (the end
# effector stops at each point), position only.
name: waypoints
robot: lynx
start: [0, 0, 0, 0, 0]            # [rad]
dt: 0.01                          # [s]
duration: 8.0                     # [s]; the path ends at 6 s and holds the last point
reference:
  type: waypoints
  points:                         # [m], base frame
    - [0.22, 0.10, 0.15]
    - [0.20, -0.10, 0.12]
    - [0.25, 0.00, 0.22]
  times: [2.0, 4.0, 6.0]          # [s], strictly increasing
  interpolation: smooth           # linear | smooth (zero velocity at every point)
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
