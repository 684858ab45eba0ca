cmake_minimum_required(VERSION 3.18)
project(glidr VERSION 0.1.0 LANGUAGES CXX)

# Options only; the build type and global flags belong to whoever configures (see Makefile).
option(GLIDR_WITH_TORCH "Build the Torch-linked model, training and evaluation targets" ON)
option(GLIDR_WERROR "Treat warnings as errors (CI)" OFF)
option(GLIDR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GLIDR_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(GLIDR_BUILD_FUZZ "Build the libFuzzer targets (clang; see scripts/fuzz.sh)" OFF)
option(GLIDR_BUILD_PYTHON "Build the Python module (with Torch; needs pybind11, python3-dev, NumPy)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(GLIDR_BUILD_PYTHON AND GLIDR_WITH_TORCH)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static libraries go into the Python module too
endif()

find_program(GLIDR_CCACHE ccache)
if(GLIDR_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GLIDR_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GlidrTargets)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(TBB REQUIRED)
find_package(BLAS REQUIRED)
find_package(embree 3 REQUIRED)
include(GlidrRos)

add_subdirectory(src/core)
add_subdirectory(src/data)
add_subdirectory(src/ros_io)
add_subdirectory(src/sim)
add_subdirectory(src/topo)
add_subdirectory(src/pairs)
add_subdirectory(src/metrics)
add_subdirectory(src/mask)
if(GLIDR_WITH_TORCH)
  find_package(Torch REQUIRED)  # imported targets are directory-scoped: found here for all
  add_subdirectory(src/model)
  add_subdirectory(src/train)
  add_subdirectory(src/augment)
  add_subdirectory(src/eval)
endif()
add_subdirectory(src/odometry)
if(GLIDR_WITH_TORCH)
  add_subdirectory(src/ros_node)
endif()

add_subdirectory(bench/figures)  # the benchmarks' workloads: `glidr bench` runs them too
add_subdirectory(apps/glidr)

if(GLIDR_BUILD_PYTHON AND GLIDR_WITH_TORCH)
  if(GLIDR_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(python)
endif()

if(GLIDR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(GLIDR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(GLIDR_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
