<?xml version="1.0"?>
<!-- A 5-joint hobby arm in the layout of the SO-100 / SO-101 (base pan, shoulder lift, elbow
     flex, wrist flex, wrist roll, and a gripper jaw off the chain). Dimensions are round
     figures of that size, not the published model; the origins carry rpy turns and one axis
     is not of unit length, as in files exported from CAD. -->
<robot name="so_arm">
  <link name="base"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="shoulder"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="upper_arm"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="lower_arm"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="wrist"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="gripper"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="jaw"><inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="gripper_tip"/>
  <joint name="shoulder_pan" type="revolute">
    <origin xyz="0.0388 0 0.0624" rpy="0 0 3.14159"/>
    <parent link="base"/><child link="shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.92" upper="1.92" velocity="3.0" effort="3"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <origin xyz="-0.0304 -0.0183 0.0542" rpy="-1.5708 -1.5708 0"/>
    <parent link="shoulder"/><child link="upper_arm"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1.75" upper="1.75" velocity="3.0" effort="3"/>
  </joint>
  <joint name="elbow_flex" type="revolute">
    <origin xyz="-0.1126 -0.028 0" rpy="0 0 1.5708"/>
    <parent link="upper_arm"/><child link="lower_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.69" upper="1.69" velocity="3.0" effort="3"/>
  </joint>
  <joint name="wrist_flex" type="revolute">
    <origin xyz="-0.1349 0.0052 0" rpy="0 0 -1.5708"/>
    <parent link="lower_arm"/><child link="wrist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.66" upper="1.66" velocity="3.0" effort="3"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <origin xyz="0 -0.0611 0.0181" rpy="1.5708 0.0486 3.14159"/>
    <parent link="wrist"/><child link="gripper"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.74" upper="2.84" velocity="3.0" effort="3"/>
  </joint>
  <joint name="gripper_jaw" type="revolute">
    <origin xyz="0.0202 0.0188 -0.0234" rpy="1.5708 0 0"/>
    <parent link="gripper"/><child link="jaw"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.17" upper="1.75" velocity="3.0" effort="3"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <origin xyz="-0.008 0 -0.098" rpy="0 0 0"/>
    <parent link="gripper"/><child link="gripper_tip"/>
  </joint>
</robot>
