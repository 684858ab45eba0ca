// ros_latency_ms: the live node (`glidr ros`, this binary) against a real roscore on a free
// loopback port, fed 30 real KITTI 00 scans at the sensor's 10 Hz by `rosbag play`: the median
// and 95th percentile of its latency (a scan's receipt to its publication) and the scans it
// dropped to keep up, from its own shutdown report. Nulls where ROS's tools or the data are missing.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "bench/figures/model_workloads.hpp"
#include "data/sequence.hpp"
#include "ros_io/convert.hpp"
#include "ros_io/loopback.hpp"

namespace glidr::bench {
namespace {

// $1 glidr, $2 bag, $3 folder, $4 port. Every wait is bounded; the servers it starts are ended
// (roslaunch starts the master and rosout in process groups of their own: killed by their logs).
constexpr const char* kScript = R"(export ROS_MASTER_URI=http://127.0.0.1:$4 ROS_IP=127.0.0.1 ROS_HOME="$3"/ros_home
roscore -p $4 >/dev/null 2>&1 & core=$!
for i in $(seq 100); do rosparam get /run_id >/dev/null 2>&1 && break; sleep 0.2; done
"$1" ros input:=/velodyne_points --threads 2 --json >"$3"/report.json 2>"$3"/node.err & node=$!
for i in $(seq 300); do grep -q -- '-> /glidr/static' "$3"/node.err && break; sleep 0.2; done
rosbag play -q -d 2 "$2" >/dev/null 2>&1
sleep 1
stop() { kill -INT $1; for i in $(seq 100); do kill -0 $1 2>/dev/null || break; sleep 0.2; done; kill -KILL $1 2>/dev/null; wait $1; }
stop $node; status=$?
stop $core
pkill -KILL -f "$3/ros_home/log"
exit $status
)";

}  // namespace

nlohmann::json ros_figures(const std::filesystem::path& glidr) {
  nlohmann::json figures = {{"ros_latency_ms", nullptr}, {"ros_latency_p95_ms", nullptr}, {"ros_dropped", nullptr}, {"ros_received", nullptr}};
  const auto root = std::filesystem::temp_directory_path() / ("glidr-bench-ros-" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root / "seq" / "velodyne");
  try {
    const auto frames = data::open_sequence(shared_dir() / "data" / "kitti-00-frames-0-49" / "sequences" / "00");
    for (std::size_t i = 0; i < 30; ++i) std::filesystem::copy_file(frames.scans[i], root / "seq" / "velodyne" / frames.scans[i].filename());
    ros_io::sequence_to_bag(root / "seq", root / "scans.bag", {});
    std::ofstream(root / "run.sh") << kScript;
    const int port = ros_io::free_loopback_port();
    const std::string command = "bash '" + (root / "run.sh").string() + "' '" + glidr.string() + "' '" + (root / "scans.bag").string() + "' '" +
                                root.string() + "' " + std::to_string(port) + " 2>/dev/null";
    nlohmann::json report;
    if (port > 0 && std::system(command.c_str()) == 0) report = nlohmann::json::parse(std::ifstream(root / "report.json"));
    if (!report.is_null() && report["received"].get<int>() > 0) {
      figures["ros_latency_ms"] = report["latency_ms"]["median"];
      figures["ros_latency_p95_ms"] = report["latency_ms"]["p95"];
      figures["ros_dropped"] = report["dropped"];
      figures["ros_received"] = report["received"];
      std::filesystem::remove_all(root);
    } else {
      std::cerr << "bench: ros_latency_ms: the node's run failed or received nothing (its logs are kept in " << root << ")\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "bench: ros_latency_ms: " << e.what() << "\n";
  }
  return figures;
}

}  // namespace glidr::bench
