#pragma once
// `glidr train` as one of N cooperating processes, configured as torchrun configures PyTorch's:
// RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT. Rank 0 hosts c10d's TCPStore at the
// master's address; every rank joins a Gloo process group through it. `--nproc N` starts N such
// processes on this machine (launch_local).
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "model/collective.hpp"

namespace glidr::train {

struct DistributedOptions {
  int rank = 0, world_size = 1, local_rank = 0;
  std::string master_addr;
  int master_port = 0;
  /// Rendezvous and every collective: a rank silent for longer is taken for dead.
  std::chrono::milliseconds timeout = std::chrono::seconds(30);
};

/// From the environment: WORLD_SIZE unset (or 1, with RANK unset or 0) is one process. Any other
/// value must be an integer in range (RANK < WORLD_SIZE, LOCAL_RANK >= 0, MASTER_PORT in
/// 1..65535) and MASTER_ADDR set; otherwise one-line errors naming the variable.
DistributedOptions distributed_from_environment();

/// The group: a one-process Collective for world size 1; else the TCPStore rendezvous (rank 0
/// serves it) and a Gloo process group over loopback or the master's network. Fails with one
/// line when the master cannot be reached within the timeout.
std::shared_ptr<model::Collective> connect(const DistributedOptions& options);

/// Runs this program with `argv` (argv[0] its name) as ranks 0..nproc-1 of one group on this
/// machine (MASTER_ADDR 127.0.0.1, a free MASTER_PORT), each with its own RANK and LOCAL_RANK,
/// and waits for all. When a rank fails, the others are given `grace` to notice and exit, then
/// killed. Returns "" when every rank succeeded, else what became of the first that failed
/// ("rank 1 of 2 was killed by signal 9 (Killed)").
std::string launch_local(int nproc, const std::vector<std::string>& argv, std::chrono::milliseconds grace);

/// A TCP port free on 127.0.0.1 now (the kernel's choice), for a local group's MASTER_PORT.
int free_local_port();

/// This process's arguments, as the kernel has them (/proc/self/cmdline).
std::vector<std::string> own_arguments();

}  // namespace glidr::train
