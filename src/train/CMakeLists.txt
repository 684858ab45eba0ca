# glidr_train: pair data in memory and the trainer (Torch).
glidr_library(train
  SOURCES pair_tensors.cpp train_config.cpp batches.cpp trainer.cpp diagnose.cpp
  DEPS glidr_model glidr_data
  PRIVATE_DEPS TBB::tbb)
target_precompile_headers(glidr_train PRIVATE <torch/torch.h>)
