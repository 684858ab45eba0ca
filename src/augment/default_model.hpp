#pragma once
// The model that `glidr augment`, `glidr eval` (and the library's users) get when they name none:
// $GLIDR_MODEL if set, else the shipped sparse model that is best on validation,
// models/glidr-sparse-town/model.pt of the source tree this was built from: GLiDR with the
// authors-code topology term, the topology ablation's pick (docs/RESULTS.md), trained on the current
// simulator's town (3,200 frames x 8 epochs). On that town's test split its CD, RMSE and EMD are
// 16, 29 and 47 % below the identity's and its mask IoU is 0.81, against 13, 21 and 35 % and 0.74
// for the Graph model before it (models/graph-sparse-town/, trained on the flat-road town);
// docs/RESULTS.md, "The ship run and the default model".
#include <filesystem>

namespace glidr::augment {

/// Fails with one line when $GLIDR_MODEL is set but empty, or the file is missing.
std::filesystem::path default_model();

}  // namespace glidr::augment
