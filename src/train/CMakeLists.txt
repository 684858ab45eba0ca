# glidr_train: pair data in memory and the trainer (Torch).
glidr_library(train
  SOURCES pair_tensors.cpp trainer.cpp
  DEPS glidr_model glidr_data)
target_precompile_headers(glidr_train PRIVATE <torch/torch.h>)
