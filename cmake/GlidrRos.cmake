# ROS 1 as Debian 12 ships it: roscpp by pkg-config; rosbag_storage's own .pc names a pluginlib.pc
# that Debian's (ROS 2) pluginlib does not ship, so it is linked by hand, with the include folders
# of pluginlib, class_loader, rcpputils, rcutils and ament_index_cpp that its bag.h reaches.
# Gives the interface target glidr_ros_deps (system includes: ROS headers warn under -Wpedantic).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLIDR_ROSCPP REQUIRED IMPORTED_TARGET roscpp roslz4)
find_library(GLIDR_ROSBAG_STORAGE_LIB rosbag_storage REQUIRED)
find_library(GLIDR_CONSOLE_BRIDGE_LIB console_bridge REQUIRED)
find_library(GLIDR_BOOST_FILESYSTEM_LIB boost_filesystem REQUIRED)
find_library(GLIDR_BZ2_LIB bz2 REQUIRED)  # bag_check decompresses bz2 chunks (lz4 through roslz4)
set(glidr_ros_includes)
foreach(header pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp rcpputils/shared_library.hpp
               rcutils/shared_library.h ament_index_cpp/get_package_prefix.hpp)
  string(REGEX REPLACE "/.*" "" package ${header})
  find_path(GLIDR_ROS_INCLUDE_${package} ${header} PATH_SUFFIXES ${package} REQUIRED)
  list(APPEND glidr_ros_includes ${GLIDR_ROS_INCLUDE_${package}})
endforeach()
add_library(glidr_ros_deps INTERFACE)
target_include_directories(glidr_ros_deps SYSTEM INTERFACE ${glidr_ros_includes})
target_link_libraries(glidr_ros_deps INTERFACE PkgConfig::GLIDR_ROSCPP ${GLIDR_ROSBAG_STORAGE_LIB} ${GLIDR_CONSOLE_BRIDGE_LIB}
                      ${GLIDR_BOOST_FILESYSTEM_LIB} ${GLIDR_BZ2_LIB})
