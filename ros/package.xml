<?xml version="1.0"?>
<!-- The ROS 1 package that roslaunch finds glidr by: the build lays it out in build/ros/glidr with
     the glidr binary beside it (ROS_PACKAGE_PATH=build/ros roslaunch glidr glidr.launch). -->
<package format="2">
  <name>glidr</name>
  <version>0.1.0</version>
  <description>GLiDR (CVPR 2024) in C++: a sparse, dynamic LiDAR scan in; the augmented static scan and the static/dynamic mask out.</description>
  <maintainer email="glidr@localhost">glidr developers</maintainer>
  <license>none chosen yet (see the repository)</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2_ros</depend>
</package>
