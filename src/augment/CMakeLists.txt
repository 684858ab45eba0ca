# glidr_augment: raw scan -> projection -> sparsification -> GLiDR -> augmented static scan and
# dynamic mask. Links Torch privately: its header does not include Torch.
glidr_library(augment SOURCES augmenter.cpp DEPS glidr_data glidr_mask PRIVATE_DEPS glidr_model)
target_precompile_headers(glidr_augment PRIVATE <torch/torch.h>)
