# glidr_augment: raw scan -> projection -> sparsification -> GLiDR -> augmented static scan and
# dynamic mask. Links Torch privately: its header does not include Torch.
glidr_library(augment SOURCES augmenter.cpp ensemble.cpp slam_points.cpp runner.cpp default_model.cpp DEPS glidr_data glidr_ros_io glidr_mask nlohmann_json::nlohmann_json PRIVATE_DEPS glidr_model)
target_precompile_headers(glidr_augment PRIVATE <torch/torch.h>)
set_source_files_properties(default_model.cpp PROPERTIES COMPILE_DEFINITIONS GLIDR_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
