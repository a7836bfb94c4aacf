# Elbow singularity: out past full stretch and back. The reference leaves the reachable
# sphere (0.401 m about the shoulder) at about t = 2 s, reaches 0.467 m at t = 3 s and is back
# inside at about t = 4 s; it ends well inside at t = 6 s and holds.
name: stretch
robot: lynx
start: [0, 0, 0, 0, 0]            # [rad]
dt: 0.01                          # [s]
duration: 8.0                     # [s]
reference:
  type: waypoints
  points:
    - [0.45, 0.0, 0.20]           # [m]: beyond full stretch
    - [0.20, 0.0, 0.20]           # back inside
  times: [3.0, 6.0]               # [s]
  interpolation: linear
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
  gain: 10                        # [1/s]
benchmark:                  # a scenario of `lynx-qp bench`
  singular: true
  returns_at: 4.0             # [s]: the reference is back in the reachable, non-singular region
  note: >-
    Out past full stretch (outside the reachable sphere from 1.7 to 4.0 s) and back. The QP is
    back under 1 mm the moment the reference returns: its rest pull decides which way the elbow
    bends out of full stretch. mink folds the elbow the other way, ends pressed against the
    elbow and wrist limits, and never recovers; pinv and DLS recover only by breaking the
    limits.
