<?xml version="1.0"?>
<!--
  The Jexo exoskeleton of pcrc's simulator (pcrc_nodes/core/jexo/pointing.py), as a URDF, so pcrc
  view derives its frames through Pinocchio as it does the UR-10's. It is the simulator's
  pointing model, exactly (tests/view/test_jexo.py checks every number against the simulator):

  * `wall` is the wall frame of jexo/laser/pose (x right, y up, z out of the wall toward the
    operator); `jexo_aim` is the point of the wall the shoulder faces (the simulator's AIM0).
  * `jexo_standoff` (prismatic, along z) puts the shoulder the stand-off s away from the wall.
    It is not in joint_states: the simulator's elbow sets the stand-off (the reach of the two-link
    arm equals s), so pcrc view fills it from jexo_elbow: s = sqrt(U^2 + F^2 + 2 U F cos(elbow)).
  * `jexo_shoulder_pan` turns about the vertical (-y: a positive pan aims right), then
    `jexo_shoulder_tilt` about the panned horizontal axis (a positive tilt aims up). The laser
    beam (`jexo_laser`, its z axis) leaves the shoulder along the pointing direction.
  * The arm is drawn in the beam's vertical plane: the upper arm (U = 0.30 m) hangs e/2 below the
    beam (`jexo_upper_arm_offset`, a mimic of the elbow with multiplier -0.5), the forearm
    (F = 0.30 m) bends by e at `jexo_elbow`, so with U = F the hand lies on the beam, s from the
    shoulder. The laser point is where the beam meets the wall (z = 0).
-->
<robot name="jexo">
  <link name="wall"/>
  <link name="jexo_aim"/>
  <link name="jexo_shoulder"/>
  <link name="jexo_pan_link"/>
  <link name="jexo_tilt_link"/>
  <link name="jexo_laser"/>
  <link name="jexo_upper_arm"/>
  <link name="jexo_forearm"/>
  <link name="jexo_hand"/>

  <joint name="jexo_mount" type="fixed">
    <parent link="wall"/>
    <child link="jexo_aim"/>
    <origin xyz="0.5 -0.36 0" rpy="0 0 0"/>
  </joint>
  <joint name="jexo_standoff" type="prismatic">
    <parent link="jexo_aim"/>
    <child link="jexo_shoulder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.6" effort="0" velocity="1"/>
  </joint>
  <joint name="jexo_shoulder_pan" type="revolute">
    <parent link="jexo_shoulder"/>
    <child link="jexo_pan_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="0" velocity="3"/>
  </joint>
  <joint name="jexo_shoulder_tilt" type="revolute">
    <parent link="jexo_pan_link"/>
    <child link="jexo_tilt_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="0" velocity="3"/>
  </joint>
  <joint name="jexo_beam" type="fixed">
    <parent link="jexo_tilt_link"/>
    <child link="jexo_laser"/>
    <origin xyz="0 0 0" rpy="3.141592653589793 0 0"/>
  </joint>
  <joint name="jexo_upper_arm_offset" type="revolute">
    <parent link="jexo_tilt_link"/>
    <child link="jexo_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5707963267948966" upper="0" effort="0" velocity="3"/>
    <mimic joint="jexo_elbow" multiplier="-0.5" offset="0"/>
  </joint>
  <joint name="jexo_elbow" type="revolute">
    <parent link="jexo_upper_arm"/>
    <child link="jexo_forearm"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="3.141592653589793" effort="0" velocity="3"/>
  </joint>
  <joint name="jexo_wrist" type="fixed">
    <parent link="jexo_forearm"/>
    <child link="jexo_hand"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/>
  </joint>
</robot>
