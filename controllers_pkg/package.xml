<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>controllers_pkg</name>
  <version>0.1.0</version>
  <description>Joint torque controllers (PD, RLC, adaptive RLC, ship-motion feedforward, gravity hold).</description>
  <maintainer email="maintainers@shipsim.dev">Shipboard manipulator simulator maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>shipsim_common</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>arm_dynamics_pkg</exec_depend>
  <exec_depend>ship_motion_pkg</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
