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

# The ROS 2 PyPI wheels export their *__rosidl_generator_py targets with include folders of the
# machine they were built on (/opt/python/...), which CMake's generate step rejects. Point them at
# this machine's Python and NumPy headers instead. Only targets whose folders do not exist are
# touched, so a normal build on a ROS 2 install is unaffected.
function(wrt_msgs_fix_wheel_include_dirs)
  set(_fix_targets "")
  get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _imported)
    if(NOT _target MATCHES "__rosidl_generator_py$")
      continue()
    endif()
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    foreach(_dir IN LISTS _dirs)
      if(NOT _dir MATCHES "^\\$<" AND NOT EXISTS "${_dir}")
        list(APPEND _fix_targets ${_target})
        break()
      endif()
    endforeach()
  endforeach()
  if(NOT _fix_targets)
    return()
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  foreach(_target IN LISTS _fix_targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    set(_kept "")
    foreach(_dir IN LISTS _dirs)
      if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
        list(APPEND _kept "${_dir}")
      endif()
    endforeach()
    list(APPEND _kept ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
    list(REMOVE_DUPLICATES _kept)
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    message(STATUS "wrt_msgs: replaced missing include folders of ${_target}")
  endforeach()
endfunction()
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
