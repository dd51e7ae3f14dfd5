<?xml version="1.0"?>
<robot name="hexapod" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="femur_length" default="0.10"/>
  <xacro:property name="femur" value="$(arg femur_length)"/>
  <xacro:macro name="leg" params="name x side">
    <joint name="${name}_coxa_joint" type="revolute">
      <parent link="body"/><child link="${name}_coxa"/>
      <origin xyz="${x} ${side*0.08} 0" rpy="0 0 ${side*pi/2}"/>
      <axis xyz="0 0 1"/><limit lower="-0.8" upper="0.8" effort="5" velocity="6"/>
    </joint>
    <link name="${name}_coxa">
      <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    </link>
    <joint name="${name}_femur_joint" type="revolute">
      <parent link="${name}_coxa"/><child link="${name}_femur"/>
      <origin xyz="0.04 0 0"/><axis xyz="0 1 0"/>
      <limit lower="-1.5" upper="1.5" effort="5" velocity="6"/>
    </joint>
    <link name="${name}_femur">
      <inertial><origin xyz="${femur/2} 0 0"/><mass value="0.08"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="7e-5" iyz="0" izz="7e-5"/></inertial>
    </link>
    <joint name="${name}_tibia_joint" type="revolute">
      <parent link="${name}_femur"/><child link="${name}_tibia"/>
      <origin xyz="${femur} 0 0"/><axis xyz="0 1 0"/>
      <limit lower="-2.0" upper="2.0" effort="5" velocity="6"/>
    </joint>
    <link name="${name}_tibia">
      <inertial><origin xyz="0 0 -0.06"/><mass value="0.06"/><inertia ixx="7e-5" ixy="0" ixz="0" iyy="7e-5" iyz="0" izz="1e-5"/></inertial>
    </link>
    <joint name="${name}_foot_fixed" type="fixed">
      <parent link="${name}_tibia"/><child link="${name}_foot"/><origin xyz="0 0 -0.12"/>
    </joint>
    <link name="${name}_foot"/>
  </xacro:macro>

  <link name="body">
    <inertial><mass value="1.2"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.011"/></inertial>
  </link>
  <xacro:leg name="L1" x="0.12" side="1"/>
  <xacro:leg name="L2" x="0.0" side="1"/>
  <xacro:leg name="L3" x="-0.12" side="1"/>
  <xacro:leg name="R1" x="0.12" side="-1"/>
  <xacro:leg name="R2" x="0.0" side="-1"/>
  <xacro:leg name="R3" x="-0.12" side="-1"/>
</robot>
