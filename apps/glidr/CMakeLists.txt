# The glidr command: thin front ends over the libraries.
find_package(CLI11 REQUIRED)
add_executable(glidr main.cpp cmd_info.cpp cmd_project.cpp cmd_convert.cpp cmd_simulate.cpp cmd_pairs.cpp cmd_odometry.cpp
                     cmd_view.cpp cmd_bench.cpp image_options.cpp)
target_link_libraries(glidr PRIVATE glidr_data glidr_ros_io glidr_sim glidr_pairs glidr_odometry glidr_view glidr_bench_figures CLI11::CLI11 nlohmann_json::nlohmann_json)
if(GLIDR_WITH_TORCH)
  target_sources(glidr PRIVATE cmd_train.cpp cmd_diagnose.cpp cmd_export.cpp cmd_augment.cpp cmd_eval.cpp cmd_slam_eval.cpp cmd_ros.cpp)
  target_link_libraries(glidr PRIVATE glidr_train glidr_augment glidr_eval glidr_ros_node glidr_bench_model)
  target_compile_definitions(glidr PRIVATE GLIDR_HAS_TORCH)
endif()
glidr_target_defaults(glidr)

# The ROS package roslaunch finds the node by: build/ros/glidr/{package.xml, launch/, glidr}.
if(GLIDR_WITH_TORCH)
  set(glidr_ros_package ${PROJECT_BINARY_DIR}/ros/glidr)
  configure_file(${PROJECT_SOURCE_DIR}/ros/package.xml ${glidr_ros_package}/package.xml COPYONLY)
  configure_file(${PROJECT_SOURCE_DIR}/ros/launch/glidr.launch ${glidr_ros_package}/launch/glidr.launch COPYONLY)
  add_custom_command(TARGET glidr POST_BUILD COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:glidr> ${glidr_ros_package}/glidr)
endif()
