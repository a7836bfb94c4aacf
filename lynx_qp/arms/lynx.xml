<mujoco model="lynx">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 0.0" integrator="implicitfast"/>
  <default><geom density="1000" rgba="0.8 0.5 0.2 1"/></default>
  <worldbody>
    <geom name="base" type="cylinder" size="0.04 0.01" pos="0 0 -0.01" rgba="0.3 0.3 0.3 1"/>
    <site name="point0" pos="0 0 0" size="0.006"/>
    <body name="link0" pos="0 0 0" quat="1 0 0 0">
      <joint name="base_yaw" type="hinge" axis="0 0 1" range="-1.3999999999999999 1.3999999999999999"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.076200000000000004" size="0.012"/>
      <site name="point1" pos="0 0 0.076200000000000004" size="0.006"/>
      <body name="link1" pos="0 0 0.076200000000000004" quat="0.70710678118654757 -0.70710678118654746 -0 0">
        <joint name="shoulder_pitch" type="hinge" axis="0 0 1" range="-1.2 1.3999999999999999"/>
        <geom type="capsule" fromto="0 0 0 8.9429832507735476e-18 -0.14605000000000001 0" size="0.012"/>
        <site name="point2" pos="8.9429832507735476e-18 -0.14605000000000001 0" size="0.006"/>
        <body name="link2" pos="8.9429832507735476e-18 -0.14605000000000001 0" quat="0.70710678118654757 0 -0 -0.70710678118654746">
          <joint name="elbow_pitch" type="hinge" axis="0 0 1" range="-1.8 1.7"/>
          <geom type="capsule" fromto="0 0 0 1.1470348082513896e-17 0.18732499999999999 0" size="0.012"/>
          <site name="point3" pos="1.1470348082513896e-17 0.18732499999999999 0" size="0.006"/>
          <body name="link3" pos="1.1470348082513896e-17 0.18732499999999999 0" quat="0.70710678118654757 0 0 0.70710678118654746">
            <joint name="wrist_pitch" type="hinge" axis="0 0 1" range="-1.8999999999999999 1.7"/>
            <geom type="sphere" size="0.012"/>
            <site name="point4" pos="0.034000000000000002 2.0818995585505005e-18 2.0818995585505005e-18" size="0.006"/>
            <body name="link4" pos="0 -0 0" quat="0.5 -0.5 0.5 -0.5">
              <joint name="wrist_roll" type="hinge" axis="0 0 1" range="-2 1.5"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.068000000000000005" size="0.012"/>
              <site name="point5" pos="0 0 0.068000000000000005" size="0.006"/>
              <site name="end_effector" pos="0 0 0.068000000000000005" quat="1 0 0 0" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
