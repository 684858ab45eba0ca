// libFuzzer driver for the checkpoint reader and the training config inside it, chosen at compile
// time by GLIDR_FUZZ_CHECKPOINT (see fuzz/CMakeLists.txt):
//   checkpoint  the input as a checkpoint file: its metadata, the training config and network
//               options it holds (bounds-checked before anything is built), then the network
//               built from them with the weights loaded, as `glidr augment` and `--resume` do;
//   config      the input as the config's JSON text, as read back on --resume.
// Only glidr::Error may come out; anything else (a crash, a sanitizer report, another exception,
// a huge allocation) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "model/checkpoint.hpp"
#include "train/trainer.hpp"

namespace {

const std::filesystem::path& scratch() {
  static const auto path = std::filesystem::temp_directory_path() / ("glidr-fuzz-" + std::to_string(::getpid()) + ".pt");
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace glidr;
  const std::string mode = GLIDR_FUZZ_CHECKPOINT;
  try {
    if (mode == "config") {
      const auto json = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
      if (!json.is_discarded()) train::TrainOptions::from_json(json, "fuzz-config.json");
      return 0;
    }
    std::FILE* f = std::fopen(scratch().c_str(), "wb");
    if (!f) return 0;
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
    const auto meta = model::read_checkpoint_meta(scratch());
    train::TrainOptions::from_json(meta.config, scratch());
    model::load_generator(scratch());
  } catch (const Error&) {
    // the one-line error a user sees: fine
  }
  return 0;
}
