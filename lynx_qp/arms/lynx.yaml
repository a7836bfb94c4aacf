# The Lynx (Lynxmotion AL5D, UPenn MEAM520) as an arm file; copy it to describe another arm.
# Standard DH: A_i = Rz(q_i + offset) Tz(d) Tx(a) Rx(alpha). SI units: m, rad, rad/s.
# Angles may be numbers or expressions like pi/2, -pi/2, 0.5*pi.
name: lynx
joints:
  - {name: base_yaw,       a: 0.0,      alpha: -pi/2, d: 0.0762, offset: 0,     q_min: -1.4, q_max: 1.4, dq_max: 2.0}
  - {name: shoulder_pitch, a: 0.14605,  alpha: 0,     d: 0,      offset: -pi/2, q_min: -1.2, q_max: 1.4, dq_max: 2.0}
  - {name: elbow_pitch,    a: 0.187325, alpha: 0,     d: 0,      offset: pi/2,  q_min: -1.8, q_max: 1.7, dq_max: 2.0}
  - {name: wrist_pitch,    a: 0.0,      alpha: -pi/2, d: 0,      offset: -pi/2, q_min: -1.9, q_max: 1.7, dq_max: 2.0}
  - {name: wrist_roll,     a: 0.0,      alpha: 0,     d: 0.068,  offset: 0,     q_min: -2.0, q_max: 1.5, dq_max: 2.0}
# Joint points (the course's layout): a frame index and an offset [m] in that frame.
points:
  - {frame: 0}          # base
  - {frame: 1}          # shoulder
  - {frame: 2}          # elbow
  - {frame: 3}          # wrist
  - {frame: 4, offset: [0, 0, 0.034]}   # wrist-roll servo, L4 along the approach axis
  - {frame: 5}          # end effector
