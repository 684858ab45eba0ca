#pragma once
// The live node (`glidr ros`): subscribes to `input` (sensor_msgs/PointCloud2, remap it with
// input:=/velodyne_points) and publishes, for every scan it processes, /glidr/static (the SLAM
// input), /glidr/mask (the input points with a uint32 label, 9 static and 251 dynamic) and, with
// odometry, nav_msgs/Odometry on /glidr/odometry and the TF odom -> the cloud's frame. The
// messages are those of `glidr augment` on the same scans, bit for bit.
//
// It keeps up by keeping only the newest scan: one that arrives while another waits replaces it
// and counts as a drop. A message it cannot use (no x/y/z, a partial message, empty, no finite
// point) is skipped and logged once per kind; a scan whose lasers are not found is projected by
// elevation (logged once). When the master goes away (it does not answer, or a new one with
// another run id answers) it waits for it, and re-registers when it is back, or exits with one
// line after `master_timeout_s`.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "augment/slam_points.hpp"

namespace glidr::ros_node {

struct NodeOptions {
  std::filesystem::path model;  // empty: ~model, else the default model
  std::string slam_points;      // empty: ~slam_points, else masked
  bool odometry = false;        // or ~odometry
  std::string odom_frame = "odom";
  int threads = 0;               // the network's; 0: all cores
  double master_timeout_s = 30;  // how long to wait for a master that went away (0: for ever)
  std::size_t max_messages = 0;  // stop after processing this many (0: run until shut down)
};

/// What the node did, reported on shutdown.
struct NodeReport {
  std::size_t received = 0, processed = 0, dropped = 0, by_elevation = 0;
  std::size_t pending = 0;  // waiting at shutdown (0 or 1): received = processed + dropped + skipped + pending
  std::map<std::string, std::size_t> skipped;  // by kind of problem
  std::vector<double> latency_ms;              // receipt to publication, each processed scan
  std::size_t reconnects = 0;
};

/// {received, processed, dropped, pending, by_elevation, skipped: {kind: count}, latency_ms:
/// {median, p95, max}, reconnects}.
nlohmann::json to_json(const NodeReport& report);

/// Runs the node until ROS shuts it down (Ctrl-C, rosnode kill) or max_messages. `ros_args` are
/// ROS's own (remappings such as input:=/points, __name:=...). Throws Error with one line: no
/// master at start, the master gone for longer than master_timeout_s, a bad parameter.
NodeReport run(const NodeOptions& options, const std::vector<std::string>& ros_args);

}  // namespace glidr::ros_node
