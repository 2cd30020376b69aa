<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sampex_att_ros</name>
  <version>0.1.0</version>
  <description>Replays SAMPEX spacecraft telemetry and reproduces its onboard ACS (TRIAD with coast gating), the Real-Time Sequential Filter and the Data Center ground correction, with a physical telemetry simulator that carries its truth.</description>
  <maintainer email="maintainers@sampex-att-ros.invalid">sampex_att_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>rclpy</depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>std_srvs</depend>
  <depend>rcl_interfaces</depend>
  <depend>sampex_att_msgs</depend>

  <exec_depend>rmw_fastrtps_cpp</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-sgp4</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-ppigrf-pip</exec_depend>
  <exec_depend>python3-pandas</exec_depend>
  <exec_depend>python3-spacepy-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-ahrs-pip</test_depend>
  <test_depend>python3-skyfield-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
