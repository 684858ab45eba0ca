#pragma once
// The model that `glidr augment`, `glidr eval` (and the library's users) get when they name none:
// $GLIDR_MODEL if set, else the shipped sparse model that beats the identity on the test split,
// models/graph-sparse-town/model.pt of the source tree this was built from (CD 18 %, RMSE 25 %,
// EMD 44 % below the identity's, mask IoU 0.80; docs/RESULTS.md). The paper's GLiDR checkpoint,
// models/glidr-sparse-town/, does worse than returning its input, so it is not the default until
// the topology ablation (issue 14) ships a variant that earns the place.
#include <filesystem>

namespace glidr::augment {

/// Fails with one line when $GLIDR_MODEL is set but empty, or the file is missing.
std::filesystem::path default_model();

}  // namespace glidr::augment
