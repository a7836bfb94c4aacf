# Start exactly at the course's singular configuration (arm straight up, end effector on the
# base axis at full stretch; the position Jacobian has rank 1: only the arm's plane's
# horizontal remains) and move sideways and down at once, along directions the arm has lost
# there, to a point inside the workspace reached at 4 s.
name: singular_start
robot: lynx
start: [0, 0, -pi/2, 0, 0]        # [rad]; angles may be written like pi/2
dt: 0.01                          # [s]
duration: 4.0                     # [s]
reference:
  type: line
  to: [0.1, 0.1, 0.40]            # [m], reached at the end of the duration
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
benchmark:                  # a scenario of `lynx-qp bench`
  singular: true
  returns_at: 0.01             # [s]: the reference is back in the reachable, non-singular region
  note: >-
    Start at the singular q = [0, 0, -pi/2, 0, 0] (position Jacobian of rank 1) and leave along
    lost directions; the reference is reachable from the first step. The QP is under 1 mm 0.44 s
    in, mink 0.38 s: once the error passes 1 mm near the singularity, the QP's guide follows the
    reference by bounded least squares in joint space and turns the base yaw at its speed limit
    (without it, the adaptive damping and the rest pull hold the base back: 0.71 s). mink's
    error stays lower (max 2.8 against 8.8 mm): its damping is a constant 1e-6 from the first
    step. Both keep every limit, where pinv asks for 327 x the speed limit.
