<?xml version="1.0"?>
<!--
  The paper's 1-DOF planar system (Love, Jansen, Pin, Fig. 3 and Eq. 19): a massless link of
  length L1 = 1 m pivoting on the deck, carrying at its tip a mass M with rotary inertia I1z.
  M and I1z are the payload: load_arm adds them at link 'tip' (parameters payload_mass and
  payload_inertia; I1z is the payload's inertia about the joint axis, the tip frame's y).

  The paper's plane (x_s surge, y_s heave up) is the world x-z plane here, so the joint turns
  about -y: with q1 > 0 the link rises from the bow direction toward up, as the paper's theta_1
  does. The paper's pitch theta_p is the rotation in that plane, i.e. minus the world pitch
  (world pitch is about +y, bow down).
  Limits are generous (a test article, not a machine): +-pi, 1e5 N m, 20 rad/s.
-->
<robot name="planar_1dof">
  <link name="deck"/>

  <joint name="joint1" type="revolute">
    <parent link="deck"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100000" velocity="20.0"/>
  </joint>
  <link name="link1"/>

  <joint name="tip_joint" type="fixed">
    <parent link="link1"/>
    <child link="tip"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
