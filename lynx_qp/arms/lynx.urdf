<robot name="lynx">
  <link name="base_link"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <link name="link0"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <link name="link1"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <link name="link2"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <link name="link3"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <link name="link4"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <link name="end_effector"><inertial><mass value="0.1"/><inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/></inertial></link>
  <joint name="base_yaw" type="revolute"><origin xyz="0 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3999999999999999" upper="1.3999999999999999" velocity="2" effort="10"/>
    <parent link="base_link"/><child link="link0"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute"><origin xyz="0 0 0.076200000000000004" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.3999999999999999" velocity="2" effort="10"/>
    <parent link="link0"/><child link="link1"/>
  </joint>
  <joint name="elbow_pitch" type="revolute"><origin xyz="8.9429832507735476e-18 -0.14605000000000001 0" rpy="0 -0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.7" velocity="2" effort="10"/>
    <parent link="link1"/><child link="link2"/>
  </joint>
  <joint name="wrist_pitch" type="revolute"><origin xyz="1.1470348082513896e-17 0.18732499999999999 0" rpy="0 -0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8999999999999999" upper="1.7" velocity="2" effort="10"/>
    <parent link="link2"/><child link="link3"/>
  </joint>
  <joint name="wrist_roll" type="revolute"><origin xyz="0 -0 0" rpy="-1.5707963267948966 -0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="1.5" velocity="2" effort="10"/>
    <parent link="link3"/><child link="link4"/>
  </joint>
  <joint name="end_effector_joint" type="fixed"><origin xyz="0 0 0.068000000000000005" rpy="0 -0 0"/>
    <parent link="link4"/><child link="end_effector"/>
  </joint>
</robot>
