<mujoco model="menagerie_style">
  <!-- A small hand in the MuJoCo Menagerie's style, written for the MJCF importer's tests:
       nested default classes, childclass, a visual-only class, degrees and euler angles, two
       joints in one body, a joint off its body's origin, a slide joint, a joint equality and
       position actuators taking their values from a class. -->
  <compiler angle="degree" eulerseq="xyz" autolimits="true"/>
  <default>
    <default class="hand">
      <joint axis="0 1 0" range="0 90" damping="0.1"/>
      <geom type="capsule" size="0.01" contype="1" conaffinity="1"/>
      <position kp="2" ctrlrange="0 1.5" forcerange="-0.5 0.5"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" type="mesh"/>
      </default>
      <default class="swing">
        <joint axis="0 0 1" range="-20 20"/>
      </default>
    </default>
  </default>
  <asset>
    <mesh name="palm_mesh" file="palm.stl"/>
  </asset>
  <worldbody>
    <light pos="0 0 1"/>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="palm" childclass="hand">
      <inertial pos="0 0 0.02" mass="0.2" diaginertia="1e-4 1e-4 1e-4"/>
      <geom class="visual" mesh="palm_mesh"/>
      <geom type="box" size="0.04 0.01 0.05" pos="0 0 0.02"/>
      <body name="finger_base" pos="0 0 0.05" euler="0 0 30">
        <inertial pos="0 0 0.02" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
        <joint name="finger_swing" class="swing"/>
        <joint name="finger_flex"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="finger_distal" pos="0 0 0.04">
          <inertial pos="0 0 0.015" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>
          <joint name="finger_dip" pos="0 0 0.01"/>
          <geom type="sphere" size="0.009" pos="0 0 0.03"/>
          <geom type="cylinder" size="0.008 0.01" pos="0 0 0.015"/>
          <body name="finger_tip" pos="0 0 0.03"/>
        </body>
      </body>
      <body name="thumb_base" pos="0.03 0 0" quat="0.7071067811865476 0 0.7071067811865476 0">
        <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
        <joint name="thumb_slide" type="slide" axis="1 0 0" range="0 0.01"/>
        <geom size="0.012 0.02"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="finger_dip" joint2="finger_flex" polycoef="0 0.5 0 0 0"/>
  </equality>
  <actuator>
    <position name="flex" joint="finger_flex" class="hand"/>
    <position name="swing" joint="finger_swing" gear="2" ctrlrange="-0.6 0.6" class="hand"/>
  </actuator>
</mujoco>
