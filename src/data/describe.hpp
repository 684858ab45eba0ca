#pragma once
// `glidr info`: what a .bin scan, .label file, .npy array, .ply cloud or sequence folder holds, as
// one JSON object (point counts, non-finite counts, extents, label histograms, shapes, dtypes).
#include <nlohmann/json.hpp>

#include <filesystem>

namespace glidr::data {

/// `labels` (a .bin's .label file) adds its histogram. Fails with one line naming the file when it
/// is missing, unreadable or of an unknown type.
nlohmann::json describe(const std::filesystem::path& path, const std::filesystem::path& labels = {});

}  // namespace glidr::data
