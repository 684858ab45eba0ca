// glidr ros: the live ROS 1 node (src/ros_node/node.hpp). ROS's own arguments (remappings such as
// input:=/velodyne_points, __name:=...) pass through to ros::init.
#include <cstdio>
#include <iostream>

#include "augment/slam_points.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "ros_node/node.hpp"

namespace glidr::cli {

void register_ros(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "ros", "Live ROS 1 node: PointCloud2 on `input` -> /glidr/static, /glidr/mask (and /glidr/odometry, TF)");
  cmd->allow_extras();
  auto options = std::make_shared<ros_node::NodeOptions>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--model", options->model,
                  "Checkpoint or ensemble manifest (default: the parameter ~model, else the shipped model)");
  cmd->add_option("--slam-points", options->slam_points,
                  "What /glidr/static holds: masked, output or hybrid (default: ~slam_points, else masked)");
  cmd->add_flag(
      "--odometry", options->odometry,
      "Also run odometry on /glidr/static: nav_msgs/Odometry on /glidr/odometry and TF odom -> frame (or ~odometry)");
  cmd->add_option("--odom-frame", options->odom_frame, "The odometry's fixed frame")->capture_default_str();
  cmd->add_option("--threads", options->threads, "Threads of the network (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--master-timeout", options->master_timeout_s,
                  "Seconds to wait for a ROS master that went away before exiting (0: for ever)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-messages", options->max_messages, "Stop after processing N scans (0: run until shut down)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", *json, "Print the shutdown report as JSON on stdout");
  cmd->callback([=] {
    if (!options->slam_points.empty()) {
      try {
        augment::parse_point_set(options->slam_points);
      } catch (const Error& e) {
        throw CLI::ValidationError("--slam-points", e.what());
      }
    }
    const auto report = ros_node::run(*options, cmd->remaining());
    const auto j = ros_node::to_json(report);
    if (*json) {
      std::cout << j.dump() << "\n";
      return;
    }
    std::size_t skipped = 0;
    for (const auto& [kind, n] : report.skipped) skipped += n;
    std::fprintf(stderr,
                 "glidr ros: %zu scans received, %zu processed, %zu dropped, %zu skipped, %zu pending; latency %.1f ms "
                 "median, %.1f ms p95\n",
                 report.received, report.processed, report.dropped, skipped, report.pending,
                 j["latency_ms"]["median"].get<double>(), j["latency_ms"]["p95"].get<double>());
  });
}

}  // namespace glidr::cli
