<?xml version="1.0"?>
<!--
  The paper's 3-DOF strength-amplifying machine (Love, Jansen, Pin, Fig. 4 and Appendix A):
  slew about the deck vertical, shoulder and elbow about parallel horizontal axes.

  Kinematics follow Appendix A's Denavit-Hartenberg chain (Eq. 6, H = Rz(theta) Tz(d) Tx(a) Rx(alpha)):
    slew      theta = q1,        d = 0.9 m, a = -L1 = -0.25 m, alpha = pi/2
    shoulder  theta = q2 + pi/2, d = 0,     a = L2  =  1.5 m,  alpha = 0
    elbow     theta = q3 - pi/2, d = 0,     a = L3  =  1.5 m,  alpha = 0
    tip       0.35 m below the forearm end (the gripper holding the payload)
  At q = 0 the boom is vertical and the forearm horizontal, pointing to the bow (deck x).
  Positive shoulder angle tilts the boom aft; positive q2 + q3 raises the forearm.
  Each URDF link frame is the DH frame i-1 turned by its joint angle; every joint
  origin below is the constant DH part Rz(offset) Tz(d) Tx(a) Rx(alpha) of the previous joint.
  Reach: the tip is 2.75 m from the slew axis with boom and forearm level (2-3 m, Fig. 4 scale).

  ASSUMPTIONS (the paper gives no numbers; chosen for a hydraulic munitions handler of the
  NGMH class lifting 500 lb stores, ref. [5] of the paper):
    turret   350 kg, centre of mass on the slew axis 0.45 m above the deck, a 0.4 m radius
             0.9 m column: Izz = m r^2 / 2 = 28, Ixx = Iyy = m (3 r^2 + h^2) / 12 = 37.6 kg m^2
    boom     150 kg steel box 1.5 m x 0.2 m x 0.2 m with its cylinder, centre of mass 0.7 m from
             the shoulder: 28.6 kg m^2 transverse, 1.0 kg m^2 about its length
    forearm  100 kg box 1.5 m x 0.15 m x 0.15 m, centre of mass 0.6 m from the elbow:
             18.9375 kg m^2 transverse, 0.375 kg m^2 about its length
    limits   effort: slew 6 kN m, shoulder 25 kN m, elbow 12 kN m (the static shoulder load at
             full reach with 226.8 kg is about 10 kN m, ship motion adds); speed 2 rad/s on every
             joint (a safety bound: above it the simulator stops); angles inside the
             mechanical stops of such a machine.
  The payload (default 500 lb = 226.8 kg, a point mass as in Appendix A) is not in this file:
  load_arm adds it at link 'tip' as a fixed body with the configured mass and inertia.
-->
<robot name="strength_amplifier_3dof">
  <link name="deck"/>

  <joint name="slew" type="revolute">
    <parent link="deck"/>
    <child link="turret"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="6000" velocity="2.0"/>
  </joint>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 0.45" rpy="0 0 0"/>
      <mass value="350"/>
      <inertia ixx="37.6" ixy="0" ixz="0" iyy="37.6" iyz="0" izz="28"/>
    </inertial>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="boom"/>
    <origin xyz="-0.25 0 0.9" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4" upper="0.8" effort="25000" velocity="2.0"/>
  </joint>
  <link name="boom">
    <inertial>
      <origin xyz="0 0.7 0" rpy="0 0 0"/>
      <mass value="150"/>
      <inertia ixx="28.6" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="28.6"/>
    </inertial>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="boom"/>
    <child link="forearm"/>
    <origin xyz="0 1.5 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="12000" velocity="2.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 -0.6 0" rpy="0 0 0"/>
      <mass value="100"/>
      <inertia ixx="18.9375" ixy="0" ixz="0" iyy="0.375" iyz="0" izz="18.9375"/>
    </inertial>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tip"/>
    <origin xyz="-0.35 -1.5 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <link name="tip"/>
</robot>
