<?xml version="1.0"?>
<!-- A seven-axis research arm with a two-finger hand, written for the course's tests from the
     published Denavit-Hartenberg numbers of such an arm (d1 = 0.333, d3 = 0.316, a4 = 0.0825,
     a5 = -0.0825, d5 = 0.384, a7 = 0.088, flange 0.107 m): a tree, the hand's second finger
     mimicking the first (off the chain to the hand's tool point), geometry left out. -->
<robot name="arm_with_hand">
  <link name="arm_link0"/>
  <link name="arm_link1"/>
  <link name="arm_link2"/>
  <link name="arm_link3"/>
  <link name="arm_link4"/>
  <link name="arm_link5"/>
  <link name="arm_link6"/>
  <link name="arm_link7"/>
  <link name="arm_link8"/>
  <link name="hand"/>
  <link name="hand_tcp"/>
  <link name="leftfinger"/>
  <link name="rightfinger"/>
  <joint name="arm_joint1" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 0.333"/>
    <parent link="arm_link0"/><child link="arm_link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.1750"/>
  </joint>
  <joint name="arm_joint2" type="revolute">
    <origin rpy="-1.5707963267948966 0 0" xyz="0 0 0"/>
    <parent link="arm_link1"/><child link="arm_link2"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-1.7628" upper="1.7628" velocity="2.1750"/>
  </joint>
  <joint name="arm_joint3" type="revolute">
    <origin rpy="1.5707963267948966 0 0" xyz="0 -0.316 0"/>
    <parent link="arm_link2"/><child link="arm_link3"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-2.8973" upper="2.8973" velocity="2.1750"/>
  </joint>
  <joint name="arm_joint4" type="revolute">
    <origin rpy="1.5707963267948966 0 0" xyz="0.0825 0 0"/>
    <parent link="arm_link3"/><child link="arm_link4"/>
    <axis xyz="0 0 1"/>
    <limit effort="87" lower="-3.0718" upper="-0.0698" velocity="2.1750"/>
  </joint>
  <joint name="arm_joint5" type="revolute">
    <origin rpy="-1.5707963267948966 0 0" xyz="-0.0825 0.384 0"/>
    <parent link="arm_link4"/><child link="arm_link5"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-2.8973" upper="2.8973" velocity="2.6100"/>
  </joint>
  <joint name="arm_joint6" type="revolute">
    <origin rpy="1.5707963267948966 0 0" xyz="0 0 0"/>
    <parent link="arm_link5"/><child link="arm_link6"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-0.0175" upper="3.7525" velocity="2.6100"/>
  </joint>
  <joint name="arm_joint7" type="revolute">
    <origin rpy="1.5707963267948966 0 0" xyz="0.088 0 0"/>
    <parent link="arm_link6"/><child link="arm_link7"/>
    <axis xyz="0 0 1"/>
    <limit effort="12" lower="-2.8973" upper="2.8973" velocity="2.6100"/>
  </joint>
  <joint name="arm_joint8" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0.107"/>
    <parent link="arm_link7"/><child link="arm_link8"/>
  </joint>
  <joint name="arm_hand_joint" type="fixed">
    <parent link="arm_link8"/><child link="hand"/>
    <origin rpy="0 0 -0.7853981633974483" xyz="0 0 0"/>
  </joint>
  <joint name="hand_tcp_joint" type="fixed">
    <parent link="hand"/><child link="hand_tcp"/>
    <origin rpy="0 0 0" xyz="0 0 0.1034"/>
  </joint>
  <joint name="finger_joint1" type="prismatic">
    <parent link="hand"/><child link="leftfinger"/>
    <origin rpy="0 0 0" xyz="0 0 0.0584"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
  </joint>
  <joint name="finger_joint2" type="prismatic">
    <parent link="hand"/><child link="rightfinger"/>
    <origin rpy="0 0 0" xyz="0 0 0.0584"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
    <mimic joint="finger_joint1"/>
  </joint>
</robot>
