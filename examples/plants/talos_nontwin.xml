<!--
  talos_nontwin: a non-twin MuJoCo plant of the robot of examples/talos_balance.toml.
  Written by `wbc-sim write-plant` (sim/src/nontwin.rs); regenerate rather than edit.

  Differences from the URDF scene of the controller's model:
  * joint armature (kg m²): leg_* 0.08, torso_* 0.05, arm_* 0.03, others 0.01
  * joint viscous damping (N m s/rad): leg_* 0.5, others 0.3
  * joint Coulomb friction, frictionloss (N m): leg_* 1, others 0.5
  * heavier links (mass and inertia × factor, CoM unchanged): torso_2_link × 1.03, leg_left_4_link × 1.04, leg_right_4_link × 1.04
  * soles: a box 0.01 m smaller on every side than the program's sole rectangle
  * a passive backpack (body `backpack`, hinge `backpack_hinge` about y) on `torso_2_link`
    at [-0.15, 0.0, 0.05] m: 1 kg box ±[0.05, 0.12, 0.1] m, stiffness 3000 N m/rad, damping 20 N m s/rad;
    the controller does not know its mass
  * collision and visuals: capsules (radius 0.04 m) along the segments between joint
    origins, geom friction 1
  Every other inertia is the URDF's (fixed links merged into their moving parent).
-->
<mujoco model="talos_nontwin">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false" balanceinertia="false" boundmass="0" boundinertia="0" fusestatic="false"/>
  <option timestep="0.0005" gravity="0 0 -9.81" cone="elliptic" impratio="10"/>
  <default>
    <default class="robot">
      <geom contype="0" conaffinity="1" friction="1 0.005 0.0001" rgba="0.7 0.7 0.75 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.05" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
    <body name="base_link" pos="0.000000 0.000000 1.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
      <freejoint name="root"/>
      <inertial pos="-0.082220 0.008380 -0.072610" mass="13.538100" fullinertia="0.06989000 0.03998200 0.08234500 -0.00011700 0.00023000 -0.00132500"/>
      <geom type="capsule" size="0.0400" fromto="0.000000 0.000000 0.010830 0.000000 0.000000 0.061370" class="robot"/>
      <geom type="capsule" size="0.0400" fromto="-0.003000 0.012750 -0.040657 -0.017000 0.072250 -0.230393" class="robot"/>
      <geom type="capsule" size="0.0400" fromto="-0.003000 -0.012750 -0.040657 -0.017000 -0.072250 -0.230393" class="robot"/>
      <body name="torso_1_link" pos="0.000000 0.000000 0.072200" quat="1.000000000 0.000000000 0.000000000 0.000000000">
        <joint name="torso_1_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-1.308997 1.308997" armature="0.05" damping="0.3" frictionloss="0.5"/>
        <inertial pos="0.000130 -0.000010 -0.013060" mass="3.024330" fullinertia="0.00759400 0.00429200 0.00749700 0.00000100 -0.00004800 -0.00000100"/>
        <body name="torso_2_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
          <joint name="torso_2_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.261799 0.785398" armature="0.05" damping="0.3" frictionloss="0.5"/>
          <inertial pos="-0.045456 -0.000530 0.163811" mass="18.086913" fullinertia="0.38505899 0.25550841 0.28993959 0.00065765 0.01264563 0.00000768"/>
          <geom type="capsule" size="0.0400" fromto="0.000000 0.000000 0.047400 0.000000 0.000000 0.268600" class="robot"/>
          <geom type="capsule" size="0.0400" fromto="0.000000 0.023625 0.034800 0.000000 0.133875 0.197200" class="robot"/>
          <geom type="capsule" size="0.0400" fromto="0.000000 -0.023625 0.034800 0.000000 -0.133875 0.197200" class="robot"/>
          <body name="backpack" pos="-0.15 0 0.05">
            <joint name="backpack_hinge" type="hinge" axis="0 1 0" stiffness="3000" damping="20" range="-0.3 0.3"/>
            <inertial pos="0 0 0" mass="1" diaginertia="0.008133 0.004167 0.005633"/>
            <geom type="box" size="0.05 0.12 0.1" contype="0" conaffinity="0" rgba="0.2 0.3 0.6 1"/>
          </body>
          <body name="head_1_link" pos="0.000000 0.000000 0.316000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="head_1_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.261799 0.785398" armature="0.01" damping="0.3" frictionloss="0.5"/>
            <inertial pos="0.001200 0.001450 0.021650" mass="0.659880" fullinertia="0.00122100 0.00092400 0.00103300 -0.00000400 0.00007000 -0.00004100"/>
            <body name="head_2_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
              <joint name="head_2_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-1.308997 1.308997" armature="0.01" damping="0.3" frictionloss="0.5"/>
              <inertial pos="-0.009287 -0.000365 0.138629" mass="1.423530" fullinertia="0.00732699 0.00708996 0.00448998 -0.00002556 0.00023802 0.00004356"/>
            </body>
          </body>
          <body name="arm_left_1_link" pos="0.000000 0.157500 0.232000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="arm_left_1_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-1.570796 0.523599" armature="0.03" damping="0.3" frictionloss="0.5"/>
            <inertial pos="-0.013460 0.091300 0.048120" mass="1.428960" fullinertia="0.00555100 0.00167300 0.00582200 -0.00073100 0.00000800 -0.00006000"/>
            <geom type="capsule" size="0.0400" fromto="0.000740 0.020475 0.007010 0.004190 0.116025 0.039720" class="robot"/>
            <body name="arm_left_2_link" pos="0.004930 0.136500 0.046730" quat="1.000000000 0.000000000 0.000000000 0.000000000">
              <joint name="arm_left_2_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="0.000000 2.879793" armature="0.03" damping="0.3" frictionloss="0.5"/>
              <inertial pos="0.026070 0.000490 -0.052090" mass="1.677290" fullinertia="0.00708700 0.00793600 0.00378800 -0.00001400 0.00214200 0.00003000"/>
              <body name="arm_left_3_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                <joint name="arm_left_3_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.443461 2.443461" armature="0.03" damping="0.3" frictionloss="0.5"/>
                <inertial pos="0.008410 0.014280 -0.222910" mass="1.470290" fullinertia="0.00433200 0.00434000 0.00254300 0.00015300 -0.00049600 -0.00060900"/>
                <geom type="capsule" size="0.0400" fromto="0.003000 0.000000 -0.040950 0.017000 0.000000 -0.232050" class="robot"/>
                <body name="arm_left_4_link" pos="0.020000 0.000000 -0.273000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="arm_left_4_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-2.356194 0.000000" armature="0.03" damping="0.3" frictionloss="0.5"/>
                  <inertial pos="-0.006550 -0.021070 -0.026120" mass="1.102160" fullinertia="0.00221700 0.00241800 0.00111500 -0.00010100 0.00028800 -0.00039300"/>
                  <geom type="capsule" size="0.0400" fromto="-0.003000 0.000000 -0.039645 -0.017000 0.000000 -0.224655" class="robot"/>
                  <body name="arm_left_5_link" pos="-0.020000 0.000000 -0.264300" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                    <joint name="arm_left_5_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.530727 2.530727" armature="0.03" damping="0.3" frictionloss="0.5"/>
                    <inertial pos="-0.000060 0.003260 0.079630" mass="1.777920" fullinertia="0.00349500 0.00436800 0.00228300 -0.00001300 -0.00001000 0.00009700"/>
                    <body name="arm_left_6_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                      <joint name="arm_left_6_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.396263 1.396263" armature="0.03" damping="0.3" frictionloss="0.5"/>
                      <inertial pos="0.000020 -0.001970 -0.000590" mass="0.309310" fullinertia="0.00010700 0.00014100 0.00015400 0.00000000 0.00000000 0.00000000"/>
                      <body name="arm_left_7_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                        <joint name="arm_left_7_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.698132 0.698132" armature="0.03" damping="0.3" frictionloss="0.5"/>
                        <inertial pos="0.001830 0.001208 -0.101982" mass="1.523621" fullinertia="0.00595793 0.00552428 0.00206424 0.00016116 -0.00007025 0.00023059"/>
                        <geom type="capsule" size="0.0400" fromto="0.000000 0.003037 -0.018371 0.000000 0.017212 -0.104104" class="robot"/>
                        <body name="gripper_left_motor_double_link" pos="0.000000 0.020250 -0.122475" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                          <joint name="gripper_left_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.047198 0.000000" armature="0.01" damping="0.3" frictionloss="0.5"/>
                          <inertial pos="0.022700 0.017810 -0.009770" mass="0.168890" fullinertia="0.00115900 0.00122100 0.00126800 -0.00007000 0.00003800 -0.00005300"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
          <body name="arm_right_1_link" pos="0.000000 -0.157500 0.232000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="arm_right_1_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-0.523599 1.570796" armature="0.03" damping="0.3" frictionloss="0.5"/>
            <inertial pos="-0.013460 -0.091300 0.048120" mass="1.428960" fullinertia="0.00555100 0.00167300 0.00582200 -0.00073100 0.00000800 -0.00006000"/>
            <geom type="capsule" size="0.0400" fromto="0.000740 -0.020475 0.007010 0.004190 -0.116025 0.039720" class="robot"/>
            <body name="arm_right_2_link" pos="0.004930 -0.136500 0.046730" quat="1.000000000 0.000000000 0.000000000 0.000000000">
              <joint name="arm_right_2_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-2.879793 0.000000" armature="0.03" damping="0.3" frictionloss="0.5"/>
              <inertial pos="0.026070 0.000490 -0.052090" mass="1.677290" fullinertia="0.00708700 0.00793600 0.00378800 -0.00001400 0.00214200 0.00003000"/>
              <body name="arm_right_3_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                <joint name="arm_right_3_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.443461 2.443461" armature="0.03" damping="0.3" frictionloss="0.5"/>
                <inertial pos="0.008410 0.014280 -0.222910" mass="1.470290" fullinertia="0.00433200 0.00434000 0.00254300 0.00015300 -0.00049600 -0.00060900"/>
                <geom type="capsule" size="0.0400" fromto="0.003000 0.000000 -0.040950 0.017000 0.000000 -0.232050" class="robot"/>
                <body name="arm_right_4_link" pos="0.020000 0.000000 -0.273000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="arm_right_4_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-2.356194 0.000000" armature="0.03" damping="0.3" frictionloss="0.5"/>
                  <inertial pos="-0.006550 -0.021070 -0.026120" mass="1.102160" fullinertia="0.00221700 0.00241800 0.00111500 -0.00010100 0.00028800 -0.00039300"/>
                  <geom type="capsule" size="0.0400" fromto="-0.003000 0.000000 -0.039645 -0.017000 0.000000 -0.224655" class="robot"/>
                  <body name="arm_right_5_link" pos="-0.020000 0.000000 -0.264300" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                    <joint name="arm_right_5_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-2.530727 2.530727" armature="0.03" damping="0.3" frictionloss="0.5"/>
                    <inertial pos="-0.000060 0.003260 0.079630" mass="1.777920" fullinertia="0.00349500 0.00436800 0.00228300 -0.00001300 -0.00001000 0.00009700"/>
                    <body name="arm_right_6_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                      <joint name="arm_right_6_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.396263 1.396263" armature="0.03" damping="0.3" frictionloss="0.5"/>
                      <inertial pos="0.000020 -0.001970 -0.000590" mass="0.309310" fullinertia="0.00010700 0.00014100 0.00015400 0.00000000 0.00000000 0.00000000"/>
                      <body name="arm_right_7_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                        <joint name="arm_right_7_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-0.698132 0.698132" armature="0.03" damping="0.3" frictionloss="0.5"/>
                        <inertial pos="0.001217 -0.000650 -0.101982" mass="1.523621" fullinertia="0.00595951 0.00552712 0.00206866 0.00015659 -0.00029283 -0.00027235"/>
                        <geom type="capsule" size="0.0400" fromto="0.000000 -0.003037 -0.018371 0.000000 -0.017212 -0.104104" class="robot"/>
                        <body name="gripper_right_motor_double_link" pos="0.000000 -0.020250 -0.122475" quat="-0.000000000 0.000000000 0.000000000 1.000000000">
                          <joint name="gripper_right_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-1.047198 0.000000" armature="0.01" damping="0.3" frictionloss="0.5"/>
                          <inertial pos="0.022700 0.017810 -0.009770" mass="0.168890" fullinertia="0.00115900 0.00122100 0.00126800 -0.00007000 0.00003800 -0.00005300"/>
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
      <body name="leg_left_1_link" pos="-0.020000 0.085000 -0.271050" quat="1.000000000 0.000000000 0.000000000 0.000000000">
        <joint name="leg_left_1_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-0.349066 1.570796" armature="0.08" damping="0.5" frictionloss="1"/>
        <inertial pos="0.023200 -0.000090 0.049490" mass="1.885690" fullinertia="0.00384800 0.00599400 0.00322200 0.00003200 -0.00082600 0.00007800"/>
        <body name="leg_left_2_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
          <joint name="leg_left_2_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.523600 0.523600" armature="0.08" damping="0.5" frictionloss="1"/>
          <inertial pos="0.015830 -0.000210 0.006190" mass="2.376070" fullinertia="0.00342100 0.00402400 0.00416400 -0.00011300 -0.00022500 -0.00003100"/>
          <body name="leg_left_3_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="leg_left_3_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-2.095000 0.700000" armature="0.08" damping="0.5" frictionloss="1"/>
            <inertial pos="0.006580 0.065630 -0.172780" mass="6.827340" fullinertia="0.12390600 0.10844700 0.02781200 -0.00041200 -0.00205900 0.01672500"/>
            <geom type="capsule" size="0.0400" fromto="0.000000 0.000000 -0.057000 0.000000 0.000000 -0.323000" class="robot"/>
            <body name="leg_left_4_link" pos="0.000000 0.000000 -0.380000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
              <joint name="leg_left_4_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="0.000000 2.618000" armature="0.08" damping="0.5" frictionloss="1"/>
              <inertial pos="0.015200 0.023310 -0.120630" mass="3.782147" fullinertia="0.03672760 0.03050944 0.01220960 0.00003016 -0.00017264 -0.00135720"/>
              <geom type="capsule" size="0.0400" fromto="0.000000 0.000000 -0.048750 0.000000 0.000000 -0.276250" class="robot"/>
              <body name="leg_left_5_link" pos="0.000000 0.000000 -0.325000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                <joint name="leg_left_5_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-1.309000 0.768000" armature="0.08" damping="0.5" frictionloss="1"/>
                <inertial pos="-0.011060 0.047080 0.052710" mass="1.244330" fullinertia="0.01148700 0.00952600 0.00390800 -0.00068600 -0.00052600 0.00263300"/>
                <body name="leg_left_6_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="leg_left_6_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.523600 0.523600" armature="0.08" damping="0.5" frictionloss="1"/>
                  <inertial pos="-0.020740 -0.000189 -0.060879" mass="1.604570" fullinertia="0.00395941 0.00669773 0.00514833 0.00001596 -0.00103137 -0.00001691"/>
                  <geom name="left_foot_sole" type="box" size="0.0900 0.0550 0.0100" pos="0.000000 0.000000 -0.097000" quat="1.000000000 0.000000000 0.000000000 0.000000000" class="robot"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="leg_right_1_link" pos="-0.020000 -0.085000 -0.271050" quat="1.000000000 0.000000000 0.000000000 0.000000000">
        <joint name="leg_right_1_joint" type="hinge" axis="0.000000 0.000000 1.000000" range="-1.570796 0.349066" armature="0.08" damping="0.5" frictionloss="1"/>
        <inertial pos="0.023200 -0.000090 0.049490" mass="1.885690" fullinertia="0.00384800 0.00599400 0.00322200 0.00003200 -0.00082600 0.00007800"/>
        <body name="leg_right_2_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
          <joint name="leg_right_2_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.523600 0.523600" armature="0.08" damping="0.5" frictionloss="1"/>
          <inertial pos="0.015830 -0.000210 0.006190" mass="2.376070" fullinertia="0.00342100 0.00402400 0.00416400 -0.00011300 -0.00022500 -0.00003100"/>
          <body name="leg_right_3_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
            <joint name="leg_right_3_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-2.095000 0.700000" armature="0.08" damping="0.5" frictionloss="1"/>
            <inertial pos="0.006580 -0.065630 -0.172780" mass="6.827340" fullinertia="0.12390600 0.10844700 0.02781200 0.00041200 -0.00205900 -0.01672500"/>
            <geom type="capsule" size="0.0400" fromto="0.000000 0.000000 -0.057000 0.000000 0.000000 -0.323000" class="robot"/>
            <body name="leg_right_4_link" pos="0.000000 0.000000 -0.380000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
              <joint name="leg_right_4_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="0.000000 2.618000" armature="0.08" damping="0.5" frictionloss="1"/>
              <inertial pos="0.015200 -0.023310 -0.120630" mass="3.782147" fullinertia="0.03672760 0.03050944 0.01220960 -0.00003016 -0.00017264 0.00135720"/>
              <geom type="capsule" size="0.0400" fromto="0.000000 0.000000 -0.048750 0.000000 0.000000 -0.276250" class="robot"/>
              <body name="leg_right_5_link" pos="0.000000 0.000000 -0.325000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                <joint name="leg_right_5_joint" type="hinge" axis="0.000000 1.000000 0.000000" range="-1.309000 0.768000" armature="0.08" damping="0.5" frictionloss="1"/>
                <inertial pos="-0.011060 -0.047080 0.052710" mass="1.244330" fullinertia="0.01148700 0.00952600 0.00390800 0.00068600 -0.00052600 -0.00263300"/>
                <body name="leg_right_6_link" pos="0.000000 0.000000 0.000000" quat="1.000000000 0.000000000 0.000000000 0.000000000">
                  <joint name="leg_right_6_joint" type="hinge" axis="1.000000 0.000000 0.000000" range="-0.523600 0.523600" armature="0.08" damping="0.5" frictionloss="1"/>
                  <inertial pos="-0.020740 -0.000189 -0.060879" mass="1.604570" fullinertia="0.00395941 0.00669773 0.00514833 0.00001596 -0.00103137 -0.00001691"/>
                  <geom name="right_foot_sole" type="box" size="0.0900 0.0550 0.0100" pos="0.000000 0.000000 -0.097000" quat="1.000000000 0.000000000 0.000000000 0.000000000" class="robot"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="torso_1_joint" joint="torso_1_joint" gear="1" ctrlrange="-78.000 78.000"/>
    <motor name="torso_2_joint" joint="torso_2_joint" gear="1" ctrlrange="-78.000 78.000"/>
    <motor name="head_1_joint" joint="head_1_joint" gear="1" ctrlrange="-8.000 8.000"/>
    <motor name="head_2_joint" joint="head_2_joint" gear="1" ctrlrange="-4.000 4.000"/>
    <motor name="arm_left_1_joint" joint="arm_left_1_joint" gear="1" ctrlrange="-44.640 44.640"/>
    <motor name="arm_left_2_joint" joint="arm_left_2_joint" gear="1" ctrlrange="-22.320 22.320"/>
    <motor name="arm_left_3_joint" joint="arm_left_3_joint" gear="1" ctrlrange="-17.860 17.860"/>
    <motor name="arm_left_4_joint" joint="arm_left_4_joint" gear="1" ctrlrange="-17.860 17.860"/>
    <motor name="arm_left_5_joint" joint="arm_left_5_joint" gear="1" ctrlrange="-3.000 3.000"/>
    <motor name="arm_left_6_joint" joint="arm_left_6_joint" gear="1" ctrlrange="-6.600 6.600"/>
    <motor name="arm_left_7_joint" joint="arm_left_7_joint" gear="1" ctrlrange="-6.600 6.600"/>
    <motor name="gripper_left_joint" joint="gripper_left_joint" gear="1" ctrlrange="-1.000 1.000"/>
    <motor name="arm_right_1_joint" joint="arm_right_1_joint" gear="1" ctrlrange="-44.640 44.640"/>
    <motor name="arm_right_2_joint" joint="arm_right_2_joint" gear="1" ctrlrange="-22.320 22.320"/>
    <motor name="arm_right_3_joint" joint="arm_right_3_joint" gear="1" ctrlrange="-17.860 17.860"/>
    <motor name="arm_right_4_joint" joint="arm_right_4_joint" gear="1" ctrlrange="-17.860 17.860"/>
    <motor name="arm_right_5_joint" joint="arm_right_5_joint" gear="1" ctrlrange="-3.000 3.000"/>
    <motor name="arm_right_6_joint" joint="arm_right_6_joint" gear="1" ctrlrange="-6.600 6.600"/>
    <motor name="arm_right_7_joint" joint="arm_right_7_joint" gear="1" ctrlrange="-6.600 6.600"/>
    <motor name="gripper_right_joint" joint="gripper_right_joint" gear="1" ctrlrange="-1.000 1.000"/>
    <motor name="leg_left_1_joint" joint="leg_left_1_joint" gear="1" ctrlrange="-100.000 100.000"/>
    <motor name="leg_left_2_joint" joint="leg_left_2_joint" gear="1" ctrlrange="-160.000 160.000"/>
    <motor name="leg_left_3_joint" joint="leg_left_3_joint" gear="1" ctrlrange="-160.000 160.000"/>
    <motor name="leg_left_4_joint" joint="leg_left_4_joint" gear="1" ctrlrange="-300.000 300.000"/>
    <motor name="leg_left_5_joint" joint="leg_left_5_joint" gear="1" ctrlrange="-160.000 160.000"/>
    <motor name="leg_left_6_joint" joint="leg_left_6_joint" gear="1" ctrlrange="-100.000 100.000"/>
    <motor name="leg_right_1_joint" joint="leg_right_1_joint" gear="1" ctrlrange="-100.000 100.000"/>
    <motor name="leg_right_2_joint" joint="leg_right_2_joint" gear="1" ctrlrange="-160.000 160.000"/>
    <motor name="leg_right_3_joint" joint="leg_right_3_joint" gear="1" ctrlrange="-160.000 160.000"/>
    <motor name="leg_right_4_joint" joint="leg_right_4_joint" gear="1" ctrlrange="-300.000 300.000"/>
    <motor name="leg_right_5_joint" joint="leg_right_5_joint" gear="1" ctrlrange="-160.000 160.000"/>
    <motor name="leg_right_6_joint" joint="leg_right_6_joint" gear="1" ctrlrange="-100.000 100.000"/>
  </actuator>
</mujoco>
