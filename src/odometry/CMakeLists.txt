# glidr_odometry: KISS-ICP-class LiDAR odometry and trajectory metrics. No Torch.
find_package(TBB REQUIRED)
glidr_library(odometry
  SOURCES se3.cpp voxel_hash_map.cpp preprocessing.cpp adaptive_threshold.cpp registration.cpp pipeline.cpp
          trajectory_metrics.cpp trajectory_picture.cpp sequence_runner.cpp rigidity.cpp
  DEPS glidr_data glidr_ros_io Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json)
