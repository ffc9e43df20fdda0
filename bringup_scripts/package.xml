<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bringup_scripts</name>
  <version>0.1.0</version>
  <description>Scenarios, the in-process runner, the demo and the venv launcher.</description>
  <maintainer email="maintainers@shipsim.dev">Shipboard manipulator simulator maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>shipsim_common</exec_depend>
  <exec_depend>ship_motion_pkg</exec_depend>
  <exec_depend>arm_dynamics_pkg</exec_depend>
  <exec_depend>controllers_pkg</exec_depend>
  <exec_depend>recording_pkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
