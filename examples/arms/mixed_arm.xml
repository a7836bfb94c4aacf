<!-- A 6-joint MJCF test arm: a slide joint, hinges with a reference angle and an anchor away
     from the body origin, two joints in one body, euler and axisangle orientations, default
     classes, a site as the tool, and a finger branch off the chain. -->
<mujoco model="mixed_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 -9.81"/>
  <default>
    <geom type="capsule" size="0.02" density="500"/>
    <joint damping="0.1"/>
    <default class="pitch"><joint type="hinge" axis="0 1 0" range="-1.8 1.8"/></default>
  </default>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="column" pos="0 0 0.05">
      <joint name="lift" type="slide" axis="0 0 1" range="0 0.3"/>
      <geom fromto="0 0 0 0 0 0.1"/>
      <body name="base" pos="0 0 0.1" euler="0 0 0.4">
        <joint name="yaw" type="hinge" axis="0 0 1" range="-2.5 2.5"/>
        <geom fromto="0 0 0 0 0 0.08"/>
        <body name="upper" pos="0 0 0.08">
          <joint name="shoulder" class="pitch" ref="0.3"/>
          <geom fromto="0 0 0 0.25 0 0"/>
          <body name="fore" pos="0.25 0 0" axisangle="1 0 0 0.2">
            <joint name="elbow" class="pitch" pos="0.01 0 0"/>
            <geom fromto="0 0 0 0.2 0 0"/>
            <body name="wrist" pos="0.2 0 0">
              <joint name="wrist_pitch" class="pitch"/>
              <joint name="wrist_roll" type="hinge" axis="1 0 0" range="-3 3" pos="0.005 0 0"/>
              <geom fromto="0 0 0 0.06 0 0"/>
              <site name="tool" pos="0.09 0 0.01" euler="0 1.5707963267948966 0"/>
              <body name="finger" pos="0.06 0.02 0">
                <joint name="finger" type="slide" axis="0 1 0" range="0 0.03"/>
                <geom fromto="0 0 0 0.03 0 0" size="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position joint="finger" kp="10"/>
  </actuator>
</mujoco>
