# glidr_ros_node: the live ROS 1 node over augment, odometry and ros_io (Torch stays behind augment).
pkg_check_modules(GLIDR_TF2_ROS REQUIRED IMPORTED_TARGET tf2_ros)
glidr_library(ros_node
  SOURCES node.cpp
  DEPS glidr_augment glidr_odometry glidr_ros_io nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::GLIDR_TF2_ROS)
