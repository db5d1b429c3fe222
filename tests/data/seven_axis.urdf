<?xml version="1.0"?>
<!-- A seven-axis light-weight arm of the 14 kg class, written for the course's tests: every joint
     turns about its own z, the joint frames turned by a quarter turn each (rpy written as
     floats of pi/2 and pi, as such files do), a media flange and a tool point. -->
<robot name="seven_axis">
  <link name="link_0"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="link_7"/>
  <link name="media_flange"/>
  <link name="tcp"/>
  <joint name="joint_a1" type="revolute">
    <parent link="link_0"/><child link="link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.48"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.48"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.75"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.31"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.27"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.36"/>
  </joint>
  <joint name="joint_a7" type="revolute">
    <parent link="link_6"/><child link="link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.36"/>
  </joint>
  <joint name="joint_a7-flange" type="fixed">
    <parent link="link_7"/><child link="media_flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <joint name="flange-tcp" type="fixed">
    <parent link="media_flange"/><child link="tcp"/>
    <origin xyz="0 0.03 0.126" rpy="0 0 -0.39269908169872414"/>
  </joint>
</robot>
