// glidr export: a checkpoint's inference parts (the shipped baselines' model.pt).
#include <iostream>

#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "model/checkpoint.hpp"

namespace glidr::cli {

void register_export(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("export",
                         "Write what inference needs of a checkpoint: its weights without the critic (DSLR's and "
                         "MOVES' discriminators) and its config, no optimiser state; it cannot be resumed");
  auto from = std::make_shared<std::string>(), to = std::make_shared<std::string>();
  cmd->add_option("--model", *from, "Checkpoint (a run's best.pt or last.pt)")->required();
  cmd->add_option("--out", *to, "The inference checkpoint to write")->required();
  cmd->callback([=] {
    check_output_target(*to);
    model::export_inference_checkpoint(*from, *to);
    std::cout << *to << "\n";
  });
}

}  // namespace glidr::cli
