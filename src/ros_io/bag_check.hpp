#pragma once
// A bag's record structure checked before rosbag reads it. rosbag trusts the lengths and counts a
// file states, and allocates what they claim (a flipped byte asks for gigabytes): every record of
// a ROS bag v2.0 (header length, name=value fields, data length) must lie inside the file, the
// bag header's index position and counts must match the index records that follow it, each
// chunk's records (bz2 and lz4 chunks decompressed; at most 256 MiB) must lie inside the chunk,
// an index's entries must point at its chunk's records, and an index's and a chunk info's entries
// must fill their data exactly. Connections' fields are checked as records' are.
#include <filesystem>

namespace glidr::ros_io {

/// Throws Error naming the file and the first problem found.
void check_bag_file(const std::filesystem::path& path);

}  // namespace glidr::ros_io
