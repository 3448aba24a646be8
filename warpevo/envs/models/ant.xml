<!-- warpevo Ant: pybullet's AntBulletEnv rebuilt in MuJoCo (docs/protocol.md, "Physics").
     Torso sphere r 0.25 (65.45 kg) and capsules r 0.08, density 1000 (182.2 kg in total), joint damping 0,
     ground friction 0.8, torque = 250 N·m · clip(action, -1, 1) (pybullet power 2.5 · 100),
     4 substeps of 0.004125 s. Legs: front-left, front-right, back-left, back-right. -->
<mujoco model="ant">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option timestep="0.004125" gravity="0 0 -9.8"/>
  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.15 0.2" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.1"/>
  </asset>
  <default>
    <joint damping="0" armature="0" limited="true"/>
    <geom type="capsule" density="1000" friction="0.8 0.1 0.1" contype="1" conaffinity="0" condim="3" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="250"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 0" contype="0" conaffinity="1" material="grid"/>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
    <body name="torso" pos="0 0 0.75">
      <freejoint name="root"/>
      <geom name="torso_geom" type="sphere" size="0.25"/>
      <geom name="front_left_aux_geom" fromto="0 0 0 0.2 0.2 0" size="0.08"/>
      <body name="front_left_hip" pos="0.2 0.2 0">
        <joint name="hip_1" type="hinge" axis="0 0 1" range="-40 40"/>
        <geom name="front_left_leg_geom" fromto="0 0 0 0.2 0.2 0" size="0.08"/>
        <body name="front_left_foot" pos="0.2 0.2 0">
          <joint name="ankle_1" type="hinge" axis="-1 1 0" range="30 100"/>
          <geom name="front_left_foot_geom" fromto="0 0 0 0.4 0.4 0" size="0.08"/>
        </body>
      </body>
      <geom name="front_right_aux_geom" fromto="0 0 0 -0.2 0.2 0" size="0.08"/>
      <body name="front_right_hip" pos="-0.2 0.2 0">
        <joint name="hip_2" type="hinge" axis="0 0 1" range="-40 40"/>
        <geom name="front_right_leg_geom" fromto="0 0 0 -0.2 0.2 0" size="0.08"/>
        <body name="front_right_foot" pos="-0.2 0.2 0">
          <joint name="ankle_2" type="hinge" axis="1 1 0" range="-100 -30"/>
          <geom name="front_right_foot_geom" fromto="0 0 0 -0.4 0.4 0" size="0.08"/>
        </body>
      </body>
      <geom name="back_left_aux_geom" fromto="0 0 0 -0.2 -0.2 0" size="0.08"/>
      <body name="back_left_hip" pos="-0.2 -0.2 0">
        <joint name="hip_3" type="hinge" axis="0 0 1" range="-40 40"/>
        <geom name="back_left_leg_geom" fromto="0 0 0 -0.2 -0.2 0" size="0.08"/>
        <body name="back_left_foot" pos="-0.2 -0.2 0">
          <joint name="ankle_3" type="hinge" axis="-1 1 0" range="-100 -30"/>
          <geom name="back_left_foot_geom" fromto="0 0 0 -0.4 -0.4 0" size="0.08"/>
        </body>
      </body>
      <geom name="back_right_aux_geom" fromto="0 0 0 0.2 -0.2 0" size="0.08"/>
      <body name="back_right_hip" pos="0.2 -0.2 0">
        <joint name="hip_4" type="hinge" axis="0 0 1" range="-40 40"/>
        <geom name="back_right_leg_geom" fromto="0 0 0 0.2 -0.2 0" size="0.08"/>
        <body name="back_right_foot" pos="0.2 -0.2 0">
          <joint name="ankle_4" type="hinge" axis="1 1 0" range="30 100"/>
          <geom name="back_right_foot_geom" fromto="0 0 0 0.4 -0.4 0" size="0.08"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="hip_1" joint="hip_1"/>
    <motor name="ankle_1" joint="ankle_1"/>
    <motor name="hip_2" joint="hip_2"/>
    <motor name="ankle_2" joint="ankle_2"/>
    <motor name="hip_3" joint="hip_3"/>
    <motor name="ankle_3" joint="ankle_3"/>
    <motor name="hip_4" joint="hip_4"/>
    <motor name="ankle_4" joint="ankle_4"/>
  </actuator>
</mujoco>
