# glidr_eval: models and the identity baseline on a paired split: the paper's Table 1 metrics and
# mask quality, and the SLAM evaluation of augmented sequences. Torch only through glidr_augment.
glidr_library(eval SOURCES evaluate.cpp table.cpp slam_eval.cpp kitti_slam_eval.cpp DEPS glidr_augment glidr_metrics glidr_mask glidr_odometry glidr_ros_io glidr_data nlohmann_json::nlohmann_json)
