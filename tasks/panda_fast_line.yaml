# A line drawn three times faster than the Panda's joints allow: the TCP is asked to cross
# 0.39 m along +y in 0.1 s (3.9 m/s; the pinv answer is 3.0x the joint speed limits at the
# start) and then hold, the orientation held too. With scaling: direction the QP meets the
# largest fraction of each step's command the limits allow, exactly along it, so the TCP stays
# on the line and arrives late (statuses "scaled"); without it the least-squares answer trades
# one axis against another and the path bends (benchmarks/scaling.py runs both).
name: panda_fast_line
robot:
  file: ../examples/arms/panda.urdf
  end_effector: panda_hand_tcp
start: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]   # Franka's "ready" pose [rad]; TCP at (0.307, 0, 0.487) m
dt: 0.01
duration: 0.6
reference:
  type: waypoints
  points: [[0.307, 0.39, 0.487]]   # [m], base frame
  times: [0.1]
  interpolation: linear
weights: [1, 1, 1, 1, 1, 1]
controller:
  type: qp
  gain: 10
  scaling: direction
plant: kinematic
