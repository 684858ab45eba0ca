# The glidr command: thin front ends over the libraries.
find_package(CLI11 REQUIRED)
add_executable(glidr main.cpp cmd_info.cpp cmd_project.cpp cmd_convert.cpp cmd_simulate.cpp cmd_pairs.cpp cmd_odometry.cpp
                     cmd_bench.cpp image_options.cpp)
target_link_libraries(glidr PRIVATE glidr_data glidr_ros_io glidr_sim glidr_pairs glidr_odometry glidr_bench_figures CLI11::CLI11 nlohmann_json::nlohmann_json)
if(GLIDR_WITH_TORCH)
  target_sources(glidr PRIVATE cmd_train.cpp cmd_diagnose.cpp cmd_augment.cpp cmd_eval.cpp cmd_slam_eval.cpp cmd_ros.cpp)
  target_link_libraries(glidr PRIVATE glidr_train glidr_augment glidr_eval glidr_ros_node glidr_bench_model)
  target_compile_definitions(glidr PRIVATE GLIDR_HAS_TORCH)
endif()
glidr_target_defaults(glidr)
