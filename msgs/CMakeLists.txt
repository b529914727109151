# 3.21 for the IMPORTED_TARGETS property the wheel fix below reads.
cmake_minimum_required(VERSION 3.21)
project(wrt_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)
find_package(visualization_msgs REQUIRED)

include("${CMAKE_CURRENT_LIST_DIR}/cmake/wheel_include_dirs.cmake")
wrt_msgs_fix_wheel_include_dirs()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/BeliefGrid.msg"
  "msg/Belief.msg"
  "msg/ContactObservation.msg"
  "msg/ExecutionStatus.msg"
  "msg/TrajectoryCommand.msg"
  "action/ExecuteGrasp.action"
  DEPENDENCIES action_msgs builtin_interfaces std_msgs geometry_msgs sensor_msgs trajectory_msgs
    visualization_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
