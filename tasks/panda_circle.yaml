# A 7-joint arm from a URDF: the Franka-kinematics test arm (examples/arms/panda.urdf) draws a
# 5 cm horizontal circle with its TCP, holding the full tool orientation (all six axes
# weighted; the seventh joint is redundancy).
name: panda_circle
robot:
  file: ../examples/arms/panda.urdf   # relative to this task file
  end_effector: panda_hand_tcp        # the URDF link that is the tool
start: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]   # Franka's "ready" pose [rad]
dt: 0.01
duration: 10.0
reference:
  type: circle
  center: [0.35702, 0.0, 0.48687]    # [m]: 5 cm in front of the start TCP position
  radius: 0.05
  normal: [0, 0, 1]
  period: 5.0
weights: [1, 1, 1, 1, 1, 1]
controller:
  type: qp
  closed_loop: true
  gain: 10
plant: kinematic
