<?xml version="1.0" encoding="utf-8"?>
<!-- A six-axis industrial arm of the 6 kg class, written for the course's tests: a vendor's
     style of description (joint frames parallel to the base at zero, axes with signs as the
     controller counts them, a flange and a tool0 frame). Visual and collision meshes left out. -->
<robot name="industrial_6axis_a">
  <link name="base_link">
    <inertial><mass value="20.0"/><origin xyz="0 0 0.1"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial>
    <visual><geometry><mesh filename="package://arm_support/meshes/base_link.stl"/></geometry></visual>
  </link>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="joint_a1" type="revolute">
    <origin xyz="0 0 0.400" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 -1"/>
    <limit effort="0" lower="-2.9670597283903604" upper="2.9670597283903604" velocity="6.28"/>
  </joint>
  <joint name="joint_a2" type="revolute">
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit effort="0" lower="-3.3161255787892263" upper="0.7853981633974483" velocity="5.24"/>
  </joint>
  <joint name="joint_a3" type="revolute">
    <origin xyz="0.455 0 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 1 0"/>
    <limit effort="0" lower="-2.0943951023931953" upper="2.7227136331111539" velocity="6.28"/>
  </joint>
  <joint name="joint_a4" type="revolute">
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="-1 0 0"/>
    <limit effort="0" lower="-3.2288591161895095" upper="3.2288591161895095" velocity="6.28"/>
  </joint>
  <joint name="joint_a5" type="revolute">
    <origin xyz="0.420 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 1 0"/>
    <limit effort="0" lower="-2.0943951023931953" upper="2.0943951023931953" velocity="6.28"/>
  </joint>
  <joint name="joint_a6" type="revolute">
    <origin xyz="0.080 0 0" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="-1 0 0"/>
    <limit effort="0" lower="-6.1086523819801535" upper="6.1086523819801535" velocity="7.85"/>
  </joint>
  <joint name="link_6-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
</robot>
