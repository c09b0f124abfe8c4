<?xml version="1.0"?>
<!--
  ur5e_like.urdf: a 6-joint arm with the kinematics of the Universal Robots UR5e, written for vs-sim.

  Source of the parameters: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
  (https://www.universal-robots.com/articles/ur/application-installation/dh-parameters-for-calculations-of-kinematics-and-dynamics/),
  UR5e row, standard (distal) DH:
      i   theta_i   a_i [m]    d_i [m]   alpha_i [rad]
      1   q1        0          0.1625    pi/2
      2   q2        -0.425     0         0
      3   q3        -0.3922    0         0
      4   q4        0          0.1333    pi/2
      5   q5        0          0.0997    -pi/2
      6   q6        0          0.0996    0
  Joint ranges +-360 deg and speeds 180 deg/s from the UR5e technical specifications; efforts are the rated
  torques of the size-3 (150 N m) and size-1 (28 N m) joints.

  Construction: frame i = frame (i-1) . Rz(theta_i) . Tz(d_i) . Tx(a_i) . Rx(alpha_i). URDF applies
  origin . Rz(q) per joint, so joint i rotates about z of its joint frame and the constant part of DH row i,
  Tz(d_i) Tx(a_i) Rx(alpha_i) = <origin xyz="a_i 0 d_i" rpy="alpha_i 0 0">, is the origin of joint i+1
  (row 6 is the fixed joint to tool0). Link frames are therefore the DH frames (i-1) rotated by q_i, not the
  frames of UR's ROS description; tool0 is the DH flange frame 6. No meshes, no inertias: kinematics only.
-->
<robot name="ur5e_like">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="tool0"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
