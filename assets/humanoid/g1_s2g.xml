<!--
  g1_s2g: a Unitree-G1-style humanoid for s2g-bench, written for this project.

  Kinematics (joint origins, axes, limits), link masses and inertias follow the published G1
  29-DoF (rev 1.0) description; the geometry is simple capsules and boxes drawn here. The legs
  keep the G1 link frames but have no joints: the pelvis is welded to the world on a stand, so
  the benchmark isolates grasping. Each wrist carries a parallel-jaw gripper designed for the
  benchmark (see README.md beside this file for every number and where it comes from).

  Frames: the robot faces +x, +y is its left, +z is up; the pelvis sits at z = 0.793 m.
-->
<mujoco model="g1_s2g">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <global offwidth="640" offheight="640"/>
  </visual>

  <default>
    <default class="g1">
      <joint damping="0.5" armature="0.01"/>
      <position dampratio="1" inheritrange="1"/>
      <site group="4" size="0.01" rgba="1 0.2 0.2 1"/>
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0" density="0" material="g1_dark"/>
        <default class="visual_silver">
          <geom material="g1_silver"/>
        </default>
      </default>
      <default class="collision">
        <geom group="3" contype="2" conaffinity="1" density="0" condim="3" friction="1 0.005 0.0001"
          rgba="0.4 0.6 0.8 0.4"/>
        <default class="pad">
          <geom type="box" size="0.01 0.002 0.02" condim="4" friction="1.5 0.02 0.002"
            solref="0.01 1" solimp="0.95 0.99 0.001" priority="1" rgba="0.9 0.3 0.2 0.5"/>
        </default>
      </default>
      <!-- Arm joint classes: armature from the G1 motor data, gains sized for 25 N m motors. -->
      <default class="shoulder">
        <joint armature="0.0101" damping="0.5"/>
        <position kp="150" forcerange="-25 25"/>
      </default>
      <default class="elbow">
        <joint armature="0.0101" damping="0.5"/>
        <position kp="120" forcerange="-25 25"/>
      </default>
      <default class="wrist_roll">
        <joint armature="0.00361" damping="0.2"/>
        <position kp="60" forcerange="-25 25"/>
      </default>
      <default class="wrist">
        <joint armature="0.00425" damping="0.2"/>
        <position kp="40" forcerange="-5 5"/>
      </default>
      <default class="waist_yaw">
        <joint armature="0.0101" damping="2"/>
        <position kp="800" forcerange="-88 88"/>
      </default>
      <default class="waist">
        <joint armature="0.0203" damping="2"/>
        <position kp="800" forcerange="-50 50"/>
      </default>
      <default class="finger">
        <joint type="slide" range="0 0.045" armature="0.002" damping="2"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="g1_dark" rgba="0.16 0.16 0.18 1" specular="0.3" shininess="0.4"/>
    <material name="g1_silver" rgba="0.72 0.73 0.76 1" specular="0.6" shininess="0.7"/>
    <material name="g1_rubber" rgba="0.05 0.05 0.05 1" specular="0.1"/>
    <material name="g1_lens" rgba="0.02 0.02 0.05 1" specular="0.9" shininess="0.9"/>
  </asset>

  <worldbody>
    <!-- Stand: a post behind the robot holding the pelvis (visual only). -->
    <geom name="stand_base" class="visual" type="cylinder" size="0.16 0.01" pos="-0.22 0 0.01"/>
    <geom name="stand_post" class="visual" type="capsule" fromto="-0.22 0 0.02 -0.22 0 0.72"
      size="0.025"/>
    <geom name="stand_clamp" class="visual" type="capsule" fromto="-0.22 0 0.72 -0.07 0 0.72"
      size="0.02"/>

    <body name="pelvis" pos="0 0 0.793" childclass="g1">
      <inertial pos="0 0 -0.07605" mass="3.813" diaginertia="0.010549 0.0093089 0.0079184"/>
      <geom class="visual" type="capsule" fromto="0 -0.07 -0.07 0 0.07 -0.07" size="0.07"/>
      <geom class="visual_silver" type="cylinder" pos="0 0 -0.005" size="0.07 0.02"/>
      <geom class="collision" type="capsule" fromto="0 -0.07 -0.07 0 0.07 -0.07" size="0.07"/>

      <!-- Left leg (no joints: welded in the standing posture). -->
      <body name="left_hip_pitch_link" pos="0 0.064452 -0.1027">
        <inertial pos="0.002741 0.047791 -0.02606" quat="0.954862 0.293964 0.0302556 0.030122"
          mass="1.35" diaginertia="0.00181517 0.00153422 0.00116212"/>
        <geom class="visual_silver" type="cylinder" fromto="0 0.0 0 0 0.05 0" size="0.045"/>
        <body name="left_hip_roll_link" pos="0 0.052 -0.030465" quat="0.996179 0 -0.0873386 0">
          <inertial pos="0.029812 -0.001045 -0.087934" quat="0.977808 -1.97119e-05 0.205576 -0.0403793"
            mass="1.52" diaginertia="0.00254986 0.00241169 0.00148755"/>
          <geom class="visual" type="capsule" fromto="0.02 0 -0.02 0.025 0 -0.1" size="0.05"/>
          <body name="left_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 -0.010981 -0.15078" quat="0.600598 0.15832 0.223482 0.751181"
              mass="1.702" diaginertia="0.00776166 0.00717575 0.00160139"/>
            <geom class="visual" type="capsule" fromto="-0.01 0 -0.02 -0.07 0.002 -0.16" size="0.055"/>
            <geom class="collision" type="capsule" fromto="-0.01 0 -0.02 -0.07 0.002 -0.16"
              size="0.055"/>
            <body name="left_knee_link" pos="-0.078273 0.0021489 -0.17734" quat="0.996179 0 0.0873386 0">
              <inertial pos="0.005457 0.003964 -0.12074" quat="0.923418 -0.0327699 0.0158246 0.382067"
                mass="1.932" diaginertia="0.0113804 0.0112778 0.00146458"/>
              <geom class="visual_silver" type="cylinder" fromto="0 -0.04 0 0 0.04 0" size="0.045"/>
              <geom class="visual" type="capsule" fromto="0.005 0 -0.03 0.005 0 -0.27" size="0.042"/>
              <geom class="collision" type="capsule" fromto="0.005 0 -0.03 0.005 0 -0.27"
                size="0.042"/>
              <body name="left_ankle_pitch_link" pos="0 -9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" quat="0.603053 0.369225 0.369225 0.603053"
                  mass="0.074" diaginertia="1.89e-05 1.40805e-05 6.9195e-06"/>
                <geom class="visual_silver" type="cylinder" fromto="0 -0.025 0 0 0.025 0" size="0.022"/>
                <body name="left_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.026505 0 -0.016425" quat="-0.000481092 0.728482 -0.000618967 0.685065"
                    mass="0.608" diaginertia="0.00167218 0.0016161 0.000217621"/>
                  <geom class="visual" type="box" pos="0.035 0 -0.0195" size="0.1 0.04 0.0165"
                    material="g1_rubber"/>
                  <geom class="collision" type="box" pos="0.035 0 -0.0195" size="0.1 0.04 0.0165"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Right leg (mirror of the left). -->
      <body name="right_hip_pitch_link" pos="0 -0.064452 -0.1027">
        <inertial pos="0.002741 -0.047791 -0.02606" quat="0.954862 -0.293964 0.0302556 -0.030122"
          mass="1.35" diaginertia="0.00181517 0.00153422 0.00116212"/>
        <geom class="visual_silver" type="cylinder" fromto="0 0.0 0 0 -0.05 0" size="0.045"/>
        <body name="right_hip_roll_link" pos="0 -0.052 -0.030465" quat="0.996179 0 -0.0873386 0">
          <inertial pos="0.029812 0.001045 -0.087934" quat="0.977808 1.97119e-05 0.205576 0.0403793"
            mass="1.52" diaginertia="0.00254986 0.00241169 0.00148755"/>
          <geom class="visual" type="capsule" fromto="0.02 0 -0.02 0.025 0 -0.1" size="0.05"/>
          <body name="right_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 0.010981 -0.15078" quat="0.751181 0.223482 0.15832 0.600598"
              mass="1.702" diaginertia="0.00776166 0.00717575 0.00160139"/>
            <geom class="visual" type="capsule" fromto="-0.01 0 -0.02 -0.07 -0.002 -0.16" size="0.055"/>
            <geom class="collision" type="capsule" fromto="-0.01 0 -0.02 -0.07 -0.002 -0.16"
              size="0.055"/>
            <body name="right_knee_link" pos="-0.078273 -0.0021489 -0.17734" quat="0.996179 0 0.0873386 0">
              <inertial pos="0.005457 -0.003964 -0.12074" quat="0.923439 0.0345276 0.0116333 -0.382012"
                mass="1.932" diaginertia="0.011374 0.0112843 0.00146452"/>
              <geom class="visual_silver" type="cylinder" fromto="0 -0.04 0 0 0.04 0" size="0.045"/>
              <geom class="visual" type="capsule" fromto="0.005 0 -0.03 0.005 0 -0.27" size="0.042"/>
              <geom class="collision" type="capsule" fromto="0.005 0 -0.03 0.005 0 -0.27"
                size="0.042"/>
              <body name="right_ankle_pitch_link" pos="0 9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" quat="0.603053 0.369225 0.369225 0.603053"
                  mass="0.074" diaginertia="1.89e-05 1.40805e-05 6.9195e-06"/>
                <geom class="visual_silver" type="cylinder" fromto="0 -0.025 0 0 0.025 0" size="0.022"/>
                <body name="right_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.026505 0 -0.016425" quat="0.000481092 0.728482 0.000618967 0.685065"
                    mass="0.608" diaginertia="0.00167218 0.0016161 0.000217621"/>
                  <geom class="visual" type="box" pos="0.035 0 -0.0195" size="0.1 0.04 0.0165"
                    material="g1_rubber"/>
                  <geom class="collision" type="box" pos="0.035 0 -0.0195" size="0.1 0.04 0.0165"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Waist and upper body. -->
      <body name="waist_yaw_link" gravcomp="1">
        <inertial pos="0.003494 0.000233 0.018034" quat="0.289697 0.591001 -0.337795 0.672821"
          mass="0.214" diaginertia="0.000163531 0.000107714 0.000102205"/>
        <joint name="waist_yaw_joint" class="waist_yaw" axis="0 0 1" range="-2.618 2.618"/>
        <geom class="visual_silver" type="cylinder" pos="0 0 0.025" size="0.06 0.012"/>
        <body name="waist_roll_link" pos="-0.0039635 0 0.044" gravcomp="1">
          <inertial pos="0 2.3e-05 0" quat="0.5 0.5 -0.5 0.5" mass="0.086"
            diaginertia="8.245e-06 7.079e-06 6.339e-06"/>
          <joint name="waist_roll_joint" class="waist" axis="1 0 0" range="-0.52 0.52"/>
          <geom class="visual_silver" type="cylinder" fromto="-0.03 0 0 0.03 0 0" size="0.025"/>
          <body name="torso_link" gravcomp="1">
            <inertial pos="0.00203158 0.000339683 0.184568" quat="0.999803 -6.03319e-05 0.0198256 0.00131986"
              mass="7.818" diaginertia="0.121847 0.109825 0.0273735"/>
            <joint name="waist_pitch_joint" class="waist" axis="0 1 0" range="-0.52 0.52"/>
            <geom name="torso_visual" class="visual" type="box" pos="0 0 0.17" size="0.075 0.095 0.12"/>
            <geom class="visual" type="capsule" fromto="0 -0.06 0.05 0 0.06 0.05" size="0.055"/>
            <geom class="visual_silver" type="box" pos="0.076 0 0.2" size="0.002 0.05 0.06"/>
            <geom class="visual" type="cylinder" fromto="0 0 0.29 0 0 0.33" size="0.035"/>
            <geom name="head" class="visual" type="ellipsoid" pos="-0.012 0 0.405" size="0.06 0.065 0.075"/>
            <geom class="collision" type="box" pos="0 0 0.17" size="0.075 0.095 0.12"/>
            <geom class="collision" type="sphere" pos="-0.012 0 0.405" size="0.065"/>
            <!-- Head RGB-D camera: RealSense D435 mount of the G1 head, pitched down. The camera
                 looks along the mount's +x (MuJoCo cameras look along their -z). -->
            <body name="d435_link" pos="0.0576235 0 0.41987" euler="0 0.91 0">
              <geom class="visual" type="box" pos="-0.0125 0 0" size="0.0125 0.045 0.0125"
                material="g1_dark"/>
              <geom class="visual" type="cylinder" fromto="-0.001 -0.02 0 0.0005 -0.02 0" size="0.007"
                material="g1_lens"/>
              <geom class="visual" type="cylinder" fromto="-0.001 0.03 0 0.0005 0.03 0" size="0.007"
                material="g1_lens"/>
              <camera name="head_rgbd" pos="0.003 0 0" xyaxes="0 -1 0 0 0 1" fovy="58"/>
            </body>

            <!-- Left arm. -->
            <body name="left_shoulder_pitch_link" pos="0.0039563 0.10022 0.24778" euler="0.27931 0 0"
              gravcomp="1">
              <inertial pos="0 0.035892 -0.011628" quat="0.654152 0.0130458 -0.326267 0.68225"
                mass="0.718" diaginertia="0.000465864 0.000432842 0.000406394"/>
              <joint name="left_shoulder_pitch_joint" class="shoulder" axis="0 1 0" range="-3.0892 2.6704"/>
              <geom class="visual_silver" type="cylinder" fromto="0 0.0 0 0 0.045 -0.01" size="0.036"/>
              <body name="left_shoulder_roll_link" pos="0 0.038 -0.013831" euler="-0.27925 0 0"
                gravcomp="1">
                <inertial pos="-0.000227 0.00727 -0.063243" quat="0.701256 -0.0196223 -0.00710317 0.712604"
                  mass="0.643" diaginertia="0.000691311 0.000618011 0.000388977"/>
                <joint name="left_shoulder_roll_joint" class="shoulder" axis="1 0 0" range="-1.5882 2.2515"/>
                <geom class="visual" type="capsule" fromto="0 0.006 -0.02 0 0.006 -0.09" size="0.036"/>
                <geom class="collision" type="capsule" fromto="0 0.006 -0.02 0 0.006 -0.09" size="0.036"/>
                <body name="left_shoulder_yaw_link" pos="0 0.00624 -0.1032" gravcomp="1">
                  <inertial pos="0.010773 -0.002949 -0.072009" quat="0.716879 -0.0964829 -0.0679942 0.687134"
                    mass="0.734" diaginertia="0.00106187 0.00103217 0.000400661"/>
                  <joint name="left_shoulder_yaw_joint" class="shoulder" axis="0 0 1" range="-2.618 2.618"/>
                  <geom class="visual" type="capsule" fromto="0 0 -0.01 0.012 0 -0.065" size="0.033"/>
                  <geom class="collision" type="capsule" fromto="0 0 -0.01 0.012 0 -0.065" size="0.033"/>
                  <body name="left_elbow_link" pos="0.015783 0 -0.080518" gravcomp="1">
                    <inertial pos="0.064956 0.004454 -0.010062" quat="0.541765 0.636132 0.388821 0.388129"
                      mass="0.6" diaginertia="0.000443035 0.000421612 0.000259353"/>
                    <joint name="left_elbow_joint" class="elbow" axis="0 1 0" range="-1.0472 2.0944"/>
                    <geom class="visual_silver" type="cylinder" fromto="0 -0.032 0 0 0.032 0" size="0.032"/>
                    <geom class="visual" type="capsule" fromto="0.01 0.001 -0.003 0.085 0.002 -0.01"
                      size="0.03"/>
                    <geom class="collision" type="capsule" fromto="0 0.001 -0.002 0.085 0.002 -0.01"
                      size="0.032"/>
                    <body name="left_wrist_roll_link" pos="0.1 0.00188791 -0.01" gravcomp="1">
                      <inertial pos="0.0171394 0.000537591 4.8864e-07" quat="0.575338 0.411667 -0.574906 0.411094"
                        mass="0.085445" diaginertia="5.48211e-05 4.96646e-05 3.57798e-05"/>
                      <joint name="left_wrist_roll_joint" class="wrist_roll" axis="1 0 0"
                        range="-1.97222 1.97222"/>
                      <geom class="visual_silver" type="cylinder" fromto="-0.012 0 0 0.03 0 0" size="0.028"/>
                      <body name="left_wrist_pitch_link" pos="0.038 0 0" gravcomp="1">
                        <inertial pos="0.0229999 -0.00111685 -0.00111658" quat="0.249998 0.661363 0.293036 0.643608"
                          mass="0.48405" diaginertia="0.000430353 0.000429873 0.000164648"/>
                        <joint name="left_wrist_pitch_joint" class="wrist" axis="0 1 0"
                          range="-1.61443 1.61443"/>
                        <geom class="visual" type="capsule" fromto="0 0 0 0.04 0 0" size="0.028"/>
                        <geom class="collision" type="capsule" fromto="-0.005 0 0 0.04 0 0" size="0.03"/>
                        <body name="left_wrist_yaw_link" pos="0.046 0 0" gravcomp="1">
                          <inertial pos="0.02 0 0" mass="0.15" diaginertia="6e-05 6e-05 5e-05"/>
                          <joint name="left_wrist_yaw_joint" class="wrist" axis="0 0 1"
                            range="-1.61443 1.61443"/>
                          <geom class="visual_silver" type="cylinder" fromto="0 0 0 0.0415 0 0" size="0.026"/>
                          <!-- Parallel-jaw hand: z = approach (toward the fingertips), y = closing. -->
                          <body name="left_hand" pos="0.0415 0.003 0" euler="0 1.5707963 0" gravcomp="1">
                            <inertial pos="0 0 0.015" mass="0.3" diaginertia="4.07e-04 7.1e-05 4.33e-04"/>
                            <geom class="visual" type="box" pos="0 0 0.015" size="0.022 0.062 0.015"/>
                            <geom class="collision" type="box" pos="0 0 0.015" size="0.022 0.062 0.015"/>
                            <site name="left_grasp_site" pos="0 0 0.06"/>
                            <body name="left_finger_a" pos="0 0 0.03" gravcomp="1">
                              <inertial pos="0 0.009 0.025" mass="0.04" diaginertia="9.0e-06 9.9e-06 2.3e-06"/>
                              <joint name="left_finger_a_joint" class="finger" axis="0 1 0"/>
                              <geom class="visual_silver" type="box" pos="0 0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom class="visual" type="box" pos="0 0.002 0.03" size="0.01 0.002 0.02"
                                material="g1_rubber"/>
                              <geom class="collision" type="box" pos="0 0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom name="left_pad_a" class="pad" pos="0 0.002 0.03"/>
                            </body>
                            <body name="left_finger_b" pos="0 0 0.03" gravcomp="1">
                              <inertial pos="0 -0.009 0.025" mass="0.04" diaginertia="9.0e-06 9.9e-06 2.3e-06"/>
                              <joint name="left_finger_b_joint" class="finger" axis="0 -1 0"/>
                              <geom class="visual_silver" type="box" pos="0 -0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom class="visual" type="box" pos="0 -0.002 0.03" size="0.01 0.002 0.02"
                                material="g1_rubber"/>
                              <geom class="collision" type="box" pos="0 -0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom name="left_pad_b" class="pad" pos="0 -0.002 0.03"/>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>

            <!-- Right arm (mirror of the left). -->
            <body name="right_shoulder_pitch_link" pos="0.0039563 -0.10021 0.24778" euler="-0.27931 0 0"
              gravcomp="1">
              <inertial pos="0 -0.035892 -0.011628" quat="0.68225 -0.326267 0.0130458 0.654152"
                mass="0.718" diaginertia="0.000465864 0.000432842 0.000406394"/>
              <joint name="right_shoulder_pitch_joint" class="shoulder" axis="0 1 0" range="-3.0892 2.6704"/>
              <geom class="visual_silver" type="cylinder" fromto="0 0.0 0 0 -0.045 -0.01" size="0.036"/>
              <body name="right_shoulder_roll_link" pos="0 -0.038 -0.013831" euler="0.27925 0 0"
                gravcomp="1">
                <inertial pos="-0.000227 -0.00727 -0.063243" quat="0.712604 -0.00710317 -0.0196223 0.701256"
                  mass="0.643" diaginertia="0.000691311 0.000618011 0.000388977"/>
                <joint name="right_shoulder_roll_joint" class="shoulder" axis="1 0 0" range="-2.2515 1.5882"/>
                <geom class="visual" type="capsule" fromto="0 -0.006 -0.02 0 -0.006 -0.09" size="0.036"/>
                <geom class="collision" type="capsule" fromto="0 -0.006 -0.02 0 -0.006 -0.09" size="0.036"/>
                <body name="right_shoulder_yaw_link" pos="0 -0.00624 -0.1032" gravcomp="1">
                  <inertial pos="0.010773 0.002949 -0.072009" quat="0.687134 -0.0679942 -0.0964829 0.716879"
                    mass="0.734" diaginertia="0.00106187 0.00103217 0.000400661"/>
                  <joint name="right_shoulder_yaw_joint" class="shoulder" axis="0 0 1" range="-2.618 2.618"/>
                  <geom class="visual" type="capsule" fromto="0 0 -0.01 0.012 0 -0.065" size="0.033"/>
                  <geom class="collision" type="capsule" fromto="0 0 -0.01 0.012 0 -0.065" size="0.033"/>
                  <body name="right_elbow_link" pos="0.015783 0 -0.080518" gravcomp="1">
                    <inertial pos="0.064956 -0.004454 -0.010062" quat="0.388129 0.388821 0.636132 0.541765"
                      mass="0.6" diaginertia="0.000443035 0.000421612 0.000259353"/>
                    <joint name="right_elbow_joint" class="elbow" axis="0 1 0" range="-1.0472 2.0944"/>
                    <geom class="visual_silver" type="cylinder" fromto="0 -0.032 0 0 0.032 0" size="0.032"/>
                    <geom class="visual" type="capsule" fromto="0.01 -0.001 -0.003 0.085 -0.002 -0.01"
                      size="0.03"/>
                    <geom class="collision" type="capsule" fromto="0 -0.001 -0.002 0.085 -0.002 -0.01"
                      size="0.032"/>
                    <body name="right_wrist_roll_link" pos="0.1 -0.00188791 -0.01" gravcomp="1">
                      <inertial pos="0.0171394 -0.000537591 4.8864e-07" quat="0.411667 0.575338 -0.411094 0.574906"
                        mass="0.085445" diaginertia="5.48211e-05 4.96646e-05 3.57798e-05"/>
                      <joint name="right_wrist_roll_joint" class="wrist_roll" axis="1 0 0"
                        range="-1.97222 1.97222"/>
                      <geom class="visual_silver" type="cylinder" fromto="-0.012 0 0 0.03 0 0" size="0.028"/>
                      <body name="right_wrist_pitch_link" pos="0.038 0 0" gravcomp="1">
                        <inertial pos="0.0229999 0.00111685 -0.00111658" quat="0.643608 0.293036 0.661363 0.249998"
                          mass="0.48405" diaginertia="0.000430353 0.000429873 0.000164648"/>
                        <joint name="right_wrist_pitch_joint" class="wrist" axis="0 1 0"
                          range="-1.61443 1.61443"/>
                        <geom class="visual" type="capsule" fromto="0 0 0 0.04 0 0" size="0.028"/>
                        <geom class="collision" type="capsule" fromto="-0.005 0 0 0.04 0 0" size="0.03"/>
                        <body name="right_wrist_yaw_link" pos="0.046 0 0" gravcomp="1">
                          <inertial pos="0.02 0 0" mass="0.15" diaginertia="6e-05 6e-05 5e-05"/>
                          <joint name="right_wrist_yaw_joint" class="wrist" axis="0 0 1"
                            range="-1.61443 1.61443"/>
                          <geom class="visual_silver" type="cylinder" fromto="0 0 0 0.0415 0 0" size="0.026"/>
                          <body name="right_hand" pos="0.0415 -0.003 0" euler="0 1.5707963 0" gravcomp="1">
                            <inertial pos="0 0 0.015" mass="0.3" diaginertia="4.07e-04 7.1e-05 4.33e-04"/>
                            <geom class="visual" type="box" pos="0 0 0.015" size="0.022 0.062 0.015"/>
                            <geom class="collision" type="box" pos="0 0 0.015" size="0.022 0.062 0.015"/>
                            <site name="right_grasp_site" pos="0 0 0.06"/>
                            <body name="right_finger_a" pos="0 0 0.03" gravcomp="1">
                              <inertial pos="0 0.009 0.025" mass="0.04" diaginertia="9.0e-06 9.9e-06 2.3e-06"/>
                              <joint name="right_finger_a_joint" class="finger" axis="0 1 0"/>
                              <geom class="visual_silver" type="box" pos="0 0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom class="visual" type="box" pos="0 0.002 0.03" size="0.01 0.002 0.02"
                                material="g1_rubber"/>
                              <geom class="collision" type="box" pos="0 0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom name="right_pad_a" class="pad" pos="0 0.002 0.03"/>
                            </body>
                            <body name="right_finger_b" pos="0 0 0.03" gravcomp="1">
                              <inertial pos="0 -0.009 0.025" mass="0.04" diaginertia="9.0e-06 9.9e-06 2.3e-06"/>
                              <joint name="right_finger_b_joint" class="finger" axis="0 -1 0"/>
                              <geom class="visual_silver" type="box" pos="0 -0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom class="visual" type="box" pos="0 -0.002 0.03" size="0.01 0.002 0.02"
                                material="g1_rubber"/>
                              <geom class="collision" type="box" pos="0 -0.009 0.025" size="0.011 0.005 0.025"/>
                              <geom name="right_pad_b" class="pad" pos="0 -0.002 0.03"/>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- Tendon length = finger_a + finger_b = opening between the pads, metres. -->
    <fixed name="left_gripper_tendon">
      <joint joint="left_finger_a_joint" coef="1"/>
      <joint joint="left_finger_b_joint" coef="1"/>
    </fixed>
    <fixed name="right_gripper_tendon">
      <joint joint="right_finger_a_joint" coef="1"/>
      <joint joint="right_finger_b_joint" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="left_finger_coupling" joint1="left_finger_b_joint" joint2="left_finger_a_joint"
      polycoef="0 1 0 0 0" solref="0.005 1"/>
    <joint name="right_finger_coupling" joint1="right_finger_b_joint" joint2="right_finger_a_joint"
      polycoef="0 1 0 0 0" solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="waist_yaw" class="waist_yaw" joint="waist_yaw_joint"/>
    <position name="waist_roll" class="waist" joint="waist_roll_joint"/>
    <position name="waist_pitch" class="waist" joint="waist_pitch_joint"/>

    <position name="left_shoulder_pitch" class="shoulder" joint="left_shoulder_pitch_joint"/>
    <position name="left_shoulder_roll" class="shoulder" joint="left_shoulder_roll_joint"/>
    <position name="left_shoulder_yaw" class="shoulder" joint="left_shoulder_yaw_joint"/>
    <position name="left_elbow" class="elbow" joint="left_elbow_joint"/>
    <position name="left_wrist_roll" class="wrist_roll" joint="left_wrist_roll_joint"/>
    <position name="left_wrist_pitch" class="wrist" joint="left_wrist_pitch_joint"/>
    <position name="left_wrist_yaw" class="wrist" joint="left_wrist_yaw_joint"/>

    <position name="right_shoulder_pitch" class="shoulder" joint="right_shoulder_pitch_joint"/>
    <position name="right_shoulder_roll" class="shoulder" joint="right_shoulder_roll_joint"/>
    <position name="right_shoulder_yaw" class="shoulder" joint="right_shoulder_yaw_joint"/>
    <position name="right_elbow" class="elbow" joint="right_elbow_joint"/>
    <position name="right_wrist_roll" class="wrist_roll" joint="right_wrist_roll_joint"/>
    <position name="right_wrist_pitch" class="wrist" joint="right_wrist_pitch_joint"/>
    <position name="right_wrist_yaw" class="wrist" joint="right_wrist_yaw_joint"/>

    <!-- Grippers: ctrl = opening between the pads in metres; each pad squeezes with at most 30 N. -->
    <position name="left_gripper" tendon="left_gripper_tendon" kp="3000" kv="30" ctrlrange="0 0.09"
      forcerange="-30 30"/>
    <position name="right_gripper" tendon="right_gripper_tendon" kp="3000" kv="30" ctrlrange="0 0.09"
      forcerange="-30 30"/>
  </actuator>
</mujoco>
