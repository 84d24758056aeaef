<?xml version="1.0"?>
<!-- A test arm with mimic joints: a parallel-link elbow (j3 follows j2, multiplier -1, offset
     0.2), a wrist that follows the shoulder at half speed (j5 = 0.5 j1 - 0.1), and a slide
     gripper whose second finger follows the first (multiplier 1). Part of swarmik
     (MIT OR Apache-2.0). -->
<robot name="mimic_arm">
  <link name="base"/> <link name="l1"/> <link name="l2"/> <link name="l3"/> <link name="l4"/>
  <link name="l5"/> <link name="tool"/> <link name="finger_a"/> <link name="finger_b"/>
  <joint name="j1" type="revolute">
    <parent link="base"/> <child link="l1"/> <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/> <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/> <child link="l2"/> <origin xyz="0.05 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/> <limit lower="-1.8" upper="1.8" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/> <child link="l3"/> <origin xyz="0.4 0 0" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/> <limit lower="-1.5" upper="1.9" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="-1" offset="0.2"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/> <child link="l4"/> <origin xyz="0.35 0.02 0" rpy="0 0.4 0"/>
    <axis xyz="0 1 0.2"/> <limit lower="-2.0" upper="2.0" effort="1" velocity="1"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l4"/> <child link="l5"/> <origin xyz="0.1 0 0.05" rpy="-0.3 0 0.2"/>
    <axis xyz="1 0 0"/> <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="0.5" offset="-0.1"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="l5"/> <child link="tool"/> <origin xyz="0.08 0 0" rpy="0 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/> <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="fa" type="prismatic">
    <parent link="tool"/> <child link="finger_a"/> <origin xyz="0 0.01 0.05"/>
    <axis xyz="0 1 0"/> <limit lower="0" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <joint name="fb" type="prismatic">
    <parent link="tool"/> <child link="finger_b"/> <origin xyz="0 -0.01 0.05" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 1 0"/> <limit lower="0" upper="0.04" effort="1" velocity="1"/>
    <mimic joint="fa"/>
  </joint>
</robot>
