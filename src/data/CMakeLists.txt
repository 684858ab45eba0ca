# glidr_data: LiDAR files and range images. No Torch.
glidr_library(data
  SOURCES error.cpp allocator.cpp atomic_file.cpp kitti.cpp semantic_kitti.cpp npy.cpp projection.cpp ply.cpp
          png.cpp chart.cpp progress.cpp sequence.cpp pair_dataset.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS PNG::PNG)
# The projection loop is written to vectorise; these let GCC if-convert its float selects (we
# never read errno after math calls nor trap on FP exceptions). Results are unchanged.
target_compile_options(glidr_data PRIVATE -fno-math-errno -fno-trapping-math)
