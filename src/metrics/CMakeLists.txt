# glidr_metrics: the reconstruction metrics of the paper's Table 1 (CD, EMD, JSD, MMD, RMSE) in the
# paper's and the authors' code's definitions. No Torch.
glidr_library(metrics
  SOURCES point_metrics.cpp emd.cpp authors_metrics.cpp scan_metrics.cpp
  DEPS glidr_core Eigen3::Eigen TBB::tbb)
target_compile_options(glidr_metrics PRIVATE -fno-math-errno -fno-trapping-math)  # vectorised sqrt in the EMD rows
