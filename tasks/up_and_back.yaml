# Straight up and back down: the reference rises above the arm's highest point (0.4776 m, the
# straight-up configuration q = [0, 0, -pi/2, 0, 0], on the base axis) and comes back down in
# front of the arm.
name: up_and_back
robot: lynx
start: [0, 0, 0, 0, 0]            # [rad]
dt: 0.01                          # [s]
duration: 8.0                     # [s]
reference:
  type: waypoints
  points:
    - [0.0, 0.0, 0.50]            # [m]: above the reachable top
    - [0.20, 0.0, 0.25]           # back down in front
  times: [3.0, 6.0]               # [s]
  interpolation: smooth
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
benchmark:                  # a scenario of `lynx-qp bench`
  singular: true
  returns_at: 3.9             # [s]: the reference is back in the reachable, non-singular region
  note: >-
    Up past the straight-up configuration (unreachable from 2.2 to 3.9 s) and back down in
    front. The QP is under 1 mm at the return; mink 0.65 s later (its constant damping leaves
    the lost directions to chance at the top).
