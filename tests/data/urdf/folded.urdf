<?xml version="1.0"?>
<!--
  Test fixture for tests/test_urdf.py: a small tree, kinematics and collision shapes only.

  Main branch, root to tip: world -(fixed mount)- base_plate -(revolute shoulder)- upper
  -(fixed upper_fix)- upper_ext -(continuous elbow, oblique axis)- fore -(prismatic slide)- slider
  -(fixed slider_fix_a)- mid_a -(fixed slider_fix_b)- mid_b -(revolute wrist)- hand
  -(fixed flange_fix)- flange -(fixed tool_fix)- tool_tip.
  Side branch: upper -(fixed side_mount)- side_arm -(revolute side_joint)- side_hand.

  Fixed joints sit before the first moving joint, between moving joints (one and two in a row)
  and after the last one; every fixed transform has a rotation. Collision shapes: spheres and
  cylinders (some on links reached through fixed joints), a box beside a cylinder (slider), a
  link with a box only (fore), shapes on the root and on the link fixed to it (static), and on
  the side branch.
-->
<robot name="folded">
  <link name="world">
    <collision>
      <origin xyz="0 0 0.05"/>
      <geometry><sphere radius="0.2"/></geometry>
    </collision>
  </link>

  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base_plate"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.1 0.2 -0.3"/>
  </joint>
  <link name="base_plate">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0.5"/>
      <geometry><cylinder radius="0.15" length="0.04"/></geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base_plate"/>
    <child link="upper"/>
    <origin xyz="0 0 0.25" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.0" velocity="1.5" effort="10"/>
  </joint>
  <link name="upper">
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.05" rpy="0.3 -0.2 0.1"/>
      <geometry><cylinder radius="0.07" length="0.1"/></geometry>
    </collision>
  </link>

  <joint name="upper_fix" type="fixed">
    <parent link="upper"/>
    <child link="upper_ext"/>
    <origin xyz="0.3 0 0" rpy="0.5 -0.2 0.1"/>
  </joint>
  <link name="upper_ext">
    <collision>
      <origin xyz="0.01 0.02 -0.03" rpy="1 2 3"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <joint name="elbow" type="continuous">
    <parent link="upper_ext"/>
    <child link="fore"/>
    <origin xyz="0 0.05 0.1" rpy="-0.3 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit effort="5" velocity="2.5"/>
  </joint>
  <link name="fore">
    <collision>
      <origin xyz="0.1 0 0"/>
      <geometry><box size="0.2 0.05 0.05"/></geometry>
    </collision>
  </link>

  <joint name="slide" type="prismatic">
    <parent link="fore"/>
    <child link="slider"/>
    <origin xyz="0.2 0 0" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.3" velocity="0" effort="50"/>
  </joint>
  <link name="slider">
    <collision>
      <origin xyz="-0.05 0 0" rpy="0 -1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
    </collision>
    <collision>
      <geometry><box size="0.05 0.05 0.05"/></geometry>
    </collision>
  </link>

  <joint name="slider_fix_a" type="fixed">
    <parent link="slider"/>
    <child link="mid_a"/>
    <origin xyz="0.05 0 0" rpy="0.2 0 0"/>
  </joint>
  <link name="mid_a"/>

  <joint name="slider_fix_b" type="fixed">
    <parent link="mid_a"/>
    <child link="mid_b"/>
    <origin xyz="0 0 0.04" rpy="0 0 -0.7"/>
  </joint>
  <link name="mid_b">
    <collision>
      <origin xyz="0.02 0 0" rpy="0.4 0.5 0.6"/>
      <geometry><cylinder radius="0.03" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="wrist" type="revolute">
    <parent link="mid_b"/>
    <child link="hand"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.0" upper="1.0" velocity="3.0" effort="2"/>
  </joint>
  <link name="hand">
    <collision>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.035" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="flange_fix" type="fixed">
    <parent link="hand"/>
    <child link="flange"/>
    <origin xyz="0 0 0.08" rpy="0 1.2 0"/>
  </joint>
  <link name="flange">
    <collision>
      <origin xyz="0 0.01 0.02"/>
      <geometry><sphere radius="0.025"/></geometry>
    </collision>
  </link>

  <joint name="tool_fix" type="fixed">
    <parent link="flange"/>
    <child link="tool_tip"/>
    <origin xyz="0.02 0 0.05" rpy="0.3 0.2 0.1"/>
  </joint>
  <link name="tool_tip"/>

  <joint name="side_mount" type="fixed">
    <parent link="upper"/>
    <child link="side_arm"/>
    <origin xyz="0 0.2 0" rpy="0 0 1.0"/>
  </joint>
  <link name="side_arm">
    <collision>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <joint name="side_joint" type="revolute">
    <parent link="side_arm"/>
    <child link="side_hand"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <link name="side_hand">
    <collision>
      <origin xyz="0.05 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
</robot>
