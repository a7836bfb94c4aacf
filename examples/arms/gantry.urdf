<?xml version="1.0"?>
<!-- A 4-joint test arm with every URDF feature lynx-qp reads: a prismatic rail, a continuous
     joint, a fixed joint between two movable ones, a non-unit axis, rpy origins, a joint with
     no velocity limit (2.0 rad/s is taken) and a camera branch off the chain. -->
<robot name="gantry">
  <link name="world_base"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="carriage"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="turret"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="bracket"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="arm"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="forearm"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <link name="camera"/>
  <joint name="rail" type="prismatic">
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <parent link="world_base"/><child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" velocity="0.5" effort="100"/>
  </joint>
  <joint name="turn" type="continuous">
    <origin xyz="0 0 0.05" rpy="0 0 0.3"/>
    <parent link="carriage"/><child link="turret"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="bracket_mount" type="fixed">
    <origin xyz="0.04 0 0.1" rpy="0.2 -0.1 0.05"/>
    <parent link="turret"/><child link="bracket"/>
  </joint>
  <joint name="lift" type="revolute">
    <origin xyz="0 0 0.02" rpy="1.5707963267948966 0 0"/>
    <parent link="bracket"/><child link="arm"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-1.5" upper="1.5" effort="10"/>
  </joint>
  <joint name="bend" type="revolute">
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <parent link="arm"/><child link="forearm"/>
    <axis xyz="0 0 -3"/>
    <limit lower="-2.0" upper="2.0" velocity="1.5" effort="10"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <origin xyz="0.2 0.01 0" rpy="0 1.5707963267948966 0"/>
    <parent link="forearm"/><child link="tool"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <origin xyz="0 0.05 0.1" rpy="0 0 0"/>
    <parent link="turret"/><child link="camera"/>
  </joint>
</robot>
