#include "ros_node/node.hpp"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/transform_broadcaster.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>

#include "augment/augmenter.hpp"
#include "augment/default_model.hpp"
#include "augment/runner.hpp"
#include "core/error.hpp"
#include "odometry/pipeline.hpp"
#include "ros_io/point_cloud.hpp"

namespace glidr::ros_node {
namespace {

using Clock = std::chrono::steady_clock;

/// The newest scan waiting to be processed: one that arrives before it is taken replaces it.
class LatestScan {
 public:
  void put(const sensor_msgs::PointCloud2::ConstPtr& cloud, NodeReport& report) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++report.received;
    if (cloud_) ++report.dropped;
    cloud_ = cloud;
    arrived_ = Clock::now();
    ready_.notify_one();
  }
  bool waiting() {
    std::lock_guard<std::mutex> lock(mutex_);
    return bool(cloud_);
  }
  /// Waits up to `timeout` for a scan.
  bool take(sensor_msgs::PointCloud2::ConstPtr& cloud, Clock::time_point& arrived, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [&] { return bool(cloud_); })) return false;
    cloud = std::move(cloud_);
    cloud_.reset();
    arrived = arrived_;
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  sensor_msgs::PointCloud2::ConstPtr cloud_;
  Clock::time_point arrived_;
};

/// Logs a kind of problem the first time only (and counts every time).
void skip(NodeReport& report, const std::string& kind, const std::string& detail) {
  if (report.skipped[kind]++ == 0)
    std::fprintf(stderr, "glidr ros: warning: skipping %s (%s); later ones are counted, not logged\n", kind.c_str(),
                 detail.c_str());
}

nav_msgs::Odometry odometry_message(const Eigen::Matrix4d& T_odom_lidar, const std_msgs::Header& cloud,
                                    const std::string& odom_frame) {
  nav_msgs::Odometry o;
  o.header.stamp = cloud.stamp;
  o.header.frame_id = odom_frame;
  o.child_frame_id = cloud.frame_id;
  const Eigen::Quaterniond q(Eigen::Matrix3d(T_odom_lidar.topLeftCorner<3, 3>()));
  o.pose.pose.position.x = T_odom_lidar(0, 3);
  o.pose.pose.position.y = T_odom_lidar(1, 3);
  o.pose.pose.position.z = T_odom_lidar(2, 3);
  o.pose.pose.orientation.x = q.x();
  o.pose.pose.orientation.y = q.y();
  o.pose.pose.orientation.z = q.z();
  o.pose.pose.orientation.w = q.w();
  return o;
}

geometry_msgs::TransformStamped transform_message(const nav_msgs::Odometry& o) {
  geometry_msgs::TransformStamped t;
  t.header = o.header;
  t.child_frame_id = o.child_frame_id;
  t.transform.translation.x = o.pose.pose.position.x;
  t.transform.translation.y = o.pose.pose.position.y;
  t.transform.translation.z = o.pose.pose.position.z;
  t.transform.rotation = o.pose.pose.orientation;
  return t;
}

/// The node's topics, made again when the master comes back (a new master knows none of them).
struct Connections {
  ros::Subscriber input;
  ros::Publisher statics, mask, odometry;
  std::optional<tf2_ros::TransformBroadcaster> tf;

  void open(ros::NodeHandle& nh, bool with_odometry, LatestScan& latest, NodeReport& report) {
    close();
    statics = nh.advertise<sensor_msgs::PointCloud2>(augment::kStaticTopic, 2);
    mask = nh.advertise<sensor_msgs::PointCloud2>(augment::kMaskTopic, 2);
    if (with_odometry) {
      odometry = nh.advertise<nav_msgs::Odometry>("/glidr/odometry", 10);
      tf.emplace();
    }
    input = nh.subscribe<sensor_msgs::PointCloud2>(
        "input", 2, [&latest, &report](const sensor_msgs::PointCloud2::ConstPtr& cloud) { latest.put(cloud, report); });
  }
  void close() {
    input.shutdown();
    statics.shutdown();
    mask.shutdown();
    odometry.shutdown();
    tf.reset();
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}

}  // namespace

nlohmann::json to_json(const NodeReport& r) {
  return {{"received", r.received},
          {"processed", r.processed},
          {"dropped", r.dropped},
          {"pending", r.pending},
          {"by_elevation", r.by_elevation},
          {"skipped", r.skipped},
          {"latency_ms",
           {{"median", percentile(r.latency_ms, 0.5)},
            {"p95", percentile(r.latency_ms, 0.95)},
            {"max", percentile(r.latency_ms, 1.0)}}},
          {"reconnects", r.reconnects}};
}

NodeReport run(const NodeOptions& options, const std::vector<std::string>& ros_args) {
  std::vector<std::string> args = {"glidr"};
  args.insert(args.end(), ros_args.begin(), ros_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  int argc = int(argv.size());
  ros::init(argc, argv.data(), "glidr", ros::init_options::NoRosout);
  if (argc > 1) throw Error("unexpected argument '" + std::string(argv[1]) + "' (ROS arguments look like name:=value)");
  if (!ros::master::check())
    throw Error("no ROS master at " + ros::master::getURI() + " (start roscore, or set ROS_MASTER_URI)");

  // roscpp waits for a master for ever when it registers a topic: no longer than we would wait.
  if (options.master_timeout_s > 0) ros::master::setRetryTimeout(ros::WallDuration(options.master_timeout_s));
  ros::NodeHandle nh, private_nh("~");
  std::string model = options.model.string(), slam_points = options.slam_points;
  bool with_odometry = options.odometry;
  if (model.empty()) private_nh.param<std::string>("model", model, "");
  if (slam_points.empty()) private_nh.param<std::string>("slam_points", slam_points, "masked");
  if (!with_odometry) private_nh.param<bool>("odometry", with_odometry, false);
  augment::SlamPoints which;
  try {
    which = augment::parse_point_set(slam_points);
  } catch (const Error& e) {
    throw Error("the parameter ~slam_points: " + std::string(e.what()));
  }
  augment::AugmentOptions augment_options;
  augment_options.threads = options.threads;
  augment::Augmenter augmenter(model.empty() ? augment::default_model() : std::filesystem::path(model),
                               augment_options);
  odometry::OdometryPipeline pipeline;

  NodeReport report;
  LatestScan latest;
  Connections connections;
  connections.open(nh, with_odometry, latest, report);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::fprintf(stderr, "glidr ros: %s -> %s (%s), %s%s (model %s)\n", nh.resolveName("input").c_str(),
               augment::kStaticTopic, augment::slam_points_name(which).c_str(), augment::kMaskTopic,
               with_odometry ? ", /glidr/odometry" : "",
               model.empty() ? augment::default_model().c_str() : model.c_str());

  // A master that went away and came back between two checks has another run id.
  const auto run_id = [] {
    std::string id;
    return ros::param::get("/run_id", id) ? id : std::string();
  };
  std::string master_run = run_id();
  auto master_checked = Clock::now();
  bool master_gone = false;
  Clock::time_point master_lost;
  while (ros::ok() && (options.max_messages == 0 || report.processed < options.max_messages)) {
    if (Clock::now() - master_checked > std::chrono::seconds(1)) {  // the master's health, once a second
      master_checked = Clock::now();
      const bool up = ros::master::check();
      const std::string run = up ? run_id() : std::string();
      if (up && !master_gone && !run.empty() && master_run.empty())
        master_run = run;                                             // a master sets its run id after it starts
      if (up && !master_gone && !run.empty() && run != master_run) {  // restarted between two checks
        master_gone = true;
        std::fprintf(stderr, "glidr ros: warning: the ROS master at %s was restarted\n", ros::master::getURI().c_str());
      }
      if (!up && !master_gone) {
        master_gone = true;
        master_lost = Clock::now();
        std::fprintf(stderr, "glidr ros: warning: the ROS master at %s went away; waiting for it\n",
                     ros::master::getURI().c_str());
      } else if (!up && options.master_timeout_s > 0 &&
                 std::chrono::duration<double>(Clock::now() - master_lost).count() > options.master_timeout_s) {
        spinner.stop();
        connections.close();
        throw Error("the ROS master at " + ros::master::getURI() + " has been gone for over " +
                    std::to_string(int(options.master_timeout_s)) + " s");
      } else if (up && master_gone) {
        master_gone = false;
        master_run = run;  // empty until the new master has set it
        connections.open(nh, with_odometry, latest, report);
        if (!connections.input)
          throw Error("could not subscribe to input at the ROS master at " + ros::master::getURI());
        ++report.reconnects;
        std::fprintf(stderr, "glidr ros: the ROS master is back; topics registered again\n");
      }
    }
    sensor_msgs::PointCloud2::ConstPtr cloud;
    Clock::time_point arrived;
    if (!latest.take(cloud, arrived, std::chrono::milliseconds(100))) continue;
    Scan scan;
    try {
      scan = ros_io::from_cloud(*cloud);
    } catch (const Error& e) {
      skip(report, "unreadable clouds", e.what());
      continue;
    }
    if (scan.empty()) {
      skip(report, "empty clouds", "no points");
      continue;
    }
    if (std::none_of(scan.begin(), scan.end(), [](const PointXYZI& p) {
          return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
        })) {
      skip(report, "clouds without a finite point", std::to_string(scan.size()) + " NaN or Inf points");
      continue;
    }
    augment::Augmented a;
    try {
      a = augmenter.raw_scan(scan, augment::RowFallback::ByElevation);
    } catch (const Error& e) {
      skip(report, "clouds the network cannot take", e.what());
      continue;
    }
    if (!a.by_elevation.empty() && report.by_elevation++ == 0) {
      std::fprintf(stderr, "glidr ros: warning: a scan projected by elevation (%s); later ones are counted\n",
                   a.by_elevation.c_str());
    }
    const auto stamp = std::int64_t(cloud->header.stamp.toNSec());  // exact: the outputs carry the input's stamp
    const Scan points = augment::slam_points(a, which);
    connections.statics.publish(ros_io::to_cloud(points, stamp, cloud->header.frame_id));
    connections.mask.publish(ros_io::to_cloud(scan, stamp, cloud->header.frame_id, &a.mask.labels));
    if (with_odometry) {
      pipeline.register_frame(points);
      const auto o = odometry_message(pipeline.poses().back(), cloud->header, options.odom_frame);
      connections.odometry.publish(o);
      connections.tf->sendTransform(transform_message(o));
    }
    ++report.processed;
    report.latency_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - arrived).count());
  }
  spinner.stop();
  report.pending = latest.waiting() ? 1 : 0;
  connections.close();
  ros::shutdown();
  return report;
}

}  // namespace glidr::ros_node
