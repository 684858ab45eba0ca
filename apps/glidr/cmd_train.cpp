// glidr train: GLiDR and its ablation baselines on paired scans.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>

#include "commands.hpp"
#include "core/error.hpp"
#include "model/network.hpp"
#include "train/distributed.hpp"
#include "train/recipe.hpp"
#include "train/trainer.hpp"

namespace glidr::cli {

void register_train(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train GLiDR (or a baseline) on paired dynamic/static range images");
  // The flags' values; each given flag overrides the recipe's option (its config.json key below).
  auto config = std::make_shared<train::TrainOptions>();
  struct Flags {
    std::string data, out, recipe = train::kDefaultRecipe, norm = "scan", topo = "paper";
    bool no_topo = false, no_return_head = false, resume = false, json = false;
    int nproc = 1;
    double dist_timeout = 30;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("--data", flags->data, "Pair data: a simulator output, or a folder with train/ and val/ pair sets")
      ->required();
  cmd->add_option("--out", flags->out, "Run folder (checkpoints, losses.csv, losses.png)")->required();
  cmd->add_option("--recipe", flags->recipe,
                  "The options to start from: a shipped recipe (recipes/NAME.json: glidr-sparse-town, the shipped "
                  "model's; paper, "
                  "the paper's; one per shipped model) or a recipe file (.json); the flags given override it")
      ->capture_default_str();
  // Defaults shown below are TrainOptions' own; the recipe's options replace them where it sets one.
  auto* epochs = cmd->add_option("--epochs", config->epochs, "Epochs");
  cmd->add_option("--batch", config->batch, "Scans per batch");
  auto* lr = cmd->add_option("--lr", config->lr, "Adam learning rate")->capture_default_str();
  auto* weight_decay =
      cmd->add_option("--weight-decay", config->weight_decay, "Adam weight decay")->capture_default_str();
  auto* min_lr = cmd->add_option("--min-lr", config->min_lr, "Cosine annealing floor")->capture_default_str();
  cmd->add_option("--height,--beams", config->net.height,
                  "Input image rows (16 sparse, 64 dense; default: the recipe's)");
  cmd->add_option("--width", config->net.width, "Input image columns")->capture_default_str();
  cmd->add_option("--arch", config->net.arch,
                  "A registered network: glidr, cnn (the ConvNets baseline), dslr (DSLR, trained in its three "
                  "stages), moves (MOVES, a latent-pair GAN with a triplet loss) or topoae (a topological "
                  "autoencoder); default: the recipe's");
  auto* stage_epochs =
      cmd->add_option("--stage-epochs", config->stage_epochs,
                      "An architecture in stages: the epochs of each, summing to --epochs (dslr: stages 1,2,3, "
                      "autoencoder, joint discriminator, adversarial; default: a sixth for stage 2, the rest halved)")
          ->delimiter(',')
          ->expected(1, 16);
  cmd->add_option("--k", config->net.k, "Neighbours per node")->capture_default_str();
  cmd->add_option("--scale", config->net.scale, "Metres per normalised unit")->capture_default_str();
  auto* residual =
      cmd->add_flag("--residual", config->net.residual, "Predict offsets from the input (not in the paper)");
  cmd->add_option("--coordinates", config->net.coordinates,
                  "How the network writes a point: xyz, or polar (its horizontal range and height, its azimuth its "
                  "column's, as DSLR's release writes a range image; not with --residual)")
      ->check(CLI::IsMember({"xyz", "polar"}));
  cmd->add_option("--input-image", config->net.input,
                  "What a range-image network (cnn, dslr, moves) reads: xyz (zeros where empty), or filled-polar "
                  "(each pixel's horizontal range and height, empty pixels filled from their neighbours, as DSLR's "
                  "and MOVES' releases read a scan)")
      ->check(CLI::IsMember({"xyz", "filled-polar"}));
  auto* topo = cmd->add_option("--topo", flags->topo,
                               "Topology loss: paper, authors-code, matched or none (default: the recipe's)");
  cmd->add_flag("--no-topo", flags->no_topo, "L1 only: the 'Graph' ablation (--topo none)");
  cmd->add_flag("--no-return-head", flags->no_return_head, "No return/no-return output per node (the paper's network)");
  cmd->add_option("--lambda-out", config->loss.lambda_out, "Weight of L_topo(output)")->capture_default_str();
  cmd->add_option("--lambda-128", config->loss.lambda_128, "Weight of L_topo(L_128)")->capture_default_str();
  cmd->add_option("--lambda-512", config->loss.lambda_512, "Weight of L_topo(L_512)")->capture_default_str();
  cmd->add_option("--lambda-return", config->loss.lambda_return, "Weight of the return head's cross-entropy")
      ->capture_default_str();
  cmd->add_option("--lambda-latent", config->loss.lambda_latent,
                  "--arch topoae: weight of the signature loss between inputs and codes")
      ->capture_default_str();
  cmd->add_option("--adversarial-scale", config->loss.adversarial_scale,
                  "--arch dslr, moves: the adversarial terms' weight times the network's own (DSLR 10, MOVES 1)")
      ->capture_default_str();
  cmd->add_option("--lambda-auto", config->lambda_auto,
                  "Set each topology weight to F x |grad L1| / |grad term| at initialisation (the lambdas then only "
                  "switch terms on or off)");
  cmd->add_option("--bn-calibration", config->bn_calibration,
                  "Training frames over which BatchNorm's statistics are recomputed before each validation (0: none)")
      ->capture_default_str();
  cmd->add_option(
         "--static-clutter", config->static_clutter,
         "Synthetic static poles and porous bushes put in each training frame's input and target, F a frame on average "
         "(not in the paper; 0: none)")
      ->capture_default_str();
  cmd->add_option("--clutter-poles", config->clutter_poles,
                  "--static-clutter: the share of poles among the structures (the rest bushes)")
      ->capture_default_str();
  auto* init = cmd->add_option(
      "--init", config->init,
      "Start from this checkpoint's weights with a fresh optimiser and schedule (a fine-tune; its network "
      "options must match the run's)");
  auto* norm =
      cmd->add_option("--loss-norm", flags->norm, "scan (per-scan sums) or element (means)")->capture_default_str();
  cmd->add_option("--max-train", config->max_train_frames, "Use at most N training frames (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-val", config->max_val_frames, "Use at most N validation frames (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", config->threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", config->seed, "Seed")->capture_default_str();
  cmd->add_flag("--resume", flags->resume, "Continue the run in --out from its last checkpoint");
  cmd->add_option(
         "--nproc", flags->nproc,
         "Train as N local processes of one data-parallel group (--batch is the global batch; --threads is each one's)")
      ->capture_default_str();
  cmd->add_option("--dist-timeout", flags->dist_timeout,
                  "Seconds a rank may be silent (rendezvous, collectives) before the others stop with an error")
      ->capture_default_str();
  cmd->add_flag("--json", flags->json, "Print the result as JSON");
  cmd->callback([=] {
    try {
      (void)model::parse_loss_norm(flags->norm);
    } catch (const Error& e) {
      throw CLI::ValidationError("--loss-norm", e.what());
    }
    try {
      (void)model::parse_topology(flags->topo);
    } catch (const Error& e) {
      throw CLI::ValidationError("--topo", e.what());
    }
    // The recipe, then each flag given, by its config.json key.
    const auto given = config->to_json();
    nlohmann::json overrides = nlohmann::json::object();
    std::vector<std::pair<std::string, std::string>> given_keys;  // (flag, its key) for the errors
    for (const auto* option : cmd->get_options()) {
      static const std::map<std::string, std::string> keys = {{"--epochs", "/epochs"},
                                                              {"--batch", "/batch"},
                                                              {"--lr", "/lr"},
                                                              {"--weight-decay", "/weight_decay"},
                                                              {"--min-lr", "/min_lr"},
                                                              {"--height", "/net/height"},
                                                              {"--width", "/net/width"},
                                                              {"--arch", "/net/arch"},
                                                              {"--stage-epochs", "/stage_epochs"},
                                                              {"--k", "/net/k"},
                                                              {"--scale", "/net/scale"},
                                                              {"--residual", "/net/residual"},
                                                              {"--coordinates", "/net/coordinates"},
                                                              {"--input-image", "/net/input"},
                                                              {"--lambda-out", "/loss/lambda_out"},
                                                              {"--lambda-128", "/loss/lambda_128"},
                                                              {"--lambda-512", "/loss/lambda_512"},
                                                              {"--lambda-return", "/loss/lambda_return"},
                                                              {"--lambda-latent", "/loss/lambda_latent"},
                                                              {"--adversarial-scale", "/loss/adversarial_scale"},
                                                              {"--lambda-auto", "/lambda_auto"},
                                                              {"--bn-calibration", "/bn_calibration"},
                                                              {"--static-clutter", "/static_clutter"},
                                                              {"--clutter-poles", "/clutter_poles"},
                                                              {"--init", "/init"},
                                                              {"--max-train", "/max_train_frames"},
                                                              {"--max-val", "/max_val_frames"},
                                                              {"--seed", "/seed"}};
      const auto key = keys.find(option->get_name());
      if (key == keys.end() || !option->count()) continue;
      const nlohmann::json::json_pointer pointer(key->second);
      overrides[pointer] = given.at(pointer);
      given_keys.emplace_back(option->get_name(), key->second.substr(key->second.rfind('/') + 1));
    }
    if (topo->count()) overrides["loss"]["topology"] = flags->topo;
    if (flags->no_topo) overrides["loss"]["topology"] = "none";
    if (flags->no_return_head) overrides["net"]["return_head"] = false;
    if (norm->count()) overrides["loss"]["norm"] = flags->norm;
    train::Recipe recipe;
    try {  // the recipe on its own: its errors are the recipe's
      recipe = train::read_recipe(flags->recipe);
      (void)train::recipe_options(recipe);
    } catch (const Error& e) {
      throw CLI::ValidationError("--recipe", e.what());
    }
    train::TrainOptions c;
    try {  // with the flags: their errors name config.json's keys
      c = train::recipe_options(recipe, overrides);
    } catch (const Error& e) {
      const std::string message = e.what();
      for (const auto& [flag, key] : given_keys)
        if (message.find(key + " must be") != std::string::npos) throw CLI::ValidationError(flag, message);
      throw CLI::ValidationError(message);
    }
    const model::Architecture& architecture = model::architecture(c.net.arch);  // known: the recipe's check
    const std::string arch = "--arch " + c.net.arch;
    // The autoencoder baselines reconstruct a scan from its code: no offsets, no GLiDR topology
    // terms (a recipe's are dropped; the flags are refused).
    if (architecture.decodes_a_code) {
      if (topo->count() && flags->topo != "none")
        throw CLI::ValidationError("--topo", arch + " has no GLiDR topology terms");
      if (residual->count())
        throw CLI::ValidationError("--residual", arch + " reconstructs a scan from its code, not offsets");
      if (flags->nproc > 1) throw CLI::ValidationError("--nproc", arch + " trains in one process");
      c.net.residual = false;
      c.loss.topology = model::Topology::None;
    }
    if (c.net.coordinates == "polar" && c.net.residual)
      throw CLI::ValidationError("--coordinates",
                                 "polar writes points, not offsets from the input: not with " +
                                     std::string(residual->count() ? "--residual" : "the recipe's residual offsets"));
    if (c.net.input != "xyz" && !architecture.reads_a_range_image)
      throw CLI::ValidationError("--input-image",
                                 c.net.input + " is for the networks that read a range image, not " + arch);
    if (architecture.own_adam) {  // the released code's optimisers
      for (const auto* o : {lr, weight_decay, min_lr})
        if (o->count())
          throw CLI::ValidationError(o->get_name(),
                                     "does not apply to " + arch + " (it uses the released code's Adam settings)");
    }
    if (architecture.stages > 1) {  // its stages
      if (stage_epochs->count() && int(c.stage_epochs.size()) != architecture.stages)
        throw CLI::ValidationError("--stage-epochs", arch + " trains in " + std::to_string(architecture.stages) +
                                                         " stages: give the epochs of each");
      if (c.stage_epochs.empty() && !flags->resume) c.stage_epochs = architecture.stage_epochs(c.epochs);
    } else if (stage_epochs->count()) {
      throw CLI::ValidationError("--stage-epochs", "is for an architecture in stages, not " + arch);
    }
    if (init->count() && flags->resume) throw CLI::ValidationError("--init", "starts a run; --resume continues one");
    if (flags->resume && !epochs->count()) c.epochs = 0;  // the saved run's
    c.data = flags->data;
    c.out = flags->out;
    c.threads = config->threads;
    const bool any_topology = (c.loss.topology != model::Topology::None &&
                               (c.loss.lambda_out > 0 || c.loss.lambda_128 > 0 || c.loss.lambda_512 > 0)) ||
                              (architecture.latent_term && c.loss.lambda_latent > 0);
    if (c.lambda_auto > 0 && !any_topology)
      throw CLI::ValidationError("--lambda-auto", "needs a topology term (--topo, a lambda > 0)");
    if (c.epochs < 1 && !flags->resume) throw CLI::ValidationError("--epochs", "must be positive");
    if (flags->nproc < 1) throw CLI::ValidationError("--nproc", "must be positive");
    if (!(flags->dist_timeout > 0 && flags->dist_timeout <= 86400))
      throw CLI::ValidationError("--dist-timeout", "must be in (0, 86400] s");
    const auto timeout = std::chrono::milliseconds(std::llround(flags->dist_timeout * 1000));
    if (flags->nproc > 1) {  // this process launches the ranks and waits for them
      if (c.batch % flags->nproc != 0) throw CLI::ValidationError("--batch", "the global batch must divide by --nproc");
      std::vector<std::string> args;
      const auto own = train::own_arguments();
      for (std::size_t i = 0; i < own.size(); ++i) {
        if (own[i] == "--nproc")
          ++i;  // and its value
        else if (own[i].rfind("--nproc=", 0) != 0)
          args.push_back(own[i]);
      }
      const auto failure = train::launch_local(flags->nproc, args, timeout + std::chrono::seconds(30));
      if (!failure.empty()) throw Error("train: " + failure);
      return;
    }
    auto environment = train::distributed_from_environment();
    environment.timeout = timeout;
    if (c.batch % environment.world_size != 0)
      throw CLI::ValidationError("--batch", "the global batch must divide by WORLD_SIZE");
    const auto group = train::connect(environment);
    const auto result = train::train(c, flags->resume, group);
    if (group->rank() != 0) return;  // rank 0 reports for the group
    nlohmann::json out = {{"out", flags->out},
                          {"epochs", result.history.size()},
                          {"best_epoch", result.best_epoch},
                          {"best_val_l1", result.best_val_l1}};
    if (!result.history.empty()) {
      const auto& last = result.history.back();
      out["last"] = {{"train_total", last.train.total},
                     {"val_total", last.val.total},
                     {"val_l1", last.val.l1},
                     {"scans_per_s", last.scans_per_s}};
      out["world_size"] = group->world_size();
      out["allreduce_ms"] = result.allreduce_ms;
    }
    if (flags->json)
      std::cout << out.dump() << "\n";
    else
      std::cout << "trained " << flags->out << ": best validation L1 " << result.best_val_l1 << " at epoch "
                << result.best_epoch << "\n";
  });
}

}  // namespace glidr::cli
