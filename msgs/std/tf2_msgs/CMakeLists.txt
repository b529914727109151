# tf2_msgs with TFMessage alone, for the Python peer: the ROS 2 Kilted wheels on PyPI have no
# tf2_msgs, and the tests decode /tf and /tf_static. launch-scripts/prepare-python-peer builds it
# into the venv before wrt_msgs. A ROS 2 install has the full upstream package (geometry2), which
# colcon keeps using: COLCON_IGNORE keeps this folder out of a workspace.
cmake_minimum_required(VERSION 3.21)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

include("${CMAKE_CURRENT_LIST_DIR}/../../cmake/wheel_include_dirs.cmake")
wrt_msgs_fix_wheel_include_dirs()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
