# A ROS 2 interface package (colcon build in a ROS 2 workspace; not part of ftc's own build).
cmake_minimum_required(VERSION 3.8)
project(ftc_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/Estimate.msg msg/LeaderState.msg msg/PlantState.msg msg/Control.msg msg/RunControl.msg)
ament_package()
