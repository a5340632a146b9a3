cmake_minimum_required(VERSION 3.8)
project(panto_msgs)

# Interface package of panto_ros: the messages of the ROS interface contract
# (DESIGN.md section 4). All quantities are SI (REP 103).

if(NOT CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 17)
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

set(msg_files
  "msg/PantographState.msg"
  "msg/ImpactEvent.msg"
  "msg/SpeedCommand.msg"
  "msg/ContactLossEvent.msg"
  "msg/ContactStatistics.msg"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
