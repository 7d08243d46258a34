<!--
  s2g-bench tabletop scene: the g1_s2g humanoid (included below) standing at a table.

  World frame: the robot's pelvis is above the origin facing +x. The table top is at
  z = 0.74 m and spans x in [0.15, 0.75], y in [-0.5, 0.5]; the grasping workspace on it is
  x in [0.28, 0.48], y in [-0.20, 0.20] (s2g_bench/sim/humanoid.py holds these numbers).
  Objects are added by the env through MjSpec (contype=1, conaffinity=3).

  Contact: elliptic friction cones with impratio 10 keep squeezed objects from creeping in the
  grasp; implicitfast integration keeps the stiff position actuators stable at 2 ms.
-->
<mujoco model="s2g_tabletop">
  <compiler angle="radian" autolimits="true"/>
  <include file="../humanoid/g1_s2g.xml"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <statistic center="0.25 0 0.9" extent="1.2"/>

  <visual>
    <global offwidth="640" offheight="640" azimuth="150" elevation="-25"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.35 0.35 0.35" specular="0.05 0.05 0.05"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.42 0.44 0.47" rgb2="0.36 0.38 0.41"
      width="256" height="256"/>
    <material name="floor" texture="floor_tex" texrepeat="8 8" texuniform="true" reflectance="0"/>
    <material name="table_top" rgba="0.66 0.55 0.42 1" specular="0.1"/>
    <material name="table_leg" rgba="0.30 0.27 0.24 1"/>
  </asset>

  <worldbody>
    <light name="key_light" directional="true" pos="0.4 -0.4 3" dir="-0.1 0.15 -1"
      diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.05" material="floor" contype="1" conaffinity="3"
      group="0"/>

    <body name="table" pos="0.45 0 0">
      <geom name="table_top" type="box" pos="0 0 0.72" size="0.30 0.50 0.02" material="table_top"
        contype="1" conaffinity="3" friction="1.0 0.005 0.0001" group="0"/>
      <geom name="table_leg_fl" type="box" pos="0.26 0.46 0.35" size="0.025 0.025 0.35"
        material="table_leg" contype="0" conaffinity="0" group="1"/>
      <geom name="table_leg_fr" type="box" pos="0.26 -0.46 0.35" size="0.025 0.025 0.35"
        material="table_leg" contype="0" conaffinity="0" group="1"/>
      <geom name="table_leg_bl" type="box" pos="-0.26 0.46 0.35" size="0.025 0.025 0.35"
        material="table_leg" contype="0" conaffinity="0" group="1"/>
      <geom name="table_leg_br" type="box" pos="-0.26 -0.46 0.35" size="0.025 0.025 0.35"
        material="table_leg" contype="0" conaffinity="0" group="1"/>
    </body>

    <camera name="overview" pos="1.3 -0.85 1.75" xyaxes="0.6292 0.7772 0 -0.4309 0.3489 0.8322"
      fovy="50"/>
  </worldbody>
</mujoco>
