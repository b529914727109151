<?xml version="1.0"?>
<!--
  wrt's own model of a 7-DOF Barrett WAM with a BH8-280 Barrett Hand.

  Written by hand from the published DH table (Spong convention) and hand dimensions; no
  public model file was copied. Collision and visual geometry are the same primitives.

  Frames:
  * wam/base_link is DH frame 0 and the project's world frame: origin at the shoulder centre
    (where the J1 and J2 axes meet), z up (J1 axis), x forward towards the table. The base
    housing hangs below it down to z = -0.35 m.
  * The frame of the link after arm joint i is DH frame i-1 turned by q_i about its z axis,
    so joint i+1's origin is xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0) and every arm axis is z.
  * wam/wrist_palm_link is DH frame 7 (the wrist flange); bhand/palm_link is the hand base on
    the flange; bhand/tool_link is the palm centre on the palm surface, z out of the palm (the
    approach direction), x from F3 towards F1/F2.
  * Knuckle frames (bhand/finger_<n>/prox_link): on the palm surface, x pointing at the finger
    opposite (F3: at the palm centre, F1/F2: on their spread axes at y = +/-0.025 m). Each
    flexion axis lies 0.05 m outwards from its knuckle frame and 0.012 m above the palm, so at
    spread 0 F3 flexes at x = -0.05 m and F1/F2 at x = +0.05 m.
  * Finger link frames: z along the finger, x the normal of its inner (sensed) face, flexion
    about +y. Proximal angle 0 is the flat, fully open hand (fingers radial in the palm plane,
    inner faces towards +z), 90 degrees stands the finger along the approach axis, 140
    degrees folds it over the palm.

  Sensed surfaces are separate collision elements named *_pad (inner faces) and *_tip
  (fingertips, with a torque reading). The palm is not sensed in this model.
-->
<robot name="wam7_bh8">
  <link name="wam/base_link">
    <collision name="base_housing">
      <origin xyz="0 0 -0.235" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.23"/></geometry>
    </collision>
    <visual name="base_housing">
      <origin xyz="0 0 -0.235" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.23"/></geometry>
    </visual>
  </link>
  <link name="wam/shoulder_yaw_link">
    <collision name="shoulder_yaw_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
    </collision>
    <visual name="shoulder_yaw_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
    </visual>
  </link>
  <link name="wam/shoulder_pitch_link">
    <collision name="shoulder_pitch_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <visual name="shoulder_pitch_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </visual>
  </link>
  <link name="wam/upper_arm_link">
    <collision name="upper_arm_tube">
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.4"/></geometry>
    </collision>
    <visual name="upper_arm_tube">
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.4"/></geometry>
    </visual>
  </link>
  <link name="wam/forearm_link">
    <collision name="elbow_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
    </collision>
    <visual name="elbow_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
    </visual>
    <collision name="forearm_tube">
      <origin xyz="-0.045 -0.14 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.16"/></geometry>
    </collision>
    <visual name="forearm_tube">
      <origin xyz="-0.045 -0.14 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.16"/></geometry>
    </visual>
  </link>
  <link name="wam/wrist_yaw_link">
    <collision name="wrist_yaw_housing">
      <origin xyz="0 0 0.245" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
    <visual name="wrist_yaw_housing">
      <origin xyz="0 0 0.245" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </visual>
  </link>
  <link name="wam/wrist_pitch_link">
    <collision name="wrist_pitch_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <visual name="wrist_pitch_housing">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="wam/palm_yaw_link">
    <collision name="palm_yaw_housing">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.05"/></geometry>
    </collision>
    <visual name="palm_yaw_housing">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.05"/></geometry>
    </visual>
  </link>
  <joint name="wam/base_yaw_joint" type="revolute">
    <parent link="wam/base_link"/>
    <child link="wam/shoulder_yaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="30" velocity="2"/>
  </joint>
  <joint name="wam/shoulder_pitch_joint" type="revolute">
    <parent link="wam/shoulder_yaw_link"/>
    <child link="wam/shoulder_pitch_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="2"/>
  </joint>
  <joint name="wam/shoulder_yaw_joint" type="revolute">
    <parent link="wam/shoulder_pitch_link"/>
    <child link="wam/upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="30" velocity="2"/>
  </joint>
  <joint name="wam/elbow_pitch_joint" type="revolute">
    <parent link="wam/upper_arm_link"/>
    <child link="wam/forearm_link"/>
    <origin xyz="0.045 0 0.55" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.9" upper="3.1" effort="30" velocity="2"/>
  </joint>
  <joint name="wam/wrist_yaw_joint" type="revolute">
    <parent link="wam/forearm_link"/>
    <child link="wam/wrist_yaw_link"/>
    <origin xyz="-0.045 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.76" upper="1.24" effort="30" velocity="2"/>
  </joint>
  <joint name="wam/wrist_pitch_joint" type="revolute">
    <parent link="wam/wrist_yaw_link"/>
    <child link="wam/wrist_pitch_link"/>
    <origin xyz="0 0 0.3" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="30" velocity="2"/>
  </joint>
  <joint name="wam/palm_yaw_joint" type="revolute">
    <parent link="wam/wrist_pitch_link"/>
    <child link="wam/palm_yaw_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="30" velocity="2"/>
  </joint>
  <link name="wam/wrist_palm_link"/>
  <joint name="wam/wrist_palm_fixed_joint" type="fixed">
    <parent link="wam/palm_yaw_link"/>
    <child link="wam/wrist_palm_link"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="bhand/palm_link">
    <collision name="palm_body">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
    </collision>
    <visual name="palm_body">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
    </visual>
  </link>
  <joint name="bhand/palm_fixed_joint" type="fixed">
    <parent link="wam/wrist_palm_link"/>
    <child link="bhand/palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="bhand/tool_link"/>
  <joint name="bhand/tool_fixed_joint" type="fixed">
    <parent link="bhand/palm_link"/>
    <child link="bhand/tool_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="bhand/finger_1/prox_link"/>
  <joint name="bhand/finger_1/prox_joint" type="revolute">
    <parent link="bhand/palm_link"/>
    <child link="bhand/finger_1/prox_link"/>
    <origin xyz="0 0.025 0.08" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="3.141592653589793" effort="5" velocity="1"/>
  </joint>
  <link name="bhand/finger_1/med_link">
    <collision name="f1_prox_body">
      <origin xyz="-0.001 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.07"/></geometry>
    </collision>
    <visual name="f1_prox_body">
      <origin xyz="-0.001 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.07"/></geometry>
    </visual>
    <collision name="f1_prox_pad">
      <origin xyz="0.009 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.07"/></geometry>
    </collision>
    <visual name="f1_prox_pad">
      <origin xyz="0.009 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.07"/></geometry>
    </visual>
  </link>
  <link name="bhand/finger_1/dist_link">
    <collision name="f1_dist_body">
      <origin xyz="-0.001 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.016 0.02 0.05"/></geometry>
    </collision>
    <visual name="f1_dist_body">
      <origin xyz="-0.001 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.016 0.02 0.05"/></geometry>
    </visual>
    <collision name="f1_dist_pad">
      <origin xyz="0.008 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.05"/></geometry>
    </collision>
    <visual name="f1_dist_pad">
      <origin xyz="0.008 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.05"/></geometry>
    </visual>
    <collision name="f1_tip">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.005"/></geometry>
    </collision>
    <visual name="f1_tip">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.005"/></geometry>
    </visual>
  </link>
  <joint name="bhand/finger_1/med_joint" type="revolute">
    <parent link="bhand/finger_1/prox_link"/>
    <child link="bhand/finger_1/med_link"/>
    <origin xyz="-0.05 0 0.012" rpy="0 -1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.443460952792061" effort="5" velocity="1"/>
  </joint>
  <joint name="bhand/finger_1/dist_joint" type="revolute">
    <parent link="bhand/finger_1/med_link"/>
    <child link="bhand/finger_1/dist_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.7330382858376184" upper="1.5475252701016387" effort="5" velocity="1"/>
    <mimic joint="bhand/finger_1/med_joint" multiplier="0.3333333333333333" offset="0.7330382858376184"/>
  </joint>
  <link name="bhand/finger_2/prox_link"/>
  <joint name="bhand/finger_2/prox_joint" type="revolute">
    <parent link="bhand/palm_link"/>
    <child link="bhand/finger_2/prox_link"/>
    <origin xyz="0 -0.025 0.08" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="3.141592653589793" effort="5" velocity="1"/>
    <mimic joint="bhand/finger_1/prox_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="bhand/finger_2/med_link">
    <collision name="f2_prox_body">
      <origin xyz="-0.001 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.07"/></geometry>
    </collision>
    <visual name="f2_prox_body">
      <origin xyz="-0.001 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.07"/></geometry>
    </visual>
    <collision name="f2_prox_pad">
      <origin xyz="0.009 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.07"/></geometry>
    </collision>
    <visual name="f2_prox_pad">
      <origin xyz="0.009 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.07"/></geometry>
    </visual>
  </link>
  <link name="bhand/finger_2/dist_link">
    <collision name="f2_dist_body">
      <origin xyz="-0.001 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.016 0.02 0.05"/></geometry>
    </collision>
    <visual name="f2_dist_body">
      <origin xyz="-0.001 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.016 0.02 0.05"/></geometry>
    </visual>
    <collision name="f2_dist_pad">
      <origin xyz="0.008 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.05"/></geometry>
    </collision>
    <visual name="f2_dist_pad">
      <origin xyz="0.008 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.05"/></geometry>
    </visual>
    <collision name="f2_tip">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.005"/></geometry>
    </collision>
    <visual name="f2_tip">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.005"/></geometry>
    </visual>
  </link>
  <joint name="bhand/finger_2/med_joint" type="revolute">
    <parent link="bhand/finger_2/prox_link"/>
    <child link="bhand/finger_2/med_link"/>
    <origin xyz="-0.05 0 0.012" rpy="0 -1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.443460952792061" effort="5" velocity="1"/>
  </joint>
  <joint name="bhand/finger_2/dist_joint" type="revolute">
    <parent link="bhand/finger_2/med_link"/>
    <child link="bhand/finger_2/dist_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.7330382858376184" upper="1.5475252701016387" effort="5" velocity="1"/>
    <mimic joint="bhand/finger_2/med_joint" multiplier="0.3333333333333333" offset="0.7330382858376184"/>
  </joint>
  <link name="bhand/finger_3/prox_link"/>
  <joint name="bhand/finger_3/prox_fixed_joint" type="fixed">
    <parent link="bhand/palm_link"/>
    <child link="bhand/finger_3/prox_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="bhand/finger_3/med_link">
    <collision name="f3_prox_body">
      <origin xyz="-0.001 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.07"/></geometry>
    </collision>
    <visual name="f3_prox_body">
      <origin xyz="-0.001 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.07"/></geometry>
    </visual>
    <collision name="f3_prox_pad">
      <origin xyz="0.009 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.07"/></geometry>
    </collision>
    <visual name="f3_prox_pad">
      <origin xyz="0.009 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.07"/></geometry>
    </visual>
  </link>
  <link name="bhand/finger_3/dist_link">
    <collision name="f3_dist_body">
      <origin xyz="-0.001 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.016 0.02 0.05"/></geometry>
    </collision>
    <visual name="f3_dist_body">
      <origin xyz="-0.001 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.016 0.02 0.05"/></geometry>
    </visual>
    <collision name="f3_dist_pad">
      <origin xyz="0.008 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.05"/></geometry>
    </collision>
    <visual name="f3_dist_pad">
      <origin xyz="0.008 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.002 0.02 0.05"/></geometry>
    </visual>
    <collision name="f3_tip">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.005"/></geometry>
    </collision>
    <visual name="f3_tip">
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><box size="0.018 0.02 0.005"/></geometry>
    </visual>
  </link>
  <joint name="bhand/finger_3/med_joint" type="revolute">
    <parent link="bhand/finger_3/prox_link"/>
    <child link="bhand/finger_3/med_link"/>
    <origin xyz="-0.05 0 0.012" rpy="0 -1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.443460952792061" effort="5" velocity="1"/>
  </joint>
  <joint name="bhand/finger_3/dist_joint" type="revolute">
    <parent link="bhand/finger_3/med_link"/>
    <child link="bhand/finger_3/dist_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.7330382858376184" upper="1.5475252701016387" effort="5" velocity="1"/>
    <mimic joint="bhand/finger_3/med_joint" multiplier="0.3333333333333333" offset="0.7330382858376184"/>
  </joint>
</robot>
