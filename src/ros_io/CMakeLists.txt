# glidr_ros_io: ROS 1 messages and bags (sensor_msgs/PointCloud2) over glidr_data's scans and
# sequences. No Torch.
glidr_library(ros_io
  SOURCES point_cloud.cpp bag_check.cpp bag.cpp convert.cpp loopback.cpp
  DEPS glidr_data glidr_ros_deps)
