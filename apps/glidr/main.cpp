// glidr: GLiDR (CVPR 2024) LiDAR augmentation, data tools, simulator and evaluation.
#include <iostream>

#include "commands.hpp"
#include "core/allocator.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"

int main(int argc, char** argv) {
  glidr::keep_freed_memory_for_reuse();
  CLI::App app{"glidr: static LiDAR scan augmentation with topological graph networks (GLiDR, CVPR 2024)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show help for every command");
  glidr::cli::register_info(app);
  glidr::cli::register_project(app);
  glidr::cli::register_convert(app);
  glidr::cli::register_simulate(app);
  glidr::cli::register_pairs(app);
#ifdef GLIDR_HAS_TORCH
  glidr::cli::register_train(app);
  glidr::cli::register_diagnose(app);
  glidr::cli::register_export(app);
  glidr::cli::register_augment(app);
  glidr::cli::register_eval(app);
  glidr::cli::register_slam_eval(app);
  glidr::cli::register_ros(app);
#endif
  glidr::cli::register_odometry(app);
  glidr::cli::register_view(app);
  glidr::cli::register_bench(app);
  // A bad $GLIDR_PROGRESS_SECONDS fails once the command line is read, before any command runs
  // (so --help still answers).
  app.parse_complete_callback([] { (void)glidr::Progress::environment_interval(0); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();  // CLI11 delegates to the chosen subcommand
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
      std::cerr << "glidr: usage: unknown command '" << argv[1] << "' (see glidr --help)\n";
      return 2;
    }
    std::cerr << "glidr: usage: " << e.what() << " (see glidr --help)\n";
    return 2;
  } catch (const glidr::Error& e) {
    std::cerr << "glidr: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "glidr: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
