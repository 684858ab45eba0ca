# glidr_model: the GLiDR network, its baselines behind one interface, the topology-regularised loss and checkpoints (Torch).
glidr_library(model
  SOURCES edge_ops.cpp feature_knn.cpp spatial_knn.cpp edgeconv.cpp net_io.cpp network.cpp glidr_net.cpp range_cnn.cpp dslr.cpp moves.cpp topoae.cpp loss.cpp batchnorm.cpp checkpoint.cpp threads.cpp collective.cpp
  DEPS glidr_core glidr_topo ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb ${BLAS_LIBRARIES})
# The graph kernels are written to vectorise (see src/data/CMakeLists.txt).
target_compile_options(glidr_model PRIVATE -fno-math-errno -fno-trapping-math)
target_precompile_headers(glidr_model PRIVATE <torch/torch.h>)
