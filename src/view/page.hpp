#pragma once
// The viewer page: one self-contained HTML file (its own WebGL, src/view/viewer.html, and the
// scene inlined as JSON), which loads nothing from the network.
#include <filesystem>
#include <string>

#include "view/scene.hpp"

namespace glidr::view {

/// The scene as JSON: {title, classes, augmented, trajectory, scale (metres per stored unit),
/// frames: [{stem, pose (16 numbers, column-major T_world_lidar), layers: [{name, count, total,
/// points (base64 int16 [count, 3] little endian), classes (base64 uint8 [count]) or null}]}]}.
std::string scene_json(const Scene& scene);

/// The page: viewer.html with scene_json() inlined.
std::string page_html(const Scene& scene);

/// Writes the page atomically; fails naming `out` when its folder is missing or unwritable.
void write_page(const std::filesystem::path& out, const Scene& scene);

}  // namespace glidr::view
