#pragma once
// The model that `glidr augment`, `glidr eval` (and the library's users) get when they name none:
// $GLIDR_MODEL if set, else the shipped sparse model, models/glidr-sparse-town/model.pt of the
// source tree this was built from.
#include <filesystem>

namespace glidr::augment {

/// Fails with one line when $GLIDR_MODEL is set but empty, or the file is missing.
std::filesystem::path default_model();

}  // namespace glidr::augment
