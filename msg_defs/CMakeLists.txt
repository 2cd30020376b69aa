cmake_minimum_required(VERSION 3.8)
project(sampex_att_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SunSensor.msg"
  "msg/Ephemeris.msg"
  "msg/RateSet.msg"
  "msg/AcsStatus.msg"
  "msg/RtsfState.msg"
  "msg/CorrectedAttitude.msg"
  "msg/ReplayStatus.msg"
  "msg/ReplayAck.msg"
  "msg/TruthState.msg"
  "msg/TruthEvent.msg"
  "msg/TruthRsSet.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
