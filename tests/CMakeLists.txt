include(GoogleTest)

# glidr_test(NAME SOURCES ... DEPS ...): one GoogleTest executable per module.
function(glidr_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${name} PRIVATE GLIDR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                                                  GLIDR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  GLIDR_BINARY="$<TARGET_FILE:glidr>")
  glidr_target_defaults(test_${name})
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60)
endfunction()

find_library(GLIDR_LZF_LIB lzf REQUIRED)  # liblzf: the PCD tests' independent LZF compressor
find_path(GLIDR_LZF_INCLUDE lzf.h PATH_SUFFIXES liblzf REQUIRED)
glidr_test(data
  SOURCES data/test_kitti.cpp data/test_npy.cpp data/test_projection.cpp data/test_files.cpp data/test_allocator.cpp data/test_progress.cpp
          data/test_pcd.cpp
  DEPS glidr_data ${GLIDR_LZF_LIB})
target_include_directories(test_data SYSTEM PRIVATE ${GLIDR_LZF_INCLUDE})
glidr_test(ros_io SOURCES ros_io/test_ros_io.cpp DEPS glidr_ros_io)
glidr_test(sim SOURCES sim/test_sim.cpp DEPS glidr_sim)
glidr_test(pairs SOURCES pairs/test_pairs.cpp DEPS glidr_pairs glidr_sim)
glidr_test(topo SOURCES topo/test_topo.cpp topo/test_levelset.cpp DEPS glidr_topo glidr_data)
if(GLIDR_WITH_TORCH)
  glidr_test(model SOURCES model/test_model.cpp model/test_feature_knn.cpp model/test_loss.cpp model/test_batchnorm.cpp model/test_dslr.cpp model/test_topoae.cpp model/test_moves.cpp model/test_network.cpp DEPS glidr_model)
  target_precompile_headers(test_model PRIVATE <torch/torch.h>)
  glidr_test(train SOURCES train/test_train.cpp train/test_recipe.cpp train/test_clutter.cpp train/test_distributed.cpp train/test_dslr_train.cpp DEPS glidr_train glidr_sim)
  target_precompile_headers(test_train PRIVATE <torch/torch.h>)
  add_dependencies(test_train glidr)
endif()
glidr_test(cli SOURCES cli/test_cli.cpp cli/test_bad_input.cpp cli/test_golden.cpp cli/test_odometry_cli.cpp cli/test_view_cli.cpp
           DEPS glidr_data glidr_ros_io PNG::PNG)  # libpng: the viewer test reads Chromium's screenshots
add_dependencies(test_cli glidr)
if(GLIDR_WITH_TORCH)
  target_compile_definitions(test_cli PRIVATE GLIDR_HAS_TORCH)  # glidr has train, augment, eval, slam-eval
endif()
glidr_test(odometry
  SOURCES odometry/test_se3.cpp odometry/test_voxel_hash_map.cpp odometry/test_preprocessing.cpp
          odometry/test_adaptive_threshold.cpp odometry/test_registration.cpp odometry/test_pipeline.cpp
          odometry/test_trajectory_metrics.cpp odometry/test_trajectory_picture.cpp odometry/test_sequence_runner.cpp odometry/test_rigidity.cpp
  DEPS glidr_odometry)
glidr_test(metrics SOURCES metrics/test_metrics.cpp DEPS glidr_metrics glidr_data)
glidr_test(mask SOURCES mask/test_mask.cpp mask/test_object_vote.cpp DEPS glidr_mask)
glidr_test(view SOURCES view/test_view.cpp DEPS glidr_view)
if(GLIDR_WITH_TORCH)
  # The live node against a real roscore, rosbag play and rosbag record (loopback only).
  glidr_test(ros_node SOURCES ros_node/test_node.cpp DEPS glidr_ros_io glidr_data)
  add_dependencies(test_ros_node glidr)
  target_compile_definitions(test_ros_node PRIVATE GLIDR_ROS_PACKAGE_PATH="${PROJECT_BINARY_DIR}/ros")  # apps/glidr lays it out
  glidr_test(augment SOURCES augment/test_augment.cpp augment/test_augment_bag.cpp DEPS glidr_augment glidr_model)
  target_precompile_headers(test_augment PRIVATE <torch/torch.h>)
  glidr_test(eval SOURCES eval/test_eval.cpp eval/test_kitti_slam_eval.cpp DEPS glidr_eval glidr_pairs glidr_sim)
endif()

# The layering, from the CMake module graph (tests/layering.py): includes follow the declared
# dependencies, Torch stays in its four modules, nothing that ships includes a test oracle.
get_property(glidr_module_graph GLOBAL PROPERTY GLIDR_MODULE_GRAPH)
string(REPLACE ";" "\n" glidr_module_graph "${glidr_module_graph}")
file(WRITE ${CMAKE_BINARY_DIR}/glidr_module_graph.txt "${glidr_module_graph}\n")
set(glidr_unbuilt "")
if(NOT GLIDR_WITH_TORCH)
  set(glidr_unbuilt "model,train,augment,eval,ros_node")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layering.IncludesFollowTheModuleGraph
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/glidr_module_graph.txt "${glidr_unbuilt}")

# The C++ style: .clang-format holds over the sources (clang-format 14, Debian's).
find_program(GLIDR_CLANG_FORMAT NAMES clang-format-14 clang-format REQUIRED)
add_test(NAME Style.ClangFormatHolds
         COMMAND sh -c "cd ${PROJECT_SOURCE_DIR} && find src apps python tests \\( -name '*.cpp' -o -name '*.hpp' \\) -print0 | xargs -0 ${GLIDR_CLANG_FORMAT} --dry-run -Werror")
