// The live node against the real ROS parts: a roscore on a free loopback port, `rosbag play` of a
// bag made from real KITTI frames (and a partial scan), `rosbag record` of what the node
// publishes, compared message by message with `glidr augment` bag to bag on the same bag. Then
// the master is killed and started again (the node waits and registers again), bad messages are
// played (the node skips them and lives), and a master that stays away ends the node in one line.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "data/kitti.hpp"
#include "data/sequence.hpp"
#include "ros_io/bag.hpp"
#include "ros_io/convert.hpp"
#include "ros_io/loopback.hpp"
#include "ros_io/point_cloud.hpp"
#include "test_util.hpp"

namespace glidr {
namespace {

using namespace std::chrono_literals;
using test::TempDir;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A child process in its own process group, its output in files, ended (the whole group) when
/// this goes out of scope.
class Child {
 public:
  Child(const std::string& command, const std::filesystem::path& out, const std::filesystem::path& err) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const std::string line = "exec " + command + " >" + out.string() + " 2>" + err.string() + " </dev/null";
      ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);
  }
  /// SIGINT first (roscore then ends the master it started in a process group of its own), SIGKILL
  /// after 10 s.
  ~Child() {
    if (pid_ <= 0 || !running()) return;
    signal(SIGINT);
    if (wait(10s) == -2) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool running() {
    if (exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return !exited_;
  }
  void signal(int sig) { ::kill(-pid_, sig); }
  /// Waits up to `timeout` for the exit; its code, or -2 if it is still running.
  int wait(std::chrono::milliseconds timeout) {
    for (auto end = std::chrono::steady_clock::now() + timeout; running() && std::chrono::steady_clock::now() < end;)
      std::this_thread::sleep_for(50ms);
    return running() ? -2 : code_;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

/// Polls `done` for up to `timeout`.
template <class Done>
bool eventually(Done done, std::chrono::milliseconds timeout) {
  for (auto end = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < end;
       std::this_thread::sleep_for(100ms))
    if (done()) return true;
  return done();
}

/// ROS_MASTER_URI and friends on a loopback port for every child (servers listen on 127.0.0.1).
class RosEnvironment {
 public:
  RosEnvironment(const RosEnvironment&) = delete;
  explicit RosEnvironment(const TempDir& dir) : dir_(dir), port_(ros_io::free_loopback_port()) {
    std::filesystem::create_directories(dir / "ros_home");
    env_ = "env ROS_MASTER_URI=http://127.0.0.1:" + std::to_string(port_) +
           " ROS_IP=127.0.0.1 ROS_HOME=" + (dir / "ros_home").string() + " ";
  }
  std::string prefix() const { return env_; }
  std::unique_ptr<Child> roscore(const std::string& name) const {
    auto core = std::make_unique<Child>(env_ + "roscore -p " + std::to_string(port_), dir_ / (name + ".out"),
                                        dir_ / (name + ".err"));
    EXPECT_TRUE(
        eventually([&] { return std::system((env_ + "rosparam get /run_id >/dev/null 2>&1").c_str()) == 0; }, 20s))
        << "roscore did not start";
    return core;
  }
  /// Kills the master and rosout as a crash would (SIGKILL: their command lines name their logs
  /// under this test's ROS_HOME; roslaunch starts them in process groups of their own), then ends
  /// the roscore that started them.
  void kill_master(std::unique_ptr<Child>& core) const {
    std::system(("pkill -KILL -f '" + (dir_ / "ros_home" / "log").string() + "'").c_str());
    core.reset();
  }
  ~RosEnvironment() { std::system(("pkill -KILL -f '" + (dir_ / "ros_home" / "log").string() + "'").c_str()); }
  int play(const std::filesystem::path& bag) const {
    return std::system((env_ + "rosbag play -q -d 2 -r 0.5 " + bag.string() + " >/dev/null 2>&1").c_str());
  }

 private:
  const TempDir& dir_;
  int port_;
  std::string env_;
};

/// The messages of a bag by (topic, stamp in ns): their data bytes.
std::map<std::pair<std::string, std::int64_t>, std::vector<std::uint8_t>> messages(const std::filesystem::path& path) {
  rosbag::Bag bag(path.string(), rosbag::bagmode::Read);
  std::map<std::pair<std::string, std::int64_t>, std::vector<std::uint8_t>> out;
  for (const auto& m : rosbag::View(bag)) {
    const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
    if (cloud) out[{m.getTopic(), std::int64_t(cloud->header.stamp.toNSec())}] = cloud->data;
  }
  return out;
}

std::filesystem::path real_bag(const TempDir& dir) {
  const auto source = data::open_sequence(test::kitti_frames());
  std::filesystem::create_directories(dir / "seq" / "velodyne");
  for (std::size_t i = 0; i < 10; ++i)
    std::filesystem::copy_file(source.scans[i], dir / "seq" / "velodyne" / source.scans[i].filename());
  Scan partial = data::read_bin(source.scans[10]);
  partial.resize(partial.size() * 6 / 10);
  data::write_bin(dir / "seq" / "velodyne" / "000010.bin", partial);
  ros_io::sequence_to_bag(dir / "seq", dir / "scans.bag", {});
  return dir / "scans.bag";
}

/// Ends a `rosbag record` and waits for its bag (its recorder renames NAME.bag.active on exit).
void finish_recording(Child& record, const std::filesystem::path& bag) {
  record.signal(SIGINT);
  EXPECT_EQ(record.wait(10s), 0);
  EXPECT_TRUE(eventually([&] { return std::filesystem::exists(bag); }, 10s)) << bag << " was not written";
}

/// Every recorded message equals the reference's of the same topic and stamp; returns how many.
std::size_t expect_recorded_equal(const std::filesystem::path& recorded, const std::filesystem::path& reference) {
  const auto got = messages(recorded), want = messages(reference);
  for (const auto& [key, data] : got) {
    const auto found = want.find(key);
    EXPECT_TRUE(found != want.end()) << key.first << " at " << key.second << " ns is not in glidr augment's bag";
    if (found != want.end()) {
      EXPECT_TRUE(found->second == data) << key.first << " at " << key.second << " ns differs";
    }
  }
  return got.size();
}

TEST(RosNode, PublishesWhatAugmentWritesOutlivesTheBagAndTheMasterAndSkipsBadMessages) {
  TempDir dir;
  const RosEnvironment ros(dir);
  const auto bag = real_bag(dir);
  const auto reference = dir / "reference.bag";
  ASSERT_EQ(test::run_glidr("augment --in " + bag.string() + " --out " + reference.string(), dir).exit_code, 0);

  auto core = ros.roscore("roscore");
  const std::string glidr = std::string(GLIDR_BINARY);
  Child node(ros.prefix() + glidr + " ros input:=/velodyne_points --threads 2 --json", dir / "node.out",
             dir / "node.err");
  ASSERT_TRUE(
      eventually([&] { return read_text(dir / "node.err").find("-> /glidr/static") != std::string::npos; }, 60s))
      << read_text(dir / "node.err");
  {
    Child record(ros.prefix() + "rosbag record -O " + (dir / "rec.bag").string() + " /glidr/static /glidr/mask",
                 dir / "rec.out", dir / "rec.err");
    std::this_thread::sleep_for(2s);
    ASSERT_EQ(ros.play(bag), 0);
    std::this_thread::sleep_for(1s);
    finish_recording(record, dir / "rec.bag");
  }
  EXPECT_TRUE(node.running()) << "the node ended with the bag: " << read_text(dir / "node.err");
  const std::size_t first = expect_recorded_equal(dir / "rec.bag", reference);
  EXPECT_GE(first, 2 * 6u) << "of 11 scans a topic";  // a loaded machine may drop some; the rest are compared

  // The master goes away and comes back on the same port: the node waits and registers again.
  ros.kill_master(core);
  ASSERT_TRUE(eventually([&] { return read_text(dir / "node.err").find("went away") != std::string::npos; }, 10s))
      << read_text(dir / "node.err");
  EXPECT_TRUE(node.running());
  core = ros.roscore("roscore-again");
  ASSERT_TRUE(eventually([&] { return read_text(dir / "node.err").find("is back") != std::string::npos; }, 10s))
      << read_text(dir / "node.err");
  {
    // Bad messages first (a cloud without z, an empty one, NaN only, a partial message), then good ones.
    const Scan nan_only(100, {NAN, NAN, NAN, 0.f});
    auto no_z = ros_io::to_cloud(Scan(10, {1.f, 2.f, 3.f, 0.f}), 1000000000, "velodyne");
    no_z.fields.erase(no_z.fields.begin() + 2);
    auto partial = ros_io::to_cloud(Scan(10, {1.f, 2.f, 3.f, 0.f}), 3000000000, "velodyne");
    partial.data.resize(50);
    rosbag::Bag bad((dir / "bad.bag").string(), rosbag::bagmode::Write);
    bad.write("/velodyne_points", ::ros::Time(1), no_z);
    bad.write("/velodyne_points", ::ros::Time(1.5), ros_io::to_cloud({}, 1500000000, "velodyne"));
    bad.write("/velodyne_points", ::ros::Time(2), ros_io::to_cloud(nan_only, 2000000000, "velodyne"));
    bad.write("/velodyne_points", ::ros::Time(3), partial);
    bad.close();
  }
  {
    Child record(ros.prefix() + "rosbag record -O " + (dir / "rec2.bag").string() + " /glidr/static /glidr/mask",
                 dir / "rec2.out", dir / "rec2.err");
    std::this_thread::sleep_for(2s);
    ASSERT_EQ(ros.play(dir / "bad.bag"), 0);
    ASSERT_EQ(ros.play(bag), 0);
    std::this_thread::sleep_for(1s);
    finish_recording(record, dir / "rec2.bag");
  }
  EXPECT_TRUE(node.running()) << read_text(dir / "node.err");
  EXPECT_GE(expect_recorded_equal(dir / "rec2.bag", reference), 2 * 6u);

  node.signal(SIGINT);
  ASSERT_EQ(node.wait(20s), 0) << read_text(dir / "node.err");
  const auto report = nlohmann::json::parse(read_text(dir / "node.out"));
  EXPECT_EQ(report["reconnects"], 1);
  EXPECT_GE(report["by_elevation"].get<int>(), 1);                        // the partial scan, at least once
  EXPECT_EQ(report["skipped"]["unreadable clouds"], 2) << report.dump();  // no z; the partial message
  EXPECT_EQ(report["skipped"]["empty clouds"], 1) << report.dump();
  EXPECT_EQ(report["skipped"]["clouds without a finite point"], 1) << report.dump();
  EXPECT_EQ(report["received"].get<int>(),
            report["processed"].get<int>() + report["dropped"].get<int>() + 4 + report["pending"].get<int>())
      << report.dump();
  const std::string err = read_text(dir / "node.err");
  EXPECT_EQ(err.find("skipping empty clouds"), err.rfind("skipping empty clouds"));  // logged once a kind
}

TEST(RosNode, TheLaunchFileStartsTheNodeWithItsParameters) {
  TempDir dir;
  const RosEnvironment ros(dir);
  auto core = ros.roscore("roscore");
  Child launch(ros.prefix() + "ROS_PACKAGE_PATH=" + GLIDR_ROS_PACKAGE_PATH +
                   " roslaunch glidr glidr.launch input:=/points slam_points:=hybrid",
               dir / "launch.out", dir / "launch.err");
  // output="screen": the node's stderr is roslaunch's.
  ASSERT_TRUE(eventually(
      [&] { return read_text(dir / "launch.err").find("/points -> /glidr/static") != std::string::npos; }, 60s))
      << read_text(dir / "launch.out") << read_text(dir / "launch.err");
  EXPECT_NE(read_text(dir / "launch.err").find("-> /glidr/static (hybrid)"), std::string::npos)
      << read_text(dir / "launch.err");  // the node took it
  launch.signal(SIGINT);
  EXPECT_EQ(launch.wait(30s), 0);
  EXPECT_NE(read_text(dir / "launch.err").find("scans received"), std::string::npos)
      << read_text(dir / "launch.err");  // its shutdown report
}

TEST(RosNode, NoMasterOrOneThatStaysAwayIsOneLineAndExitOne) {
  TempDir dir;
  const RosEnvironment ros(dir);
  const std::string glidr = std::string(GLIDR_BINARY);
  const auto none = test::run_glidr("ros input:=/points", dir, ros.prefix());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no ROS master at http://127.0.0.1:"), std::string::npos) << none.err;
  EXPECT_EQ(std::count(none.err.begin(), none.err.end(), '\n'), 1) << none.err;
  const auto bad_flag = test::run_glidr("ros --slam-points everything", dir, ros.prefix());
  EXPECT_EQ(bad_flag.exit_code, 2) << bad_flag.err;
  const auto guarded = test::run_glidr("ros --slam-points guarded", dir, ros.prefix());
  EXPECT_EQ(guarded.exit_code, 2) << guarded.err;
  EXPECT_NE(guarded.err.find("experimental"), std::string::npos) << guarded.err;
  EXPECT_EQ(std::count(guarded.err.begin(), guarded.err.end(), '\n'), 1) << guarded.err;
  auto core = ros.roscore("roscore");
  // A private parameter given as _name:=value stays on the server: this node gets a name of its own.
  const auto bad_param = test::run_glidr("ros __name:=bad _slam_points:=everything", dir, ros.prefix());
  EXPECT_EQ(bad_param.exit_code, 1) << bad_param.err;
  EXPECT_NE(bad_param.err.find("slam_points"), std::string::npos) << bad_param.err;
  Child node(ros.prefix() + glidr + " ros --master-timeout 2", dir / "node.out", dir / "node.err");
  ASSERT_TRUE(
      eventually([&] { return read_text(dir / "node.err").find("-> /glidr/static") != std::string::npos; }, 60s))
      << read_text(dir / "node.err");
  ros.kill_master(core);
  EXPECT_EQ(node.wait(20s), 1);
  const std::string err = read_text(dir / "node.err");
  EXPECT_NE(err.find("glidr: error: the ROS master at http://127.0.0.1:"), std::string::npos) << err;
  EXPECT_NE(err.find("gone for over 2 s"), std::string::npos) << err;
}

}  // namespace
}  // namespace glidr
