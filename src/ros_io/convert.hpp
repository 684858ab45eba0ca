#pragma once
// Sequence folders to bags and back (what `glidr convert` runs for them).
#include <cstddef>
#include <filesystem>
#include <string>

namespace glidr::ros_io {

struct BagOptions {
  std::string topic;     // written: default kDefaultTopic; read: default the bag's only PointCloud2 topic
  std::string frame_id;  // written: default kDefaultFrame
};

/// One PointCloud2 a scan of the sequence at `sequence` (its velodyne/ .bin or .pcd), stamped
/// from its times.txt, else at 10 Hz from 0 s; the bag appears only when whole. Returns the
/// messages written.
std::size_t sequence_to_bag(const std::filesystem::path& sequence, const std::filesystem::path& bag,
                            const BagOptions& options);

/// A sequence folder from a bag's PointCloud2 messages: velodyne/NNNNNN.bin in the bag's order
/// and times.txt of their stamps (write_stamps). Written beside and renamed into place, so that a
/// failed run leaves nothing; `sequence` must not exist or be empty. Returns the scans written.
std::size_t bag_to_sequence(const std::filesystem::path& bag, const std::filesystem::path& sequence,
                            const BagOptions& options);

}  // namespace glidr::ros_io
