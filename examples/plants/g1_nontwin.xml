<!--
  g1_nontwin: a non-twin MuJoCo plant of the robot of examples/g1_balance.toml.
  Written by `wbc-sim write-plant` (sim/src/nontwin.rs); regenerate rather than edit.

  Differences from the URDF scene of the controller's model:
  * joint armature (kg m²): left_hip* 0.03, right_hip* 0.03, left_knee* 0.03, right_knee* 0.03, left_ankle* 0.02, right_ankle* 0.02, waist* 0.02, others 0.01
  * joint viscous damping (N m s/rad): left_* 0.2, right_* 0.2, others 0.2
  * joint Coulomb friction, frictionloss (N m): left_hip* 0.3, right_hip* 0.3, left_knee* 0.3, right_knee* 0.3, left_ankle* 0.3, right_ankle* 0.3, others 0.1
  * heavier links (mass and inertia × factor, CoM unchanged): torso_link × 1.03, left_knee_link × 1.04, right_knee_link × 1.04
  * soles: four spheres (radius 0.01 m) inset 0.005 m from the program's sole corners
  * a passive backpack (body `backpack`, hinge `backpack_hinge` about y) on `torso_link`
    at [-0.08, 0.0, 0.1] m: 0.3 kg box ±[0.03, 0.08, 0.06] m, stiffness 300 N m/rad, damping 2 N m s/rad;
    the controller does not know its mass
  * collision and visuals: capsules (radius 0.025 m) along the segments between joint
    origins, geom friction 1
  Every other inertia is the URDF's (fixed links merged into their moving parent).
-->
<mujoco model="g1_nontwin">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false" balanceinertia="false" boundmass="0" boundinertia="0" fusestatic="false"/>
  <option timestep="0.0005" gravity="0 0 -9.81" cone="elliptic" impratio="10"/>
  <default>
    <default class="robot">
      <geom contype="0" conaffinity="1" friction="1 0.005 0.0001" rgba="0.7 0.7 0.75 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
    <body name="pelvis" pos="0.000000 0.000000 1.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
      <freejoint name="root"/>
      <inertial pos="0.000000 0.000000 -0.076030" mass="3.814000" fullinertia="0.01055488 0.00931478 0.00791850 0.00000000 0.00000210 0.00000000"/>
      <geom type="capsule" size="0.0250" fromto="0.000000 0.009668 -0.015405 0.000000 0.054784 -0.087295" class="robot"/>
      <geom type="capsule" size="0.0250" fromto="0.000000 -0.009668 -0.015405 0.000000 -0.054784 -0.087295" class="robot"/>
      <body name="left_hip_pitch_link" pos="0.000000 0.064452 -0.102700" quat="1.000000000 0.000000000 0.000000000 0.000000000">
        <joint name="left_hip_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-2.530700 2.879800" armature="0.03" damping="0.2" frictionloss="0.3"/>
        <inertial pos="0.002741 0.047791 -0.026060" mass="1.350000" fullinertia="0.00181100 0.00141930 0.00128120 0.00003680 -0.00003440 0.00017100"/>
        <geom type="capsule" size="0.0250" fromto="0.000000 0.007800 -0.004570 0.000000 0.044200 -0.025895" class="robot"/>
        <body name="left_hip_roll_link" pos="0.000000 0.052000 -0.030465" quat="0.996178685 0.000000000 -0.087338580 0.000000000">
          <joint name="left_hip_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.523600 2.967100" armature="0.03" damping="0.2" frictionloss="0.3"/>
          <inertial pos="0.029812 -0.001045 -0.087934" mass="1.520000" fullinertia="0.00237730 0.00241230 0.00165950 -0.00000380 -0.00039080 0.00001840"/>
          <geom type="capsule" size="0.0250" fromto="0.003750 0.000000 -0.018618 0.021251 0.000000 -0.105502" class="robot"/>
          <body name="left_hip_yaw_link" pos="0.025001 0.000000 -0.124120" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="left_hip_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.757600 2.757600" armature="0.03" damping="0.2" frictionloss="0.3"/>
            <inertial pos="-0.057709 -0.010981 -0.150780" mass="1.702000" fullinertia="0.00577740 0.00761240 0.00314900 -0.00054110 -0.00239480 -0.00070720"/>
            <geom type="capsule" size="0.0250" fromto="-0.011741 0.000322 -0.026601 -0.066532 0.001827 -0.150739" class="robot"/>
            <body name="left_knee_link" pos="-0.078273 0.002149 -0.177340" quat="0.996178685 0.000000000 0.087338580 0.000000000">
              <joint name="left_knee_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.087267 2.879800" armature="0.03" damping="0.2" frictionloss="0.3"/>
              <inertial pos="0.005457 0.003964 -0.120740" mass="2.009280" fullinertia="0.01178216 0.01172808 0.00157747 0.00005013 -0.00004670 -0.00074318"/>
              <geom type="capsule" size="0.0250" fromto="0.000000 -0.000014 -0.045001 0.000000 -0.000080 -0.255008" class="robot"/>
              <body name="left_ankle_pitch_link" pos="0.000000 -0.000094 -0.300010" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                <joint name="left_ankle_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.872670 0.523600" armature="0.02" damping="0.2" frictionloss="0.3"/>
                <inertial pos="-0.007269 0.000000 0.011137" mass="0.074000" fullinertia="0.00000840 0.00001890 0.00001260 0.00000000 -0.00000290 0.00000000"/>
                <body name="left_ankle_roll_link" pos="0.000000 0.000000 -0.017558" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="left_ankle_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.261800 0.261800" armature="0.02" damping="0.2" frictionloss="0.3"/>
                  <inertial pos="0.026505 0.000000 -0.016425" mass="0.608000" fullinertia="0.00022310 0.00161610 0.00166670 0.00000020 0.00008910 -0.00000010"/>
                  <geom name="left_foot_sole_0" type="sphere" size="0.0100" pos="0.115000 0.020000 -0.025000" class="robot"/>
                  <geom name="left_foot_sole_1" type="sphere" size="0.0100" pos="0.115000 -0.020000 -0.025000" class="robot"/>
                  <geom name="left_foot_sole_2" type="sphere" size="0.0100" pos="-0.045000 -0.020000 -0.025000" class="robot"/>
                  <geom name="left_foot_sole_3" type="sphere" size="0.0100" pos="-0.045000 0.020000 -0.025000" class="robot"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_pitch_link" pos="0.000000 -0.064452 -0.102700" quat="1.000000000 0.000000000 0.000000000 0.000000000">
        <joint name="right_hip_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-2.530700 2.879800" armature="0.03" damping="0.2" frictionloss="0.3"/>
        <inertial pos="0.002741 -0.047791 -0.026060" mass="1.350000" fullinertia="0.00181100 0.00141930 0.00128120 -0.00003680 -0.00003440 -0.00017100"/>
        <geom type="capsule" size="0.0250" fromto="0.000000 -0.007800 -0.004570 0.000000 -0.044200 -0.025895" class="robot"/>
        <body name="right_hip_roll_link" pos="0.000000 -0.052000 -0.030465" quat="0.996178685 0.000000000 -0.087338580 0.000000000">
          <joint name="right_hip_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-2.967100 0.523600" armature="0.03" damping="0.2" frictionloss="0.3"/>
          <inertial pos="0.029812 0.001045 -0.087934" mass="1.520000" fullinertia="0.00237730 0.00241230 0.00165950 0.00000380 -0.00039080 -0.00001840"/>
          <geom type="capsule" size="0.0250" fromto="0.003750 0.000000 -0.018618 0.021251 0.000000 -0.105502" class="robot"/>
          <body name="right_hip_yaw_link" pos="0.025001 0.000000 -0.124120" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="right_hip_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.757600 2.757600" armature="0.03" damping="0.2" frictionloss="0.3"/>
            <inertial pos="-0.057709 0.010981 -0.150780" mass="1.702000" fullinertia="0.00577740 0.00761240 0.00314900 0.00054110 -0.00239480 0.00070720"/>
            <geom type="capsule" size="0.0250" fromto="-0.011741 -0.000322 -0.026601 -0.066532 -0.001827 -0.150739" class="robot"/>
            <body name="right_knee_link" pos="-0.078273 -0.002149 -0.177340" quat="0.996178685 0.000000000 0.087338580 0.000000000">
              <joint name="right_knee_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.087267 2.879800" armature="0.03" damping="0.2" frictionloss="0.3"/>
              <inertial pos="0.005457 -0.003964 -0.120740" mass="2.009280" fullinertia="0.01178216 0.01172808 0.00157747 -0.00005013 0.00004670 0.00074318"/>
              <geom type="capsule" size="0.0250" fromto="0.000000 0.000014 -0.045001 0.000000 0.000080 -0.255008" class="robot"/>
              <body name="right_ankle_pitch_link" pos="0.000000 0.000094 -0.300010" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                <joint name="right_ankle_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.872670 0.523600" armature="0.02" damping="0.2" frictionloss="0.3"/>
                <inertial pos="-0.007269 0.000000 0.011137" mass="0.074000" fullinertia="0.00000840 0.00001890 0.00001260 0.00000000 -0.00000290 0.00000000"/>
                <body name="right_ankle_roll_link" pos="0.000000 0.000000 -0.017558" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="right_ankle_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.261800 0.261800" armature="0.02" damping="0.2" frictionloss="0.3"/>
                  <inertial pos="0.026505 0.000000 -0.016425" mass="0.608000" fullinertia="0.00022310 0.00161610 0.00166670 -0.00000020 0.00008910 0.00000010"/>
                  <geom name="right_foot_sole_0" type="sphere" size="0.0100" pos="0.115000 0.020000 -0.025000" class="robot"/>
                  <geom name="right_foot_sole_1" type="sphere" size="0.0100" pos="0.115000 -0.020000 -0.025000" class="robot"/>
                  <geom name="right_foot_sole_2" type="sphere" size="0.0100" pos="-0.045000 -0.020000 -0.025000" class="robot"/>
                  <geom name="right_foot_sole_3" type="sphere" size="0.0100" pos="-0.045000 0.020000 -0.025000" class="robot"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="waist_yaw_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
        <joint name="waist_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.618000 2.618000" armature="0.02" damping="0.2" frictionloss="0.1"/>
        <inertial pos="0.003494 0.000233 0.018034" mass="0.214000" fullinertia="0.00010673 0.00010422 0.00016250 0.00000270 -0.00000763 -0.00000020"/>
        <geom type="capsule" size="0.0250" fromto="-0.000595 0.000000 0.006600 -0.003369 0.000000 0.037400" class="robot"/>
        <body name="waist_roll_link" pos="-0.003964 0.000000 0.044000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
          <joint name="waist_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.520000 0.520000" armature="0.02" damping="0.2" frictionloss="0.1"/>
          <inertial pos="0.000000 0.000023 0.000000" mass="0.086000" fullinertia="0.00000708 0.00000634 0.00000824 0.00000000 0.00000000 0.00000000"/>
          <body name="torso_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="waist_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.520000 0.520000" armature="0.02" damping="0.2" frictionloss="0.1"/>
            <inertial pos="0.002031 0.000340 0.184597" mass="8.051510" fullinertia="0.12529592 0.11306576 0.02834758 0.00003204 -0.00385510 -0.00001589"/>
            <geom type="capsule" size="0.0250" fromto="0.000593 0.015033 0.037167 0.003363 0.085187 0.210613" class="robot"/>
            <geom type="capsule" size="0.0250" fromto="0.000593 -0.015031 0.037167 0.003363 -0.085178 0.210613" class="robot"/>
            <body name="backpack" pos="-0.08 0 0.1">
              <joint name="backpack_hinge" type="hinge" axis="0 1 0" stiffness="300" damping="2" range="-0.3 0.3"/>
              <inertial pos="0 0 0" mass="0.3" diaginertia="0.001000 0.000450 0.000730"/>
              <geom type="box" size="0.03 0.08 0.06" contype="0" conaffinity="0" rgba="0.2 0.3 0.6 1"/>
            </body>
            <body name="left_shoulder_pitch_link" pos="0.003956 0.100220 0.247780" quat="0.990264074 0.139201484 0.000013872 -0.000098687">
              <joint name="left_shoulder_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-3.089200 2.670400" armature="0.01" damping="0.2" frictionloss="0.1"/>
              <inertial pos="0.000000 0.035892 -0.011628" mass="0.718000" fullinertia="0.00042910 0.00045300 0.00042300 -0.00000920 0.00000640 0.00002260"/>
              <geom type="capsule" size="0.0250" fromto="0.000000 0.005700 -0.002075 0.000000 0.032300 -0.011756" class="robot"/>
              <body name="left_shoulder_roll_link" pos="0.000000 0.038000 -0.013831" quat="0.990268255 -0.139171774 0.000000000 0.000000000">
                <joint name="left_shoulder_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.588200 2.251500" armature="0.01" damping="0.2" frictionloss="0.1"/>
                <inertial pos="-0.000227 0.007270 -0.063243" mass="0.643000" fullinertia="0.00061770 0.00069120 0.00038940 -0.00000100 0.00000870 -0.00000530"/>
                <geom type="capsule" size="0.0250" fromto="0.000000 0.000936 -0.015480 0.000000 0.005304 -0.087720" class="robot"/>
                <body name="left_shoulder_yaw_link" pos="0.000000 0.006240 -0.103200" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="left_shoulder_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.618000 2.618000" armature="0.01" damping="0.2" frictionloss="0.1"/>
                  <inertial pos="0.010773 -0.002949 -0.072009" mass="0.734000" fullinertia="0.00099880 0.00106050 0.00043540 0.00000790 0.00014120 -0.00002860"/>
                  <geom type="capsule" size="0.0250" fromto="0.002367 0.000000 -0.012078 0.013416 0.000000 -0.068440" class="robot"/>
                  <body name="left_elbow_link" pos="0.015783 0.000000 -0.080518" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                    <joint name="left_elbow_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-1.047200 2.094400" armature="0.01" damping="0.2" frictionloss="0.1"/>
                    <inertial pos="0.064956 0.004454 -0.010062" mass="0.600000" fullinertia="0.00028910 0.00041520 0.00041970 0.00006530 0.00001720 -0.00000560"/>
                    <geom type="capsule" size="0.0250" fromto="0.015000 0.000283 -0.001500 0.085000 0.001605 -0.008500" class="robot"/>
                    <body name="left_wrist_roll_link" pos="0.100000 0.001888 -0.010000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                      <joint name="left_wrist_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.972222 1.972222" armature="0.01" damping="0.2" frictionloss="0.1"/>
                      <inertial pos="0.017139 0.000538 0.000000" mass="0.085445" fullinertia="0.00004822 0.00003723 0.00005482 -0.00000425 0.00000001 -0.00000000"/>
                      <geom type="capsule" size="0.0250" fromto="0.005700 0.000000 0.000000 0.032300 0.000000 0.000000" class="robot"/>
                      <body name="left_wrist_pitch_link" pos="0.038000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                        <joint name="left_wrist_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-1.614430 1.614430" armature="0.01" damping="0.2" frictionloss="0.1"/>
                        <inertial pos="0.023000 -0.001117 -0.001117" mass="0.484050" fullinertia="0.00016580 0.00042954 0.00042954 -0.00001231 0.00001232 0.00000081"/>
                        <geom type="capsule" size="0.0250" fromto="0.006900 0.000000 0.000000 0.039100 0.000000 0.000000" class="robot"/>
                        <body name="left_wrist_yaw_link" pos="0.046000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                          <joint name="left_wrist_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-1.614430 1.614430" armature="0.01" damping="0.2" frictionloss="0.1"/>
                          <inertial pos="0.070824 0.000192 0.001617" mass="0.254576" fullinertia="0.00015045 0.00064311 0.00056011 0.00003760 -0.00000295 0.00000378"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <body name="right_shoulder_pitch_link" pos="0.003956 -0.100210 0.247780" quat="0.990264074 -0.139201484 0.000013872 0.000098687">
              <joint name="right_shoulder_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-3.089200 2.670400" armature="0.01" damping="0.2" frictionloss="0.1"/>
              <inertial pos="0.000000 -0.035892 -0.011628" mass="0.718000" fullinertia="0.00042910 0.00045300 0.00042300 0.00000920 0.00000640 -0.00002260"/>
              <geom type="capsule" size="0.0250" fromto="0.000000 -0.005700 -0.002075 0.000000 -0.032300 -0.011756" class="robot"/>
              <body name="right_shoulder_roll_link" pos="0.000000 -0.038000 -0.013831" quat="0.990268255 0.139171774 0.000000000 0.000000000">
                <joint name="right_shoulder_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-2.251500 1.588200" armature="0.01" damping="0.2" frictionloss="0.1"/>
                <inertial pos="-0.000227 -0.007270 -0.063243" mass="0.643000" fullinertia="0.00061770 0.00069120 0.00038940 0.00000100 0.00000870 0.00000530"/>
                <geom type="capsule" size="0.0250" fromto="0.000000 -0.000936 -0.015480 0.000000 -0.005304 -0.087720" class="robot"/>
                <body name="right_shoulder_yaw_link" pos="0.000000 -0.006240 -0.103200" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="right_shoulder_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.618000 2.618000" armature="0.01" damping="0.2" frictionloss="0.1"/>
                  <inertial pos="0.010773 0.002949 -0.072009" mass="0.734000" fullinertia="0.00099880 0.00106050 0.00043540 -0.00000790 0.00014120 0.00002860"/>
                  <geom type="capsule" size="0.0250" fromto="0.002367 0.000000 -0.012078 0.013416 0.000000 -0.068440" class="robot"/>
                  <body name="right_elbow_link" pos="0.015783 0.000000 -0.080518" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                    <joint name="right_elbow_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-1.047200 2.094400" armature="0.01" damping="0.2" frictionloss="0.1"/>
                    <inertial pos="0.064956 -0.004454 -0.010062" mass="0.600000" fullinertia="0.00028910 0.00041520 0.00041970 -0.00006530 0.00001720 0.00000560"/>
                    <geom type="capsule" size="0.0250" fromto="0.015000 -0.000283 -0.001500 0.085000 -0.001605 -0.008500" class="robot"/>
                    <body name="right_wrist_roll_link" pos="0.100000 -0.001888 -0.010000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                      <joint name="right_wrist_roll_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.972222 1.972222" armature="0.01" damping="0.2" frictionloss="0.1"/>
                      <inertial pos="0.017139 -0.000538 0.000000" mass="0.085445" fullinertia="0.00004822 0.00003723 0.00005482 0.00000425 0.00000001 0.00000000"/>
                      <geom type="capsule" size="0.0250" fromto="0.005700 0.000000 0.000000 0.032300 0.000000 0.000000" class="robot"/>
                      <body name="right_wrist_pitch_link" pos="0.038000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                        <joint name="right_wrist_pitch_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-1.614430 1.614430" armature="0.01" damping="0.2" frictionloss="0.1"/>
                        <inertial pos="0.023000 0.001117 -0.001117" mass="0.484050" fullinertia="0.00016580 0.00042954 0.00042954 0.00001231 0.00001232 -0.00000081"/>
                        <geom type="capsule" size="0.0250" fromto="0.006900 0.000000 0.000000 0.039100 0.000000 0.000000" class="robot"/>
                        <body name="right_wrist_yaw_link" pos="0.046000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                          <joint name="right_wrist_yaw_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-1.614430 1.614430" armature="0.01" damping="0.2" frictionloss="0.1"/>
                          <inertial pos="0.070824 -0.000192 0.001617" mass="0.254576" fullinertia="0.00015045 0.00064311 0.00056011 -0.00003760 -0.00000295 -0.00000378"/>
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
  <actuator>
    <motor name="left_hip_pitch_joint" joint="left_hip_pitch_joint" gear="1" ctrlrange="-88.000 88.000"/>
    <motor name="left_hip_roll_joint" joint="left_hip_roll_joint" gear="1" ctrlrange="-139.000 139.000"/>
    <motor name="left_hip_yaw_joint" joint="left_hip_yaw_joint" gear="1" ctrlrange="-88.000 88.000"/>
    <motor name="left_knee_joint" joint="left_knee_joint" gear="1" ctrlrange="-139.000 139.000"/>
    <motor name="left_ankle_pitch_joint" joint="left_ankle_pitch_joint" gear="1" ctrlrange="-35.000 35.000"/>
    <motor name="left_ankle_roll_joint" joint="left_ankle_roll_joint" gear="1" ctrlrange="-35.000 35.000"/>
    <motor name="right_hip_pitch_joint" joint="right_hip_pitch_joint" gear="1" ctrlrange="-88.000 88.000"/>
    <motor name="right_hip_roll_joint" joint="right_hip_roll_joint" gear="1" ctrlrange="-139.000 139.000"/>
    <motor name="right_hip_yaw_joint" joint="right_hip_yaw_joint" gear="1" ctrlrange="-88.000 88.000"/>
    <motor name="right_knee_joint" joint="right_knee_joint" gear="1" ctrlrange="-139.000 139.000"/>
    <motor name="right_ankle_pitch_joint" joint="right_ankle_pitch_joint" gear="1" ctrlrange="-35.000 35.000"/>
    <motor name="right_ankle_roll_joint" joint="right_ankle_roll_joint" gear="1" ctrlrange="-35.000 35.000"/>
    <motor name="waist_yaw_joint" joint="waist_yaw_joint" gear="1" ctrlrange="-88.000 88.000"/>
    <motor name="waist_roll_joint" joint="waist_roll_joint" gear="1" ctrlrange="-35.000 35.000"/>
    <motor name="waist_pitch_joint" joint="waist_pitch_joint" gear="1" ctrlrange="-35.000 35.000"/>
    <motor name="left_shoulder_pitch_joint" joint="left_shoulder_pitch_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="left_shoulder_roll_joint" joint="left_shoulder_roll_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="left_shoulder_yaw_joint" joint="left_shoulder_yaw_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="left_elbow_joint" joint="left_elbow_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="left_wrist_roll_joint" joint="left_wrist_roll_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="left_wrist_pitch_joint" joint="left_wrist_pitch_joint" gear="1" ctrlrange="-5.000 5.000"/>
    <motor name="left_wrist_yaw_joint" joint="left_wrist_yaw_joint" gear="1" ctrlrange="-5.000 5.000"/>
    <motor name="right_shoulder_pitch_joint" joint="right_shoulder_pitch_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="right_shoulder_roll_joint" joint="right_shoulder_roll_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="right_shoulder_yaw_joint" joint="right_shoulder_yaw_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="right_elbow_joint" joint="right_elbow_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="right_wrist_roll_joint" joint="right_wrist_roll_joint" gear="1" ctrlrange="-25.000 25.000"/>
    <motor name="right_wrist_pitch_joint" joint="right_wrist_pitch_joint" gear="1" ctrlrange="-5.000 5.000"/>
    <motor name="right_wrist_yaw_joint" joint="right_wrist_yaw_joint" gear="1" ctrlrange="-5.000 5.000"/>
  </actuator>
</mujoco>
