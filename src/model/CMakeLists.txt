# glidr_model: the GLiDR network, its baseline, the topology-regularised loss and checkpoints (Torch).
glidr_library(model
  SOURCES edge_ops.cpp edgeconv.cpp glidr_net.cpp loss.cpp checkpoint.cpp
  DEPS glidr_data glidr_topo ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
target_precompile_headers(glidr_model PRIVATE <torch/torch.h>)
