#!/usr/bin/env bash
# Installs the Debian packages the project builds and tests with. Idempotent: installs only what
# is missing, so a second run costs a dpkg query. Works as root on a fresh Debian 12 machine.
set -euo pipefail

# Each package, and what uses it:
packages=(
  build-essential cmake ccache pkg-config   # toolchain; ccache keeps Torch rebuilds cheap
  libtorch-dev libopenblas-dev              # GLiDR network and training (OpenBLAS: fast sgemm)
  libgloo-dev libgoogle-glog-dev            # c10d's Gloo process group (distributed training), c10's log
  libeigen3-dev                             # poses, SE(3), ICP normal equations
  libnanoflann-dev                          # kNN trees for metrics, masks and tests
  libembree-dev libtbb-dev                  # LiDAR simulator ray casting, parallel loops
  libcli11-dev                              # the glidr command line
  nlohmann-json3-dev                        # --json outputs, configs, checkpoints' metadata
  libpng-dev zlib1g-dev                     # PNG pictures (range images, bird's-eye views)
  libgtest-dev libgmock-dev libbenchmark-dev  # tests and benchmarks
  libgudhi-dev libboost-dev                 # GUDHI Rips persistence: test oracle and benchmark
  clang libclang-rt-14-dev                  # sanitizers (ASan/UBSan/TSan) and libFuzzer
  clang-format                              # the C++ style (.clang-format), checked by a test
  python3 python3-dev pybind11-dev python3-numpy python3-pytest  # the Python module and its tests
  libroscpp-dev librosbag-storage-dev libsensor-msgs-dev      # ROS 1: PointCloud2 messages and bags
  libnav-msgs-dev libtf2-ros-dev libclass-loader-dev pluginlib-dev  # the live node's odometry and TF
  ros-core python3-rosbag                                     # roscore and rosbag play for the node's tests
  libbz2-dev                                                  # bag_check: bz2 chunks (lz4 through roslz4)
  liblzf-dev                                                  # PCD tests: an independent LZF compressor
  python3-pil                                                 # experiments/camera_mask: the mask in camera frames
  chromium                                                    # glidr view's test: the page rendered headless
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >&2 || true
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
