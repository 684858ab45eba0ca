// Every command's output on the demo's inputs (the real KITTI sample, a town-tiny town, a small
// model trained on it) against a recorded digest of each file and each stdout: a refactoring
// must leave them byte for byte as they were. Timing figures (seconds, rates, milliseconds) are
// taken out first, the only parts that may differ between two runs.
//
// Machines differ in the last bits of float arithmetic (the same build gave other simulated scans,
// and every output downstream of them, on two of this project's machines), so golden.txt holds
// two kinds of digest: portable ones, compared on every machine, and, under a "# machine:" line
// naming the CPU they were recorded on (model and flags), the outputs that differed between two
// recorded machines, compared only on a machine of that fingerprint. The list of outputs is
// compared everywhere.
//
// Recording (after a change that is meant to alter an output, say which in the commit) keeps
// each output's kind and writes this machine's fingerprint:
//   GLIDR_RECORD_GOLDEN=tests/cli/golden.txt build/tests/test_cli --gtest_filter='Golden.*'
// GLIDR_GOLDEN_BINARY=PATH runs another glidr binary (to record with the code before a change).
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "test_util.hpp"

#ifdef GLIDR_HAS_TORCH  // the recorded run trains, evaluates and augments
namespace glidr {
namespace {

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

/// The CPU as /proc/cpuinfo names it: the first processor's model name and flags, hashed.
std::string machine_fingerprint() {
  std::ifstream in("/proc/cpuinfo");
  std::string model, flags;
  for (std::string line; std::getline(in, line) && (model.empty() || flags.empty());) {
    if (model.empty() && line.rfind("model name", 0) == 0) model = line.substr(line.find(':') + 1);
    if (flags.empty() && line.rfind("flags", 0) == 0) flags = line.substr(line.find(':') + 1);
  }
  std::ostringstream out;
  out << std::hex << fnv1a(model + "|" + flags);
  return out.str();
}

/// golden.txt: name -> digest, and the names that are machine-specific with their machine.
struct Golden {
  std::map<std::string, std::string> digests;
  std::map<std::string, bool> machine_specific;
  std::string machine;
};

Golden read_golden(const std::string& text) {
  Golden g;
  std::istringstream in(text);
  bool specific = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# machine: ", 0) == 0) {
      specific = true;
      g.machine = line.substr(11);
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string digest, name;
    if (fields >> digest >> name) {
      g.digests[name] = digest;
      g.machine_specific[name] = specific;
    }
  }
  return g;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool is_timing(const std::string& key) {
  static const std::regex timing("(seconds|_ms|_per_s|_hz|^hz|_s$|elapsed)");
  return std::regex_search(key, timing);
}

void drop_timing(nlohmann::json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (is_timing(it.key())) {
        it = j.erase(it);
      } else {
        drop_timing(it.value());
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) drop_timing(v);
  }
}

/// `text` with every occurrence of `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size())
    text.replace(at, from.size(), to);
  return text;
}

/// Text with its timing and the shared data folder's place taken out: JSON (a document, or one
/// per line) without timing keys; CSV without timing columns; the path of ../shared as $SHARED
/// (a clean clone elsewhere prints its own); anything else as it is.
std::string normalised(const std::string& raw, const std::string& name) {
  const std::string text = replaced(raw, GLIDR_SHARED_DIR, "$SHARED");
  if (nlohmann::json::accept(text)) {
    auto j = nlohmann::json::parse(text);
    drop_timing(j);
    return j.dump();
  }
  std::istringstream lines(text);
  std::string out, line;
  std::vector<bool> keep;
  bool first = true;
  while (std::getline(lines, line)) {
    if (nlohmann::json::accept(line)) {
      auto j = nlohmann::json::parse(line);
      drop_timing(j);
      out += j.dump() + "\n";
      continue;
    }
    if (name.size() > 4 && name.substr(name.size() - 4) == ".csv") {
      std::vector<std::string> cells;
      std::stringstream cut(line);
      for (std::string cell; std::getline(cut, cell, ',');) cells.push_back(cell);
      if (first) {
        for (const auto& c : cells) keep.push_back(!is_timing(c));
        first = false;
      }
      for (std::size_t k = 0; k < cells.size(); ++k)
        if (k >= keep.size() || keep[k]) out += cells[k] + ",";
      out += "\n";
      continue;
    }
    out += line + "\n";
  }
  return out;
}

bool is_text(const std::filesystem::path& p) {
  const auto ext = p.extension().string();
  return ext == ".json" || ext == ".csv" || ext == ".txt" || ext == ".md";
}

TEST(Golden, EveryCommandsOutputOnTheDemoInputsIsUnchanged) {
  test::TempDir dir;
  const char* other = std::getenv("GLIDR_GOLDEN_BINARY");
  const std::string binary = other && *other ? other : GLIDR_BINARY;
  const auto kitti = test::kitti_sample();
  const auto kitti_root = kitti.parent_path().parent_path();
  // name -> the command, run in `dir` with relative paths (no output holds a temporary path); $K is
  // the KITTI sample sequence, $R its data set root.
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"info-json", "info $K/velodyne/000000.bin --labels $K/labels/000000.label --json"},
      {"info-text", "info $K/velodyne/000000.bin --labels $K/labels/000000.label"},
      {"info-sequence", "info $K/../../../kitti-00-frames-0-49/sequences/00"},
      {"project-dense",
       "project --in $K/velodyne/000000.bin --labels $K/labels/000000.label --out p/dense.npy --png p/dense.png "
       "--json"},
      {"project-sparse",
       "project --in $K/velodyne/000000.bin --col-stride 8 --beam-stride 4 --out p/sparse.npy --png p/sparse.png"},
      {"convert-ply", "convert --in $K/velodyne/000001.bin --out p/scan.ply"},
      {"convert-bin", "convert --in p/dense.npy --out p/back.bin"},
      {"simulate", "simulate --preset town-tiny --out town --preview"},
      {"pairs", "pairs --in $R --sequence 00 --out pairs"},
      {"odometry", "odometry --in $K --out odo/poses.txt --png odo/traj.png --json"},
      {"odometry-sparse", "odometry --in $K --beam-stride 4 --json"},
      {"train",
       "train --data town --out run --epochs 1 --max-train 8 --max-val 4 --threads 2 --seed 1 --residual "
       "--no-return-head --json"},
      {"eval",
       "eval --data town --split test --models tiny=run/last.pt --with-target --per-scan --threads 2 --json "
       "e/eval.json"},
      {"eval-authors",
       "eval --data town --split test --models tiny=run/last.pt --variant authors-code --max-frames 8 --threads 2"},
      {"augment-town",
       "augment --model run/last.pt --in town/sequences/02 --sensor sim-hdl64 --max-frames 4 --out a-town --png "
       "--threads 2 --json"},
      {"augment-kitti", "augment --model run/last.pt --in $K --out a-kitti --png --ply --npy --threads 2 --json"},
      {"augment-npy", "augment --model run/last.pt --in p/dense.npy --out a-npy --threads 2 --json"},
      {"slam-eval",
       "slam-eval --data town --sequences 02 --model tiny=run/last.pt --max-frames 12 --png s --json s/slam.json"},
      {"diagnose",
       "diagnose --model run/last.pt --val-frames 4 --calibration-frames 8 --rank-frames 2 --threads 2 --json"},
  };
  for (const char* folder : {"p", "odo", "e", "s"}) std::filesystem::create_directories(dir / folder);
  std::map<std::string, std::uint64_t> digests;
  for (const auto& [name, args] : commands) {
    std::string line = args;
    for (const auto& [from, to] :
         {std::pair{std::string("$K"), kitti.string()}, {std::string("$R"), kitti_root.string()}})
      line = replaced(line, from, to);
    const std::string command =
        "cd " + dir.path().string() + " && " + binary + " " + line + " 2>" + (dir / ".stderr").string();
    std::FILE* pipe = ::popen(command.c_str(), "r");
    std::string out;
    char buffer[4096];
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    const int status = ::pclose(pipe);
    ASSERT_EQ(status, 0) << name << ": " << slurp(dir / ".stderr");
    digests["stdout/" + name] = fnv1a(normalised(out, name));
  }
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir.path())) {
    if (!entry.is_regular_file()) continue;
    const auto relative = std::filesystem::relative(entry.path(), dir.path()).string();
    const auto ext = entry.path().extension().string();
    if (relative == ".stderr" || ext == ".pt")
      continue;  // checkpoints hold their training times; their outputs are compared
    const auto bytes = slurp(entry.path());
    digests[relative] = fnv1a(is_text(entry.path()) ? normalised(bytes, relative) : bytes);
  }
  const auto golden = std::filesystem::path(GLIDR_SOURCE_DIR) / "tests/cli/golden.txt";
  const Golden expected = read_golden(slurp(golden));
  const std::string machine = machine_fingerprint();
  auto hex = [](std::uint64_t digest) {
    std::ostringstream out;
    out << std::hex << digest;
    return out.str();
  };
  if (const char* record = std::getenv("GLIDR_RECORD_GOLDEN"); record && *record) {
    std::ostringstream portable, specific;
    for (const auto& [name, digest] : digests) {
      const auto kind = expected.machine_specific.find(name);
      (kind != expected.machine_specific.end() && kind->second ? specific : portable)
          << hex(digest) << "  " << name << "\n";
    }
    std::ofstream(record)
        << "# Portable digests: compared on every machine.\n"
        << portable.str() << "# machine: " << machine << "\n"
        << "# Outputs whose bits differ between machines: compared on this machine's fingerprint only.\n"
        << specific.str();
    GTEST_SKIP() << "recorded " << digests.size() << " digests in " << record;
  }
  ASSERT_FALSE(expected.digests.empty()) << golden << " holds no digest";
  const bool same_machine = expected.machine == machine;
  int compared = 0, skipped = 0;
  for (const auto& [name, digest] : digests) {
    const auto recorded = expected.digests.find(name);
    if (recorded == expected.digests.end()) {
      ADD_FAILURE() << "new output " << name;
    } else if (same_machine || !expected.machine_specific.at(name)) {
      EXPECT_EQ(recorded->second, hex(digest)) << "output changed: " << name;
      ++compared;
    } else {
      ++skipped;
    }
  }
  for (const auto& [name, digest] : expected.digests)
    EXPECT_TRUE(digests.count(name)) << "output no longer written: " << name;
  EXPECT_GT(compared, 0);
  if (skipped) {
    std::cerr << "golden: " << compared << " digests compared; " << skipped
              << " machine-specific ones were recorded on CPU " << expected.machine << ", not this one (" << machine
              << ")\n";
  }
}

}  // namespace
}  // namespace glidr
#endif  // GLIDR_HAS_TORCH
