<!-- warpevo HalfCheetah: pybullet's HalfCheetahBulletEnv rebuilt in MuJoCo (docs/protocol.md, "More robots").
     Capsules of radius 0.046 placed by pybullet's positions and axis angles, density 1000 (21.18 kg in total;
     pybullet's total-mass override and joint springs are not applied, as for the Hopper and the Ant), joint
     damping 0, ground friction 0.8, torque = gear · clip(action, -1, 1) with pybullet's power 0.90 times its
     coefficients (120, 90, 60 back; 140, 60, 30 front), 4 substeps of 0.004125 s. Angles in radians. -->
<mujoco model="half_cheetah">
  <compiler angle="radian" inertiafromgeom="true"/>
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
    <geom type="capsule" size="0.046" density="1000" friction="0.8 0.1 0.1" contype="1" conaffinity="0" condim="3" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 0" contype="0" conaffinity="1" material="grid"/>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
    <body name="torso" pos="0 0 0.7">
      <joint name="rootx" type="slide" axis="1 0 0" limited="false"/>
      <joint name="rootz" type="slide" axis="0 0 1" limited="false"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false"/>
      <geom name="torso_geom" fromto="-0.5 0 0 0.5 0 0"/>
      <geom name="head_geom" pos="0.6 0 0.1" axisangle="0 1 0 0.87" size="0.046 0.15"/>
      <body name="bthigh" pos="-0.5 0 0">
        <joint name="bthigh" type="hinge" axis="0 1 0" range="-0.52 1.05"/>
        <geom name="bthigh_geom" pos="0.1 0 -0.13" axisangle="0 1 0 -3.8" size="0.046 0.145"/>
        <body name="bshin" pos="0.16 0 -0.25">
          <joint name="bshin" type="hinge" axis="0 1 0" range="-0.785 0.785"/>
          <geom name="bshin_geom" pos="-0.14 0 -0.07" axisangle="0 1 0 -2.03" size="0.046 0.15" rgba="0.9 0.6 0.6 1"/>
          <body name="bfoot" pos="-0.28 0 -0.14">
            <joint name="bfoot" type="hinge" axis="0 1 0" range="-0.4 0.785"/>
            <geom name="bfoot_geom" pos="0.03 0 -0.097" axisangle="0 1 0 -0.27" size="0.046 0.094" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
      <body name="fthigh" pos="0.5 0 0">
        <joint name="fthigh" type="hinge" axis="0 1 0" range="-1.5 0.8"/>
        <geom name="fthigh_geom" pos="-0.07 0 -0.12" axisangle="0 1 0 0.52" size="0.046 0.133"/>
        <body name="fshin" pos="-0.14 0 -0.24">
          <joint name="fshin" type="hinge" axis="0 1 0" range="-1.2 1.1"/>
          <geom name="fshin_geom" pos="0.065 0 -0.09" axisangle="0 1 0 -0.6" size="0.046 0.106" rgba="0.9 0.6 0.6 1"/>
          <body name="ffoot" pos="0.13 0 -0.18">
            <joint name="ffoot" type="hinge" axis="0 1 0" range="-3.1 -0.3"/>
            <geom name="ffoot_geom" pos="0.045 0 -0.07" axisangle="0 1 0 -0.6" size="0.046 0.07" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="bthigh" joint="bthigh" gear="108"/>
    <motor name="bshin" joint="bshin" gear="81"/>
    <motor name="bfoot" joint="bfoot" gear="54"/>
    <motor name="fthigh" joint="fthigh" gear="126"/>
    <motor name="fshin" joint="fshin" gear="54"/>
    <motor name="ffoot" joint="ffoot" gear="27"/>
  </actuator>
</mujoco>
