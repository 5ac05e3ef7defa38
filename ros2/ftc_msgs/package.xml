<?xml version="1.0"?>
<package format="3">
  <name>ftc_msgs</name>
  <version>0.1.0</version>
  <description>ROS 2 messages of ftc's DDS topics (the same CDR layout as idl/ftc_msgs.idl), so that
    ros2 topic echo, rosbag2, PlotJuggler and Foxglove can read a run started with --naming ros2.</description>
  <maintainer email="ftc@localhost">ftc maintainers</maintainer>
  <license>Unspecified: as the ftc repository</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
