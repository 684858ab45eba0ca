#include "train/distributed.hpp"

#include <glog/logging.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>

#include "core/error.hpp"

namespace glidr::train {
namespace {

/// $name as an integer in [lo, hi], or `fallback` when unset.
int environment_int(const char* name, int lo, int hi, int fallback) {
  const char* text = std::getenv(name);
  if (!text) return fallback;
  int value = 0;
  const char* end = text + std::strlen(text);
  const auto parsed = std::from_chars(text, end, value);
  if (*text == '\0' || parsed.ec != std::errc() || parsed.ptr != end || value < lo || value > hi) {
    throw Error(std::string(name) + "='" + text + "' is not an integer in " + std::to_string(lo) + ".." +
                std::to_string(hi));
  }
  return value;
}

bool is_loopback(const std::string& address) {
  return address == "localhost" || address.rfind("127.", 0) == 0 || address == "::1";
}

}  // namespace

int free_local_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw Error("train: cannot open a socket to find a free port");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof address;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  ::close(fd);
  if (!ok) throw Error("train: cannot find a free port on 127.0.0.1");
  return ntohs(address.sin_port);
}

namespace {

std::vector<pid_t> g_children;  // for the launcher's signal forwarding
void forward_signal(int signal) {
  for (pid_t pid : g_children)
    if (pid > 0) ::kill(pid, signal);
}

std::string describe_exit(int status) {
  if (WIFSIGNALED(status))
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "exited with status " + std::to_string(WEXITSTATUS(status));
}

}  // namespace

DistributedOptions distributed_from_environment() {
  DistributedOptions o;
  o.world_size = environment_int("WORLD_SIZE", 1, 4096, 1);
  o.rank = environment_int("RANK", 0, 4095, 0);
  o.local_rank = environment_int("LOCAL_RANK", 0, 4095, o.rank);
  if (o.rank >= o.world_size) {
    throw Error("RANK=" + std::to_string(o.rank) + " is not below WORLD_SIZE=" + std::to_string(o.world_size));
  }
  if (o.world_size == 1) return o;
  if (!std::getenv("RANK"))
    throw Error("WORLD_SIZE=" + std::to_string(o.world_size) + " needs RANK (this process's rank)");
  const char* address = std::getenv("MASTER_ADDR");
  if (!address || !*address)
    throw Error("WORLD_SIZE=" + std::to_string(o.world_size) + " needs MASTER_ADDR (rank 0's host)");
  o.master_addr = address;
  if (!std::getenv("MASTER_PORT"))
    throw Error("WORLD_SIZE=" + std::to_string(o.world_size) + " needs MASTER_PORT (rank 0's port)");
  o.master_port = environment_int("MASTER_PORT", 1, 65535, 0);
  return o;
}

std::shared_ptr<model::Collective> connect(const DistributedOptions& o) {
  if (o.world_size == 1) return std::make_shared<model::Collective>();
  const std::string who = "rank " + std::to_string(o.rank) + " of " + std::to_string(o.world_size);
  const std::string master = o.master_addr + ":" + std::to_string(o.master_port);
  const std::string seconds = std::to_string(o.timeout.count() / 1000.0).substr(0, 4) + " s";
  // c10d logs its socket failures through glog besides the exceptions that become our one line:
  // quiet unless the user set GLOG_minloglevel.
  if (!std::getenv("GLOG_minloglevel")) FLAGS_minloglevel = google::GLOG_FATAL;
  c10::intrusive_ptr<c10d::Store> store;
  try {
    c10d::TCPStoreOptions store_options;
    store_options.port = std::uint16_t(o.master_port);
    store_options.isServer = o.rank == 0;
    store_options.numWorkers = std::size_t(o.world_size);
    store_options.waitWorkers = true;
    store_options.timeout = o.timeout;
    store = c10::make_intrusive<c10d::TCPStore>(o.master_addr, store_options);
  } catch (const std::exception& e) {
    throw Error(who + ": no rendezvous at the master " + master + " within " + seconds + ": " +
                model::collective_error_line(e));
  }
  try {
    auto options = c10d::ProcessGroupGloo::Options::create(o.timeout);
    const char* interface = std::getenv("GLOO_SOCKET_IFNAME");
    if (interface && *interface)
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(interface));
    else if (is_loopback(o.master_addr))
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    options->threads = 1;  // the collectives are small and the cores are the ranks'
    return std::make_shared<model::Collective>(
        c10::make_intrusive<c10d::ProcessGroupGloo>(store, o.rank, o.world_size, options));
  } catch (const std::exception& e) {
    throw Error(who + ": cannot form the Gloo group through " + master + ": " + model::collective_error_line(e));
  }
}

std::vector<std::string> own_arguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (std::size_t start = 0; start < all.size();) {
    const auto end = all.find('\0', start);
    args.push_back(all.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return args;
}

std::string launch_local(int nproc, const std::vector<std::string>& argv, std::chrono::milliseconds grace) {
  if (nproc < 1) throw Error("train: --nproc must be positive");
  if (std::getenv("WORLD_SIZE") && environment_int("WORLD_SIZE", 1, 4096, 1) > 1) {
    throw Error("train: --nproc starts its own group; unset WORLD_SIZE (or drop --nproc under torchrun)");
  }
  const std::string port = std::to_string(free_local_port());
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  g_children.assign(std::size_t(nproc), 0);
  struct sigaction forward {
  }, old_int{}, old_term{};
  forward.sa_handler = forward_signal;
  ::sigaction(SIGINT, &forward, &old_int);
  ::sigaction(SIGTERM, &forward, &old_term);
  for (int r = 0; r < nproc; ++r) {
    const pid_t pid = ::fork();
    if (pid < 0) throw Error("train --nproc: fork failed");
    if (pid == 0) {
      ::setenv("RANK", std::to_string(r).c_str(), 1);
      ::setenv("LOCAL_RANK", std::to_string(r).c_str(), 1);
      ::setenv("WORLD_SIZE", std::to_string(nproc).c_str(), 1);
      ::setenv("MASTER_ADDR", "127.0.0.1", 1);
      ::setenv("MASTER_PORT", port.c_str(), 1);
      ::execv("/proc/self/exe", args.data());
      ::_exit(127);
    }
    g_children[std::size_t(r)] = pid;
  }
  int failed_rank = -1, running = nproc;
  std::string failure;
  auto deadline = std::chrono::steady_clock::time_point::max();
  while (running > 0) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, failed_rank < 0 ? 0 : WNOHANG);
    if (pid > 0) {
      --running;
      int rank = 0;
      while (g_children[std::size_t(rank)] != pid) ++rank;
      g_children[std::size_t(rank)] = 0;
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (!ok && failed_rank < 0) {
        failed_rank = rank;
        failure = "rank " + std::to_string(rank) + " of " + std::to_string(nproc) + " " + describe_exit(status);
        deadline = std::chrono::steady_clock::now() + grace;
      }
      continue;
    }
    if (pid < 0 && errno == EINTR) continue;
    if (pid < 0) break;
    if (std::chrono::steady_clock::now() > deadline) {
      for (int r = 0; r < nproc; ++r) {
        if (g_children[std::size_t(r)] == 0) continue;
        std::fprintf(stderr, "train: rank %d did not stop within %.0f s of rank %d's failure: killed\n", r,
                     grace.count() / 1000.0, failed_rank);
        ::kill(g_children[std::size_t(r)], SIGKILL);
      }
      deadline = std::chrono::steady_clock::time_point::max();
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  g_children.clear();
  return failure;
}

}  // namespace glidr::train
