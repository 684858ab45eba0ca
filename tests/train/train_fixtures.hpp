#pragma once
// What the trainer's tests share: a small simulated data set and network, a run's weights, and
// a glidr run killed at a chosen progress line.
#include <torch/torch.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
#include <string>
#include <vector>

#include "model/checkpoint.hpp"
#include "sim/simulate.hpp"
#include "test_util.hpp"
#include "train/train_config.hpp"

namespace glidr::train {

/// A small simulated data set and a small network, so that training takes seconds.
inline TrainOptions tiny_config(const test::TempDir& dir) {
  if (!std::filesystem::exists(dir / "data/dataset.json")) {
    sim::SimulateOptions sim;
    sim.out = dir / "data";
    sim.sequences = 2;
    sim.frames = 6;
    sim::simulate(sim);
  }
  TrainOptions config;
  config.data = dir / "data";
  config.out = dir / "run";
  config.epochs = 2;
  config.batch = 3;
  config.threads = 2;
  config.seed = 7;
  config.net.widths = {8, 16, 16, 32};
  config.net.decoder = {16, 8, 8};
  config.net.k = 6;
  return config;
}

inline std::map<std::string, torch::Tensor> weights(const std::filesystem::path& checkpoint) {
  auto net = model::load_generator(checkpoint);
  std::map<std::string, torch::Tensor> out;
  for (const auto& item : net.module()->named_parameters()) out[item.key()] = item.value().clone();
  for (const auto& item : net.module()->named_buffers()) out[item.key()] = item.value().clone();
  return out;
}

/// Starts `glidr ARGS`, reads its stderr until `marker` appears and kills it there with SIGKILL.
/// True when the marker was seen and the run died of the signal (it had not finished).
inline bool kill_train_at(const std::vector<std::string>& args, const std::string& marker) {
  int err[2];
  if (::pipe(err) != 0) return false;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("GLIDR_PROGRESS_SECONDS", "0", 1);  // a progress line after every batch
    ::dup2(err[1], 2);
    ::close(err[0]);
    ::close(err[1]);
    std::vector<char*> argv = {const_cast<char*>(GLIDR_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(GLIDR_BINARY, argv.data());
    ::_exit(127);
  }
  ::close(err[1]);
  std::string seen;
  char buffer[4096];
  while (seen.find(marker) == std::string::npos) {
    const ssize_t n = ::read(err[0], buffer, sizeof buffer);
    if (n <= 0) break;
    seen.append(buffer, std::size_t(n));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(err[0]);
  return seen.find(marker) != std::string::npos && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

}  // namespace glidr::train
