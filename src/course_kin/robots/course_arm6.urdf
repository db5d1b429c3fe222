<?xml version="1.0"?>
<!-- course_arm6: a small six-axis arm designed for this course (not a vendor's robot), under the
     course's licence (MIT). Kinematics only: every joint frame parallel to the base at q = 0,
     J1 about z, J2 and J3 about y (shoulder and elbow), J4 about the forearm (x), J5 about y,
     J6 about the flange's axis (x), then the tool0 frame with its z out of the flange.
     Lengths in metres, angles in radians, as URDF has them. -->
<robot name="course_arm6">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="100" velocity="3"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.05 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7453292519943295" upper="2.356194490192345" effort="100" velocity="3"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.6179938779914944" effort="60" velocity="3"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.25 0 0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.3161255787892263" upper="3.3161255787892263" effort="20" velocity="6"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="20" velocity="6"/>
  </joint>
  <joint name="joint_6" type="continuous">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="link_6-tool0" type="fixed">
    <parent link="link_6"/><child link="tool0"/>
    <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
