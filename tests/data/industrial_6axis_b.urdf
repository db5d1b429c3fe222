<?xml version="1.0"?>
<!-- A six-axis industrial arm of the 20 kg class, written for the course's tests in the style
     where every joint turns about its own z and the joint frames are turned by rpy (as a DH
     table becomes a URDF), hung from a ceiling (the base turned over) and with a tool frame. -->
<robot name="industrial_6axis_b">
  <link name="world"/>
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="tool0"/>
  <link name="camera_mount"/>
  <joint name="world-base" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0.5 -0.25 2.2" rpy="3.141592653589793 0 0.2617993877991494"/>
  </joint>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.525" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="100" velocity="3.4"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.15 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453" upper="2.7053" effort="100" velocity="3.1"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0.79 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8274" upper="4.6251" effort="100" velocity="3.4"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.15 0.0 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.4907" upper="3.4907" effort="40" velocity="6.1"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.86" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4435" upper="2.4435" effort="40" velocity="6.1"/>
  </joint>
  <joint name="joint_6" type="continuous">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0.012 -0.004 0.1225" rpy="0.1 -0.05 0.3"/>
  </joint>
  <joint name="link_3-camera" type="fixed">
    <parent link="link_3"/>
    <child link="camera_mount"/>
    <origin xyz="0.2 0 0.1" rpy="0 0.5 0"/>
  </joint>
</robot>
