<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820, kinematics only.

  Kinematics and limits: KUKA's published specifications for the LBR iiwa 14 R820 (axis
  dimensions 0.36 m from the base to the A2 axis, 0.42 m from A2 to A4, 0.40 m from A4 to A6 and
  0.126 m from A6 to the flange, all axes in one line when the arm is stretched; axis ranges
  +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg; maximum speeds 85, 85, 100, 75, 130, 135,
  135 deg/s; maximum torques 320, 320, 176, 176, 110, 40, 40 N m). The zero configuration is the
  arm straight up; axes alternate z / y, with A4 turning about -y as in the ROS-Industrial
  description (so that the same joint angles give the same pose there). Every link frame
  has the world's orientation at zero; iiwa_link_ee is the flange frame, 0.126 m along z of
  iiwa_link_7 with no rotation.

  Collision shapes are approximate envelopes (cylinders read as capsules, and spheres), sized a
  little generously from the arm's outer dimensions (housings about 0.14 to 0.17 m across) and
  checked to contain the published ROS-Industrial visual meshes with a few mm to spare; they are
  not the manufacturer's geometry. No meshes, no visuals, no inertials.
-->
<robot name="iiwa14">
  <link name="iiwa_link_0">
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.13" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.48352986419518" effort="320"/>
  </joint>
  <link name="iiwa_link_1">
    <!-- column on the A1 axis, up towards the A2 axis at z = 0.36 -->
    <collision>
      <origin xyz="0 0 0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.22"/></geometry>
    </collision>
    <!-- A2 housing on the -y side, along the A2 axis: (0, 0, 0.36) to (0, -0.055, 0.36) -->
    <collision>
      <origin xyz="0 -0.0275 0.36" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.055"/></geometry>
    </collision>
    <!-- the slanted side under the A2 housing: (0, -0.02, 0.2) to (0, -0.04, 0.36) -->
    <collision>
      <origin xyz="0 -0.03 0.28" rpy="0.1244 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1612"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.48352986419518" effort="320"/>
  </joint>
  <link name="iiwa_link_2">
    <!-- A2 housing on the +y side, along the A2 axis: (0, 0, 0) to (0, 0.055, 0) -->
    <collision>
      <origin xyz="0 0.0275 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.055"/></geometry>
    </collision>
    <!-- the slanted side above it: (0, 0.045, 0) to (0, 0.02, 0.12) -->
    <collision>
      <origin xyz="0 0.0325 0.06" rpy="0.2054 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1226"/></geometry>
    </collision>
    <!-- lower upper arm, on the A3 axis -->
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="1.74532925199433" effort="176"/>
  </joint>
  <link name="iiwa_link_3">
    <!-- upper arm on the A3 axis, from the A2 axis up to the A4 axis at z = 0.42 -->
    <collision>
      <origin xyz="0 0 0.21" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.42"/></geometry>
    </collision>
    <!-- A4 housing on the +y side, slanted: (0, 0.01, 0.3) to (0, 0.045, 0.42) -->
    <collision>
      <origin xyz="0 0.0275 0.36" rpy="-0.2838 0 0"/>
      <geometry><cylinder radius="0.08" length="0.125"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.42" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="1.30899693899575" effort="176"/>
  </joint>
  <link name="iiwa_link_4">
    <!-- A4 housing on the -y side, slanted: (0, -0.045, 0) to (0, -0.01, 0.12) -->
    <collision>
      <origin xyz="0 -0.0275 0.06" rpy="-0.2838 0 0"/>
      <geometry><cylinder radius="0.08" length="0.125"/></geometry>
    </collision>
    <!-- lower forearm, on the A5 axis -->
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.19"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" velocity="2.26892802759263" effort="110"/>
  </joint>
  <link name="iiwa_link_5">
    <!-- forearm on the A5 axis, from the A4 axis up to the A6 axis at z = 0.40 -->
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.4"/></geometry>
    </collision>
    <!-- wrist fork on the -y side -->
    <collision>
      <origin xyz="0 -0.075 0.34" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023932" upper="2.0943951023932" velocity="2.35619449019234" effort="40"/>
  </joint>
  <link name="iiwa_link_6">
    <!-- wrist housing around the A6 axis -->
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099008" upper="3.05432619099008" velocity="2.35619449019234" effort="40"/>
  </joint>
  <link name="iiwa_link_7">
    <!-- from the A6 axis to the flange, on the A7 axis -->
    <collision>
      <origin xyz="0 0 0.063" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.126"/></geometry>
    </collision>
  </link>

  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
  <link name="iiwa_link_ee"/>
</robot>
