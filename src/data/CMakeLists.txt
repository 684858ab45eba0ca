# glidr_data: the I/O library over glidr_core: LiDAR files, range images, NumPy, PLY, PNG and charts,
# sequences and pair data sets. No Torch.
glidr_library(data
  SOURCES kitti.cpp semantic_kitti.cpp npy.cpp projection.cpp scan_order.cpp ply.cpp pcd.cpp png.cpp chart.cpp sequence.cpp pair_dataset.cpp describe.cpp
  DEPS glidr_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS PNG::PNG)
# The projection loop is written to vectorise; these let GCC if-convert its float selects (we
# never read errno after math calls nor trap on FP exceptions). Results are unchanged.
target_compile_options(glidr_data PRIVATE -fno-math-errno -fno-trapping-math)
