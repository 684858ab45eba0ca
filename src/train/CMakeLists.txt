# glidr_train: pair data in memory, training recipes and the trainer (Torch).
# distributed.cpp: c10d's TCPStore and Gloo process group, in Debian's LibTorch; Gloo's headers and
# library come from libgloo-dev, glog's (c10's logging, quietened there) from libgoogle-glog-dev.
find_library(GLIDR_GLOO_LIBRARY gloo REQUIRED)
find_library(GLIDR_GLOG_LIBRARY glog REQUIRED)
find_path(GLIDR_GLOO_INCLUDE gloo/allreduce.h REQUIRED)
glidr_library(train
  SOURCES pair_tensors.cpp train_config.cpp recipe.cpp batches.cpp clutter.cpp trainer.cpp diagnose.cpp distributed.cpp
  DEPS glidr_model glidr_data
  PRIVATE_DEPS TBB::tbb ${GLIDR_GLOO_LIBRARY} ${GLIDR_GLOG_LIBRARY})
target_include_directories(glidr_train PRIVATE ${GLIDR_GLOO_INCLUDE})
set_source_files_properties(recipe.cpp PROPERTIES COMPILE_DEFINITIONS GLIDR_RECIPES_DIR="${PROJECT_SOURCE_DIR}/recipes")
set_source_files_properties(distributed.cpp PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO SKIP_PRECOMPILE_HEADERS ON)
target_precompile_headers(glidr_train PRIVATE <torch/torch.h>)
