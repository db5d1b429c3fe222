<?xml version="1.0"?>
<!-- A six-axis painting arm on a linear track, written for the course's tests: the track slides
     along x (a prismatic joint, mm limits), the arm's wrist is oblique (its fourth and sixth axes
     tilted 60 degrees, given as non-unit vectors), its first axis written as "0 0 2". -->
<robot name="industrial_on_track">
  <link name="floor"/>
  <link name="carriage"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="spray_tcp"/>
  <joint name="track" type="prismatic">
    <parent link="floor"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="3.5" effort="1000" velocity="1.0"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="carriage"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 0 2"/>
    <limit lower="-2.618" upper="2.618" effort="100" velocity="2.0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.1 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="1.9" effort="100" velocity="2.0"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.9" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.3" upper="2.2" effort="100" velocity="2.0"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.95 0 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.0" upper="3.0" effort="30" velocity="4.0"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
    <axis xyz="0.5 0 0.8660254037844386"/>
    <limit lower="-6.0" upper="6.0" effort="30" velocity="4.0"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.08 0 -0.03" rpy="0 0 0"/>
    <axis xyz="1 0.0 -1.7320508075688772"/>
    <limit lower="-6.0" upper="6.0" effort="30" velocity="4.0"/>
  </joint>
  <joint name="j6-tcp" type="fixed">
    <parent link="link_6"/>
    <child link="spray_tcp"/>
    <origin xyz="0.2 0 0" rpy="0 0.7853981633974483 0"/>
  </joint>
</robot>
