<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0
     Docking station (DS): a tethered, highly manoeuvrable vehicle with eight thrusters.
     SCALED from BlueROV2 Heavy (von Benzon et al. 2022, J. Mar. Sci. Eng. 10(12):1898, Table A1,
     via the re-implementations ViktorNfa/bluerov2_dynamics and AndreasKing-Goks/0_THESIS),
     lambda = 2.81 Froude scaling to 300 kg; not identified (docs/vehicles.md).
     Frames: body x forward, y left, z up (REP-103); origin at the centre of gravity.
     Thruster geometry converted from the NED/FRD table: y and z of positions and axes flip. -->
<robot name="ds" xmlns:mobidock="https://mobidock.invalid/urdf">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <!-- 13.5 kg x 22.2; I = (0.26, 0.23, 0.37) x 176 -->
      <mass value="300"/>
      <inertia ixx="45.8" ixy="0" ixz="0" iyy="40.5" iyz="0" izz="65.1"/>
    </inertial>
    <visual>
      <geometry><box size="1.29 1.63 0.70"/></geometry>
    </visual>
    <collision>
      <!-- BlueROV2 Heavy envelope ~0.46 x 0.58 x 0.25 m, x 2.81 -->
      <geometry><box size="1.29 1.63 0.70"/></geometry>
    </collision>
  </link>

  <!-- The docking cone reaches 5 cm below the hull: when the interfaces coincide the hull
       clears the TAUV by 5 cm, so hull contact means the DS overshot (ours). -->
  <link name="docking_interface"/>
  <joint name="docking_interface_joint" type="fixed">
    <parent link="base_link"/><child link="docking_interface"/>
    <origin xyz="0 0 -0.40" rpy="0 0 0"/>
  </joint>
  <!-- Camera looking down: optical axis (camera z) along body -z. -->
  <link name="camera"/>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/><child link="camera"/>
    <origin xyz="0.15 0 -0.35" rpy="3.14159265 0 0"/>
  </joint>
  <link name="usbl"/>
  <joint name="usbl_joint" type="fixed">
    <parent link="base_link"/><child link="usbl"/>
    <origin xyz="0.40 0 -0.35" rpy="0 0 0"/>
  </joint>

  <!-- Horizontal thrusters T1..T4 at (+-0.438, -+0.312, -0.239) m, axes at +-45 deg;
       vertical T5..T8 at (+-0.337, -+0.613, 0) m, axes up. Positive thrust along link x. -->
  <link name="thruster_1"/>
  <joint name="thruster_1_joint" type="fixed"><parent link="base_link"/><child link="thruster_1"/>
    <origin xyz="0.438 -0.312 -0.239" rpy="0 0 0.78539816"/></joint>
  <link name="thruster_2"/>
  <joint name="thruster_2_joint" type="fixed"><parent link="base_link"/><child link="thruster_2"/>
    <origin xyz="0.438 0.312 -0.239" rpy="0 0 -0.78539816"/></joint>
  <link name="thruster_3"/>
  <joint name="thruster_3_joint" type="fixed"><parent link="base_link"/><child link="thruster_3"/>
    <origin xyz="-0.438 -0.312 -0.239" rpy="0 0 2.35619449"/></joint>
  <link name="thruster_4"/>
  <joint name="thruster_4_joint" type="fixed"><parent link="base_link"/><child link="thruster_4"/>
    <origin xyz="-0.438 0.312 -0.239" rpy="0 0 -2.35619449"/></joint>
  <link name="thruster_5"/>
  <joint name="thruster_5_joint" type="fixed"><parent link="base_link"/><child link="thruster_5"/>
    <origin xyz="0.337 -0.613 0" rpy="0 -1.57079633 0"/></joint>
  <link name="thruster_6"/>
  <joint name="thruster_6_joint" type="fixed"><parent link="base_link"/><child link="thruster_6"/>
    <origin xyz="0.337 0.613 0" rpy="0 -1.57079633 0"/></joint>
  <link name="thruster_7"/>
  <joint name="thruster_7_joint" type="fixed"><parent link="base_link"/><child link="thruster_7"/>
    <origin xyz="-0.337 -0.613 0" rpy="0 -1.57079633 0"/></joint>
  <link name="thruster_8"/>
  <joint name="thruster_8_joint" type="fixed"><parent link="base_link"/><child link="thruster_8"/>
    <origin xyz="-0.337 0.613 0" rpy="0 -1.57079633 0"/></joint>

  <!-- Trimmed neutral (B = W, ours; BlueROV2 is 1 N heavy). CB 1 cm above CG x 2.81. -->
  <mobidock:hydrodynamics fluid_density="1026" volume="0.29239766" center_of_buoyancy="0 0 0.0281">
    <!-- |M_A| (6.36, 7.12, 18.68) x 22.2 kg, (0.189, 0.135, 0.222) x 176 kg m^2 -->
    <added_mass diag="141.2 158.1 414.7 33.3 23.8 39.1"/>
    <!-- |D_lin| (13.7, 0, 33.0) x 13.3, (0, 0.8, 0) x 105 -->
    <linear_damping diag="182.2 0 438.9 0 84.0 0"/>
    <!-- |D_quad| (141, 217, 190) x 7.9, (1.19, 0.47, 1.50) x 176 -->
    <quadratic_damping diag="1114 1714 1501 209.4 82.7 264.0"/>
    <!-- T200 at 12 V (vendor data 2019) 36.42 / 28.60 N x lambda^3 = 22.22: 809.4 / 635.6 N (docs/vehicles.md, Thrusters);
         lag 0.05 s approximates the T200 step response (0.63 at 20 ms, 0.96 at 50 ms) x lambda^0.5 -->
    <thruster link="thruster_1" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_2" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_3" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_4" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_5" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_6" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_7" min="-635.6" max="809.4" time_constant="0.05"/>
    <thruster link="thruster_8" min="-635.6" max="809.4" time_constant="0.05"/>
  </mobidock:hydrodynamics>
</robot>
