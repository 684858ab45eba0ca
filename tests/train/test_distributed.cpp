// Data-parallel training over c10d/Gloo (train/distributed.hpp): two ranks at half the batch
// train the model one process trains; a resumed group equals an uninterrupted one; a rank
// killed or hung stops the other within the timeout, with one line, and a checkpoint that loads.
#include <torch/torch.h>

#include <fcntl.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "model/threads.hpp"
#include "train/batches.hpp"
#include "train/distributed.hpp"
#include "train/pair_tensors.hpp"
#include "train/train_fixtures.hpp"

namespace glidr::train {
namespace {

using Clock = std::chrono::steady_clock;

/// A town-tiny data set of 12 training frames, and runs of the full-size network on 9 of them:
/// at the global batch 8, a batch of 8 and one of 1 (the second rank's part of it empty).
class Distributed : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::SimulateOptions sim;
    sim.out = dir_ / "data";
    sim.sequences = 2;
    sim.frames = 12;
    sim::simulate(sim);
    ASSERT_GE(load_pairs(split_dir(dir_ / "data", "train"), 16, 128).frames(), 9);
  }
  std::vector<std::string> args(const std::string& out, int epochs) const {
    return {"train",
            "--data",
            (dir_ / "data").string(),
            "--out",
            (dir_ / out).string(),
            "--epochs",
            std::to_string(epochs),
            "--batch",
            "8",
            "--max-train",
            "9",
            "--max-val",
            "3",
            "--k",
            "6",
            "--threads",
            "1",
            "--seed",
            "7"};
  }
  std::string command(const std::string& out, int epochs, const std::string& extra = "") const {
    std::string line;
    for (const auto& a : args(out, epochs)) line += a + " ";
    return line + extra;
  }
  test::GlidrRun run(const std::string& out, int epochs, const std::string& extra = "") const {
    return test::run_glidr(command(out, epochs, extra), dir_);
  }
  test::TempDir dir_;
};

double relative_difference(const torch::Tensor& a, const torch::Tensor& b) {
  const double scale = std::max(b.to(torch::kDouble).norm().item<double>(), 1e-12);
  return (a.to(torch::kDouble) - b.to(torch::kDouble)).norm().item<double>() / scale;
}

/// Each parameter's gradient of one training step's loss on frames `index` of `data`: in one
/// process, or (world 2) on this rank's part, summed over the ranks as the trainer sums them.
std::vector<torch::Tensor> step_gradients(model::Generator& net, const PairTensors& data, const torch::Tensor& index,
                                          const TrainOptions& config,
                                          const std::shared_ptr<const model::Collective>& group) {
  net.set_collective(group);
  net.module()->train();
  net.module()->zero_grad();
  batch_loss(net, rank_batch(data, index, config.net.scale, *group), config.loss).total.backward();
  group->sum_gradients(net.module()->parameters());
  std::vector<torch::Tensor> grads;
  for (const auto& p : net.module()->parameters()) grads.push_back(p.grad().clone());
  return grads;
}

TEST(DistributedStep, TheRanksGradientsSumToTheWholeBatchsIncludingAnEmptyPart) {
  test::TempDir dir;
  TrainOptions config = tiny_config(dir);
  const model::ComputeThreads threads(1);
  const auto data = load_pairs(split_dir(config.data, "train"), config.net.height, config.net.width, 5);
  for (const auto norm : {model::LossNorm::Scan, model::LossNorm::Element}) {
    // Three frames (two and one), and one (one and none).
    for (const auto& index : {torch::tensor({4, 0, 2}, torch::kInt64), torch::tensor({3}, torch::kInt64)}) {
      SCOPED_TRACE(model::loss_norm_name(norm) + ", " + std::to_string(index.size(0)) + " frames");
      config.loss.norm = norm;
      torch::manual_seed(1);
      model::Generator whole(config.net), part0(config.net), part1(config.net);
      for (auto* net : {&part0, &part1}) {
        torch::NoGradGuard no_grad;
        const auto from = whole.module()->parameters(), to = net->module()->parameters();
        for (std::size_t i = 0; i < from.size(); ++i) to[i].copy_(from[i]);
      }
      const auto reference = step_gradients(whole, data, index, config, std::make_shared<model::Collective>());

      const std::string port = std::to_string(free_local_port());
      std::vector<torch::Tensor> g0, g1;
      auto rank = [&](int r, model::Generator& net, std::vector<torch::Tensor>& grads) {
        DistributedOptions options;
        options.rank = r;
        options.world_size = 2;
        options.master_addr = "127.0.0.1";
        options.master_port = std::stoi(port);
        options.timeout = std::chrono::seconds(20);
        grads = step_gradients(net, data, index, config, connect(options));
      };
      std::thread second(rank, 1, std::ref(part1), std::ref(g1));
      rank(0, part0, g0);
      second.join();
      ASSERT_EQ(g0.size(), reference.size());
      for (std::size_t i = 0; i < reference.size(); ++i) {
        EXPECT_TRUE(torch::equal(g0[i], g1[i]))
            << whole.module()->named_parameters()[i].key() << ": the ranks' sums differ";
        EXPECT_LE(relative_difference(g0[i], reference[i]), 1e-5) << whole.module()->named_parameters()[i].key();
      }
    }
  }
}

/// losses.csv as numbers by column name, a row per epoch.
std::map<std::string, std::vector<double>> losses(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  std::stringstream cut(header);
  for (std::string name; std::getline(cut, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> columns;
  for (std::string row; std::getline(in, row);) {
    std::stringstream cells(row);
    std::string cell;
    for (std::size_t i = 0; i < names.size() && std::getline(cells, cell, ','); ++i)
      columns[names[i]].push_back(std::stod(cell));
  }
  return columns;
}

/// The same weights and buffers: bit for bit (tolerance 0), or as a whole, |a - b| / |b| over
/// every value of the model. (Per tensor, BatchNorm's shifts differ most, 0.8-1.5e-3 here after
/// four steps, the largest weights 1.7e-4: the shifts' gradients are small sums that cancel, which
/// Adam's normalised step magnifies.)
void expect_same_weights(const std::filesystem::path& a, const std::filesystem::path& b, double tolerance) {
  const auto wa = weights(a), wb = weights(b);
  ASSERT_EQ(wa.size(), wb.size());
  std::vector<torch::Tensor> all_a, all_b;
  for (const auto& [name, tensor] : wb) {
    ASSERT_TRUE(wa.count(name)) << name;
    if (tolerance == 0) {
      EXPECT_TRUE(torch::equal(wa.at(name), tensor)) << name;
    }
    all_a.push_back(wa.at(name).to(torch::kDouble).reshape({-1}));
    all_b.push_back(tensor.to(torch::kDouble).reshape({-1}));
  }
  if (tolerance > 0) {
    const double difference = relative_difference(torch::cat(all_a), torch::cat(all_b));
    std::fprintf(stderr, "the models' relative difference: %.3g\n", difference);
    EXPECT_LE(difference, tolerance);
  }
}

TEST_F(Distributed, TwoRanksOfBatch4TrainTheModelOfOneProcessOfBatch8AndResumeExactly) {
  // With static clutter, whose structures each rank must draw for its own frames (train/clutter.hpp).
  const std::string clutter = " --static-clutter 4";
  const auto one = run("one", 2, clutter);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = run("two", 2, "--nproc 2 --json" + clutter);
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(two.err.find("rank 1/2 train epoch 2/2"), std::string::npos) << "progress lines name the rank";
  const auto result = nlohmann::json::parse(two.out);  // one line, rank 0's
  EXPECT_EQ(result.at("world_size"), 2);
  EXPECT_GT(result.at("allreduce_ms").get<double>(), 0.0);

  // The batch split rounds differently, and Adam's normalised steps magnify it, by an amount that
  // depends on OpenBLAS's kernels: 4e-6 with its own choice on the development CPU, 1.5e-4 with
  // OPENBLAS_CORETYPE=Haswell. The one-step gradients above are the sharp check (1e-5).
  expect_same_weights(dir_ / "two/last.pt", dir_ / "one/last.pt", 5e-4);
  const auto l1 = losses(dir_ / "one/losses.csv"), l2 = losses(dir_ / "two/losses.csv");
  ASSERT_EQ(l1.at("val_l1").size(), 2u);
  // Validation within 1e-4 (the topology terms alone, MST lengths of near-zero outputs, within a
  // few 1e-4); the training means within 1e-3: epoch 2's include a batch of one frame, whose
  // per-scan L1 moves most with the weights' last bits. Epoch 1's first step is bit-exact forward.
  for (const char* column : {"train_total", "train_l1", "train_return", "val_total", "val_l1", "val_return"}) {
    ASSERT_EQ(l2.at(column).size(), 2u) << column;
    const double tolerance = std::string(column).rfind("val_", 0) == 0 ? 1e-4 : 1e-3;
    for (std::size_t e = 0; e < 2; ++e)
      EXPECT_NEAR(l2.at(column)[e], l1.at(column)[e], tolerance * std::abs(l1.at(column)[e])) << column;
  }
  std::ifstream config(dir_ / "two/config.json");
  EXPECT_EQ(nlohmann::json::parse(config).at("world_size"), 2);

  // Stopped after one epoch, then the group resumed: the uninterrupted group's model, bit for bit.
  ASSERT_EQ(run("resumed", 1, "--nproc 2" + clutter).exit_code, 0);
  const auto resumed = run("resumed", 2, "--nproc 2 --resume");  // the saved config keeps the clutter
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  expect_same_weights(dir_ / "resumed/last.pt", dir_ / "two/last.pt", 0);
}

/// The pids of `parent`'s children.
std::vector<pid_t> children_of(pid_t parent) {
  std::ifstream in("/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) + "/children");
  std::vector<pid_t> pids;
  for (pid_t pid; in >> pid;) pids.push_back(pid);
  return pids;
}

/// Starts `glidr ARGS` with `environment` added, its stderr into `err`; returns its pid.
pid_t start_glidr(const std::vector<std::string>& args, const std::vector<std::string>& environment,
                  const std::filesystem::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("GLIDR_PROGRESS_SECONDS", "0", 1);
    for (const auto& e : environment) ::putenv(const_cast<char*>(e.c_str()));
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    std::vector<char*> argv = {const_cast<char*>(GLIDR_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(GLIDR_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Waits for `pid` at most `limit`; its exit status, or -1 (then it is killed).
int wait_at_most(pid_t pid, std::chrono::seconds limit) {
  const auto deadline = Clock::now() + limit;
  int status = 0;
  while (Clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

int error_lines(const std::string& err) {
  int n = 0;
  for (std::size_t at = 0; (at = err.find("glidr: error:", at)) != std::string::npos; ++at) ++n;
  return n;
}

TEST_F(Distributed, ARankKilledMidEpochStopsTheGroupAndTheRunResumesAsIfNothingHappened) {
  const auto straight = run("straight", 3, "--nproc 2");
  ASSERT_EQ(straight.exit_code, 0) << straight.err;

  auto launcher_args = args("killed", 3);
  launcher_args.insert(launcher_args.end(), {"--nproc", "2", "--dist-timeout", "20"});
  const auto err = dir_ / "killed.err";
  const pid_t launcher = start_glidr(launcher_args, {}, err);
  // Rank 1 killed one batch into epoch 2.
  const auto give_up = Clock::now() + std::chrono::seconds(120);
  while (slurp(err).find("rank 1/2 train epoch 2/3  1/") == std::string::npos && Clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::vector<pid_t> ranks = children_of(launcher);
  ASSERT_EQ(ranks.size(), 2u) << slurp(err);
  for (pid_t pid : ranks) {  // rank 1: the child whose environment says RANK=1
    const auto environment = std::string(1, '\0') + slurp("/proc/" + std::to_string(pid) + "/environ");
    if (environment.find(std::string("\0RANK=1\0", 8)) != std::string::npos) ::kill(pid, SIGKILL);
  }
  const auto killed_at = Clock::now();
  EXPECT_EQ(wait_at_most(launcher, std::chrono::seconds(90)), 1) << slurp(err);
  EXPECT_LT(Clock::now() - killed_at, std::chrono::seconds(60));
  const auto text = slurp(err);
  EXPECT_NE(text.find("glidr: error: train: rank 1 of 2 was killed by signal 9"), std::string::npos) << text;
  EXPECT_NE(text.find("rank 0 of 2: lost the group"), std::string::npos) << text;  // the survivor's one line
  // The last checkpoint is whole and loads; nothing half-written is left.
  EXPECT_EQ(model::read_checkpoint_meta(dir_ / "killed/last.pt").epochs_done, 1);
  EXPECT_NO_THROW(model::load_generator(dir_ / "killed/last.pt"));
  const auto resumed = run("killed", 3, "--nproc 2 --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  expect_same_weights(dir_ / "killed/last.pt", dir_ / "straight/last.pt", 0);
  for (const auto& entry : std::filesystem::directory_iterator(dir_ / "killed"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST_F(Distributed, AHungRankMakesTheOtherExitWithinTheTimeout) {
  // Two ranks started as torchrun starts them, from the environment.
  const std::string port = std::to_string(free_local_port());
  std::vector<pid_t> pids;
  for (int r = 0; r < 2; ++r) {
    auto a = args("hung", 3);
    a.insert(a.end(), {"--dist-timeout", "5"});
    pids.push_back(
        start_glidr(a, {"WORLD_SIZE=2", "RANK=" + std::to_string(r), "MASTER_ADDR=127.0.0.1", "MASTER_PORT=" + port},
                    dir_ / ("hung-" + std::to_string(r) + ".err")));
  }
  const auto give_up = Clock::now() + std::chrono::seconds(120);
  while (slurp(dir_ / "hung-1.err").find("rank 1/2 train epoch 1/3  1/") == std::string::npos && Clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pids[1], SIGSTOP);
  const auto stopped_at = Clock::now();
  EXPECT_EQ(wait_at_most(pids[0], std::chrono::seconds(60)), 1);
  EXPECT_LT(Clock::now() - stopped_at, std::chrono::seconds(60));
  ::kill(pids[1], SIGKILL);
  wait_at_most(pids[1], std::chrono::seconds(10));
  const auto err = slurp(dir_ / "hung-0.err");
  EXPECT_EQ(error_lines(err), 1) << err;
  EXPECT_NE(err.find("glidr: error: rank 0 of 2: lost the group"), std::string::npos) << err;
}

}  // namespace
}  // namespace glidr::train
