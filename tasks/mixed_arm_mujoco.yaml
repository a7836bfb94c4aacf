# A user's own MJCF arm (examples/arms/mixed_arm.xml: a slide joint, a finger off the chain)
# on the MuJoCo plant built from that same file: the finger is held still, velocity
# actuators drive the chain's joints.
name: mixed_arm_mujoco
robot:
  file: ../examples/arms/mixed_arm.xml
  end_effector: tool                  # an MJCF site
start: [0.1, 0, 0.5, 0.8, 0.5, 0]
dt: 0.01
duration: 4.0
reference:
  type: line
  to: [0.30, 0.20, 0.10]             # [m], reached at the end
weights: [1, 1, 1, 0, 0, 0]
controller:
  type: qp
plant: mujoco
