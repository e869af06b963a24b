<?xml version="1.0"?>
<!--
  Franka Emika Panda arm (without hand), kinematics only.

  Kinematics and limits: Franka's published documentation (robot and interface specifications:
  the modified Denavit-Hartenberg table d1 = 0.333, d3 = 0.316, a4 = 0.0825, a5 = -0.0825,
  d5 = 0.384, a7 = 0.088, flange d = 0.107 m, and the datasheet's joint position and velocity
  limits and nominal torques). Frame i is Franka's DH frame i; panda_link8 is the flange frame,
  0.107 m along z of panda_link7 with no rotation.

  Collision shapes are approximate envelopes (cylinders read as capsules, and spheres), sized a
  little generously from the arm's outer dimensions (link housings about 0.11 m across) and
  checked to contain Franka's published visual meshes with a few mm to spare; they are not the
  manufacturer's geometry. No meshes, no visuals, no inertials.
-->
<robot name="panda">
  <link name="panda_link0">
    <collision>
      <origin xyz="-0.045 0 0.06" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.11" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link1">
    <!-- column from the base up to the shoulder -->
    <collision>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
    </collision>
    <!-- joint 2 housing, along the joint 2 axis (y of this frame) -->
    <collision>
      <origin xyz="0 -0.04 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link2">
    <!-- upper arm, from the shoulder to joint 3's origin (0, -0.316, 0) -->
    <collision>
      <origin xyz="0 -0.158 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.316"/></geometry>
    </collision>
    <!-- joint 2 housing, along the joint 2 axis (z) -->
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link3">
    <!-- top of the upper arm, on the joint 3 axis -->
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.1"/></geometry>
    </collision>
    <!-- out to the elbow, joint 4's origin (0.0825, 0, 0) -->
    <collision>
      <origin xyz="0.04125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.075" length="0.0825"/></geometry>
    </collision>
    <!-- joint 4 housing, along the joint 4 axis (-y of this frame) -->
    <collision>
      <origin xyz="0.0825 0.03 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>
  <link name="panda_link4">
    <!-- joint 4 housing, along the joint 4 axis (z) -->
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.06"/></geometry>
    </collision>
    <!-- from the elbow back to the joint 5 axis: (0, 0, 0) to (-0.0825, 0.07, 0) -->
    <collision>
      <origin xyz="-0.04125 0.035 0" rpy="0 1.5707963267948966 2.438"/>
      <geometry><cylinder radius="0.075" length="0.1082"/></geometry>
    </collision>
    <!-- forearm on the joint 5 axis, up to joint 5's origin (-0.0825, 0.384, 0) -->
    <collision>
      <origin xyz="-0.0825 0.227 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.314"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <link name="panda_link5">
    <!-- forearm, on the joint 5 axis (z) -->
    <collision>
      <origin xyz="0 0 -0.1125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.225"/></geometry>
    </collision>
    <!-- the forearm's back, offset along +y, up to the wrist -->
    <collision>
      <origin xyz="0 0.08 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.2"/></geometry>
    </collision>
    <!-- wrist support around the joint 6 axis (-y of this frame) -->
    <collision>
      <origin xyz="0 0.07 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>
  <link name="panda_link6">
    <!-- wrist head, from the joint 6 axis out to joint 7's origin (0.088, 0, 0) -->
    <collision>
      <origin xyz="0.044 0.015 0.006" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.085" length="0.088"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <link name="panda_link7">
    <!-- from joint 7's origin to the flange, on the joint 7 axis (z) -->
    <collision>
      <origin xyz="0 0 0.0535" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.107"/></geometry>
    </collision>
    <!-- the flange's side bulge -->
    <collision>
      <origin xyz="0.045 0.045 0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="panda_link8"/>
</robot>
