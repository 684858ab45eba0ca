// The bad-input suite, through the real glidr binary: for every command and each class of bad
// input (truncated, misaligned, wrong dtype, wrong shape, NaN/Inf, empty, missing, unwritable,
// mismatched counts, corrupt or truncated checkpoint), the exit code, exactly one line on stderr
// naming the file, and an output folder left exactly as it was. Then the disk-full cases: a
// small tmpfs (or, where mounting is not allowed, a file-size limit) under `simulate` and
// `augment`, which must fail clearly and leave no partial file.
#include <sys/mount.h>

#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "data/kitti.hpp"
#include "data/npy.hpp"
#include "data/pcd.hpp"
#include "ros_io/bag.hpp"
#include "ros_io/convert.hpp"
#include "test_util.hpp"

namespace glidr {
namespace {

using test::TempDir;

std::string model_path() { return std::string(GLIDR_SOURCE_DIR) + "/models/graph-sparse-town/model.pt"; }
std::string scan0() { return (test::kitti_sample() / "velodyne" / "000000.bin").string(); }

/// Every file under `folder` with its size: what "left exactly as it was" compares.
std::map<std::string, std::uintmax_t> listing(const std::filesystem::path& folder) {
  std::map<std::string, std::uintmax_t> out;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(folder, ec);
       it != std::filesystem::recursive_directory_iterator(); ++it)
    out[std::filesystem::relative(it->path(), folder).string()] = it->is_regular_file() ? it->file_size() : 0;
  return out;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The bad inputs, made once per test in `dir/in`.
struct BadInputs {
  explicit BadInputs(const TempDir& dir) : root(dir / "in") {
    std::filesystem::create_directories(root);
    const auto real = data::read_bin(scan0());
    test::write_bytes(root / "truncated.bin", slurp(scan0()).substr(0, 1000 * 16 + 7));
    test::write_bytes(root / "misaligned.bin", std::string(16 * 5 + 3, '\0'));
    test::write_bytes(root / "empty.bin", "");
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    data::write_bin(root / "nonfinite.bin", Scan(500, {nan, inf, nan, 0}));
    Scan reversed(real.rbegin(), real.rend());  // a real scan out of its recorded order: no lasers to find
    data::write_bin(root / "reversed.bin", reversed);
    data::write_labels(root / "few.label", std::vector<std::uint32_t>(10, 40));
    test::write_bytes(root / "truncated.label", std::string(4 * 10 + 2, '\0'));
    const std::vector<float> image(3 * 16 * 128, 1.f);
    std::vector<std::int32_t> ints(image.size(), 1);
    data::write_npy(root / "int32.npy", data::DType::Int32, {3, 16, 128}, ints.data());
    data::write_npy(root / "shape.npy", data::DType::Float32, {5, 7}, image.data());
    data::write_npy(root / "good.npy", data::DType::Float32, {3, 16, 128}, image.data());
    test::write_bytes(root / "truncated.npy", slurp(root / "good.npy").substr(0, 3000));
    std::vector<float> nans(image.size(), nan);
    data::write_npy(root / "nan.npy", data::DType::Float32, {3, 16, 128}, nans.data());
    test::write_bytes(root / "corrupt.pt", std::string(4096, 'x'));
    test::write_bytes(root / "truncated.pt", slurp(model_path()).substr(0, 100000));
    test::write_bytes(root / "empty.pt", "");
    // Ensemble manifests (augment/ensemble.hpp): a member missing, one corrupt, a manifest not JSON.
    test::write_bytes(root / "ensemble-missing.json", "{\"ensemble\": [\"" + model_path() + "\", \"none.pt\"]}");
    test::write_bytes(root / "ensemble-corrupt.json", "{\"ensemble\": [\"" + model_path() + "\", \"corrupt.pt\"]}");
    test::write_bytes(root / "ensemble-junk.json", "{\"ensemble\": ");
    // A sequence whose labels do not match its scans in number, one whose poses are cut short.
    for (const char* name : {"seq-labels", "seq-poses"}) {
      std::filesystem::create_directories(root / name / "velodyne");
      std::filesystem::create_directories(root / name / "labels");
      for (int i = 0; i < 2; ++i)
        std::filesystem::copy_file(scan0(), root / name / "velodyne" / ("00000" + std::to_string(i) + ".bin"));
      std::filesystem::copy_file(test::kitti_sample() / "labels" / "000000.label",
                                 root / name / "labels" / "000000.label");
    }
    std::filesystem::copy_file(test::kitti_sample() / "labels" / "000001.label",
                               root / "seq-poses" / "labels" / "000001.label");
    test::write_bytes(root / "seq-poses" / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.5 0 1 0\n");
    std::filesystem::create_directories(root / "pairs-root" / "sequences");
    std::filesystem::copy(root / "seq-labels", root / "pairs-root" / "sequences" / "00",
                          std::filesystem::copy_options::recursive);
    std::filesystem::create_directories(root / "corrupt-run");
    test::write_bytes(root / "corrupt-run" / "last.pt", "PK\3\4 not really a zip");
    std::filesystem::create_directories(root / "empty-dir");
    // A sequence with an empty second frame; pair files numbered beyond a long, and twice.
    std::filesystem::create_directories(root / "seq-empty-frame" / "velodyne");
    std::filesystem::copy_file(scan0(), root / "seq-empty-frame" / "velodyne" / "000000.bin");
    test::write_bytes(root / "seq-empty-frame" / "velodyne" / "000001.bin", "");
    for (const auto& [folder, numbers] : {std::pair{"pairs-long", std::vector<std::string>{"99999999999999999999"}},
                                          std::pair{"pairs-twice", std::vector<std::string>{"1", "01"}}}) {
      std::filesystem::create_directories(root / folder);
      for (const auto& number : numbers)
        for (const char* prefix : {"d", "s"})
          std::filesystem::copy_file(root / "good.npy", root / folder / (prefix + number + ".npy"));
    }
  }
  std::string operator/(const std::string& name) const { return (root / name).string(); }
  std::filesystem::path root;
};

/// PCD files and bags gone wrong: a body cut short, a compressed body that is not LZF, text
/// named .bag, a real bag cut in half, a bag with two PointCloud2 topics.
void make_pcd_and_bag_inputs(const std::filesystem::path& root) {
  const auto real = data::read_bin(scan0());
  data::write_pcd(root / "real.pcd", real);
  test::write_bytes(root / "truncated.pcd", slurp(root / "real.pcd").substr(0, 4000));
  test::write_bytes(root / "corrupt.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nDATA binary_compressed\n" +
                                              std::string("\x05\0\0\0\x18\0\0\0", 8) +
                                              std::string("\x40\xff\0\0\0", 5));
  test::write_bytes(root / "text.bag", "not a bag at all\n");
  std::filesystem::create_directories(root / "seq-truncated-pcd" / "velodyne");
  std::filesystem::copy_file(root / "truncated.pcd", root / "seq-truncated-pcd" / "velodyne" / "000000.pcd");
  ros_io::sequence_to_bag(test::kitti_sample(), root / "real.bag", {});
  test::write_bytes(root / "cut.bag", slurp(root / "real.bag").substr(0, 300000));
  ros_io::BagWriter two(root / "two.bag");
  two.write("/a", {100000000, "v", Scan(real.begin(), real.begin() + 1000)});
  two.write("/b", {100000000, "v", Scan(real.begin(), real.begin() + 1000)});
  two.commit();
}

struct Case {
  std::string what;  // the class of bad input
  std::string args;  // the command line, with IN/ for the inputs and OUT/ for the output folder
  int exit_code;
  std::string names;  // what the one line must name
};

std::string expand(std::string text, const BadInputs& in, const std::filesystem::path& out) {
  for (std::size_t at; (at = text.find("IN/")) != std::string::npos;) text.replace(at, 3, in.root.string() + "/");
  for (std::size_t at; (at = text.find("OUT/")) != std::string::npos;) text.replace(at, 4, out.string() + "/");
  for (std::size_t at; (at = text.find("MODEL")) != std::string::npos;) text.replace(at, 5, model_path());
  for (std::size_t at; (at = text.find("SCAN")) != std::string::npos;) text.replace(at, 4, scan0());
  for (std::size_t at; (at = text.find("KITTI")) != std::string::npos;)
    text.replace(at, 5, test::kitti_sample().string());
  return text;
}

/// Runs the cases on BadInputs and, when given, the inputs `extra` makes beside them.
void run_cases(const std::vector<Case>& cases, const std::function<void(const std::filesystem::path&)>& extra = {}) {
  TempDir dir;
  const BadInputs in(dir);
  if (extra) extra(in.root);
  const auto out = dir / "out";
  std::filesystem::create_directories(out / "kept");
  test::write_bytes(out / "kept" / "earlier-result.txt", "an earlier run's output\n");
  const auto before = listing(out);
  for (const auto& c : cases) {
    // Leading VAR=VALUE words are the command's environment.
    std::string args = expand(c.args, in, out), environment;
    for (std::size_t space;
         (space = args.find(' ')) != std::string::npos && args.substr(0, space).find('=') != std::string::npos;) {
      environment += args.substr(0, space + 1);
      args.erase(0, space + 1);
    }
    const auto run = test::run_glidr(args, dir, environment);
    SCOPED_TRACE(c.what + ": glidr " + c.args + "\n  stderr: " + run.err);
    EXPECT_EQ(run.exit_code, c.exit_code);
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1);
    EXPECT_NE(run.err.find(c.names), std::string::npos) << "the message does not name '" << c.names << "'";
    EXPECT_EQ(listing(out), before) << "the output folder changed";
    // The next case starts from the same folder whatever this one did.
    std::filesystem::remove_all(out);
    std::filesystem::create_directories(out / "kept");
    test::write_bytes(out / "kept" / "earlier-result.txt", "an earlier run's output\n");
  }
}

TEST(BadInput, ScanAndLabelFiles) {
  run_cases({
      {"truncated scan", "info IN/truncated.bin", 1, "truncated.bin"},
      {"misaligned scan", "info IN/misaligned.bin", 1, "misaligned.bin"},
      {"missing scan", "info IN/missing.bin", 1, "missing.bin"},
      {"truncated labels", "info SCAN --labels IN/truncated.label", 1, "truncated.label"},
      {"mismatched label count", "info SCAN --labels IN/few.label", 1, "few.label"},
      {"truncated scan", "project --in IN/truncated.bin --out OUT/ri.npy", 1, "truncated.bin"},
      {"empty scan", "project --in IN/empty.bin --out OUT/ri.npy", 1, "empty.bin"},
      {"only NaN/Inf points", "project --in IN/nonfinite.bin --out OUT/ri.npy", 1, "nonfinite.bin"},
      {"mismatched label count", "project --in SCAN --labels IN/few.label --out OUT/ri.npy", 1, "few.label"},
      {"unwritable output", "project --in SCAN --out /proc/glidr-no/ri.npy", 1, "ri.npy"},
      {"misaligned scan", "convert --in IN/misaligned.bin --out OUT/a.ply", 1, "misaligned.bin"},
      {"empty scan", "convert --in IN/empty.bin --out OUT/a.ply", 1, "empty.bin"},
      {"only NaN/Inf points", "convert --in IN/nonfinite.bin --out OUT/a.ply", 1, "nonfinite.bin"},
      {"unwritable picture beside a writable image", "project --in SCAN --out OUT/ri.npy --png /proc/glidr-no/ri.png",
       1, "ri.png"},
      {"an image too large to hold", "project --in SCAN --out OUT/ri.npy --width 2000000000", 2, "--height/--width"},
  });
}

TEST(BadInput, PcdFilesAndBags) {
  std::vector<Case> cases = {
      {"truncated PCD", "info IN/truncated.pcd", 1, "truncated.pcd: PCD body is truncated"},
      {"truncated PCD", "convert --in IN/truncated.pcd --out OUT/a.bin", 1, "truncated.pcd"},
      {"corrupt compressed PCD", "convert --in IN/corrupt.pcd --out OUT/a.bin", 1, "corrupt.pcd"},
      {"empty scan to PCD", "convert --in IN/empty.bin --out OUT/a.pcd", 1, "empty.bin"},
      {"truncated PCD in a sequence", "odometry --in IN/seq-truncated-pcd --out OUT/poses.txt", 1,
       "000000.pcd: PCD body is truncated"},
      {"--source for a bag", "odometry --in IN/real.bag --source static", 2, "--source"},
      {"not a bag", "convert --in IN/text.bag --out OUT/seq", 1, "text.bag: not a readable ROS bag"},
      {"truncated bag", "convert --in IN/cut.bag --out OUT/seq", 1, "cut.bag"},
      {"truncated bag", "odometry --in IN/cut.bag", 1, "cut.bag"},
      {"missing bag", "odometry --in IN/none.bag", 1, "none.bag"},
      {"several PointCloud2 topics and no --topic", "odometry --in IN/two.bag", 1,
       "several sensor_msgs/PointCloud2 topics (/a, /b)"},
      {"a topic not in the bag", "convert --in IN/two.bag --topic /c --out OUT/seq", 1, "no topic /c"},
      {"--topic for a folder", "odometry --in KITTI --topic /points", 2, "--topic"},
      {"--topic and --frame-id for scans", "convert --in SCAN --out OUT/a.ply --topic /points", 2, "--topic"},
      {"--frame-id reading a bag", "convert --in IN/real.bag --out OUT/seq --frame-id v", 2, "--frame-id"},
      {"a sequence to a file", "convert --in KITTI --out OUT/a.ply", 2, "converts to a .bag"},
      {"a bag to a file", "convert --in IN/real.bag --out OUT/a.bin", 2, "converts to a sequence folder"},
      {"unwritable bag", "convert --in KITTI --out /proc/glidr-no/a.bag", 1, "a.bag"},
  };
#ifdef GLIDR_HAS_TORCH
  cases.insert(
      cases.end(),
      {
          {"corrupt compressed PCD", "augment --model MODEL --in IN/corrupt.pcd --out OUT/a", 1,
           "corrupt.pcd: PCD compressed body is corrupt"},
          {"--topic for a scan", "augment --model MODEL --in SCAN --out OUT/a --topic /points", 2, "--topic"},
          {"a bag output with pictures", "augment --model MODEL --in IN/real.bag --out OUT/a.bag --png", 1,
           "a.bag: a bag holds no png/"},
          {"range images to a bag", "augment --model MODEL --in IN/good.npy --out OUT/a.bag", 1, "not a bag"},
          {"several PointCloud2 topics and no --topic", "augment --model MODEL --in IN/two.bag --out OUT/a.bag", 1,
           "two.bag"},
          {"a topic not in the bag", "augment --model MODEL --in IN/two.bag --topic /c --out OUT/a", 1, "no topic /c"},
          {"unwritable bag", "augment --model MODEL --in IN/real.bag --out /proc/glidr-no/a.bag", 1, "a.bag"},
          {"unknown SLAM input", "ros --slam-points everything", 2, "--slam-points"},
          {"negative master timeout", "ros --master-timeout -1", 2, "--master-timeout"},
      });
#endif
  run_cases(cases, make_pcd_and_bag_inputs);
}

TEST(BadInput, ArraysAndSequences) {
  run_cases({
      {"truncated npy", "info IN/truncated.npy", 1, "truncated.npy"},
      {"truncated npy", "convert --in IN/truncated.npy --out OUT/a.bin", 1, "truncated.npy"},
      {"wrong npy dtype", "convert --in IN/int32.npy --out OUT/a.bin", 1, "int32.npy"},
      {"wrong npy shape", "convert --in IN/shape.npy --out OUT/a.bin", 1, "shape.npy"},
      {"only NaN pixels", "convert --in IN/nan.npy --out OUT/a.bin", 1, "nan.npy"},
      {"mismatched label count", "pairs --in IN/pairs-root --sequence 00 --out OUT/p", 1, "labels"},
      {"missing sequence", "odometry --in IN/no-such-seq --out OUT/poses.txt", 1, "no-such-seq"},
      {"empty sequence", "odometry --in IN/empty-dir --out OUT/poses.txt", 1, "empty-dir"},
      {"truncated poses", "odometry --in IN/seq-poses --out OUT/poses.txt", 1, "poses.txt"},
      {"unwritable output", "odometry --in KITTI --out /proc/glidr-no/p.txt", 1, "p.txt"},
      {"unwritable output", "simulate --preset town-tiny --frames 1 --sequences 1 --out /proc/glidr-no", 1, "glidr-no"},
      {"a split the preset lacks", "simulate --preset town-tiny --split slam --out OUT/sim", 1,
       "no sequence of split 'slam'"},
      {"unknown split", "simulate --preset town-tiny --split holdout --out OUT/sim", 2, "--split"},
      {"infinite range noise", "simulate --preset town-tiny --noise inf --out OUT/sim", 2, "range noise"},
      {"infinite range", "simulate --preset town-tiny --max-range inf --out OUT/sim", 2, "max range"},
      {"an empty frame", "odometry --in IN/seq-empty-frame --out OUT/poses.txt", 1, "000001.bin"},
      {"negative frame count", "odometry --in KITTI --out OUT/poses.txt --max-frames -1", 2, "--max-frames"},
      {"NaN voxel size", "odometry --in KITTI --out OUT/poses.txt --voxel-size nan", 2, "voxel_size"},
      {"negative voxel size", "odometry --in KITTI --out OUT/poses.txt --voxel-size -2", 2, "voxel_size"},
      {"infinite range", "odometry --in KITTI --out OUT/poses.txt --max-range inf", 2, "max_range"},
      {"no kernel", "odometry --in KITTI --out OUT/poses.txt --kernel-scale-factor 0", 2, "kernel_scale_factor"},
      {"a progress pace that is not a number", "GLIDR_PROGRESS_SECONDS=abc odometry --in KITTI --out OUT/poses.txt", 1,
       "GLIDR_PROGRESS_SECONDS='abc'"},
      {"a negative progress pace", "GLIDR_PROGRESS_SECONDS=-1 odometry --in KITTI --out OUT/poses.txt", 1,
       "GLIDR_PROGRESS_SECONDS"},
      {"a progress pace with junk", "GLIDR_PROGRESS_SECONDS=5x odometry --in KITTI --out OUT/poses.txt", 1,
       "GLIDR_PROGRESS_SECONDS"},
  });
}

#ifdef GLIDR_HAS_TORCH
TEST(BadInput, ModelsAndCheckpoints) {
  run_cases({
      {"corrupt checkpoint", "augment --model IN/corrupt.pt --in SCAN --out OUT/a", 1, "corrupt.pt"},
      {"truncated checkpoint", "augment --model IN/truncated.pt --in SCAN --out OUT/a", 1, "truncated.pt"},
      {"empty checkpoint", "augment --model IN/empty.pt --in SCAN --out OUT/a", 1, "empty.pt"},
      {"missing checkpoint", "augment --model IN/none.pt --in SCAN --out OUT/a", 1, "none.pt"},
      {"ensemble member missing", "augment --model IN/ensemble-missing.json --in SCAN --out OUT/a", 1,
       "ensemble-missing.json"},
      {"ensemble member corrupt", "augment --model IN/ensemble-corrupt.json --in SCAN --out OUT/a", 1,
       "ensemble-corrupt.json"},
      {"ensemble manifest not JSON", "augment --model IN/ensemble-junk.json --in SCAN --out OUT/a", 1,
       "ensemble-junk.json"},
      {"truncated scan", "augment --model MODEL --in IN/truncated.bin --out OUT/a", 1, "truncated.bin"},
      {"empty scan", "augment --model MODEL --in IN/empty.bin --out OUT/a", 1, "empty.bin"},
      {"only NaN/Inf points", "augment --model MODEL --in IN/nonfinite.bin --out OUT/a", 1, "nonfinite.bin"},
      {"a scan not stored laser by laser", "augment --model MODEL --in IN/reversed.bin --out OUT/a", 1,
       "reversed.bin: the scan's point order"},
      {"a field of view for rows by laser", "augment --model MODEL --in SCAN --out OUT/a --fov-up 5 --fov-down -20", 2,
       "--fov-up"},
      {"wrong image shape", "augment --model MODEL --in IN/shape.npy --out OUT/a", 1, "shape.npy"},
      {"wrong npy dtype", "augment --model MODEL --in IN/int32.npy --out OUT/a", 1, "int32.npy"},
      {"mismatched label count", "augment --model MODEL --in IN/seq-labels --out OUT/a", 1, "labels"},
      {"unwritable output", "augment --model MODEL --in SCAN --out /proc/glidr-no", 1, "glidr-no"},
      {"unknown SLAM input", "augment --model MODEL --in SCAN --out OUT/a --slam-points everything", 2,
       "--slam-points"},
      {"unknown mask support", "augment --model MODEL --in SCAN --out OUT/a --mask-support labels", 2,
       "--mask-support"},
      {"unknown mask objects", "augment --model MODEL --in SCAN --out OUT/a --mask-objects majority", 2,
       "--mask-objects"},
      {"a zero object voxel", "augment --model MODEL --in SCAN --out OUT/a --mask-voxel 0", 2, "--mask-voxel"},
      {"a NaN object voxel", "augment --model MODEL --in SCAN --out OUT/a --mask-voxel nan", 2, "--mask-voxel"},
      {"an object voxel of 50 m", "augment --model MODEL --in SCAN --out OUT/a --mask-voxel 50", 2, "--mask-voxel"},
      {"negative threads", "augment --model MODEL --in SCAN --out OUT/a --threads -3", 2, "--threads"},
      {"negative frame count", "augment --model MODEL --in SCAN --out OUT/a --max-frames -1", 2, "--max-frames"},
      {"infinite tau", "augment --model MODEL --in SCAN --out OUT/a --tau inf", 2, "--tau"},
      {"infinite tau", "eval --data IN/empty-dir --models g=MODEL --tau inf", 2, "--tau"},
      {"a pair-file number beyond a long", "eval --data IN/pairs-long --models g=MODEL", 1,
       "d99999999999999999999.npy"},
      {"two pair files of one number", "eval --data IN/pairs-twice --models g=MODEL", 1, "has the same number as"},
      {"unwritable pictures", "slam-eval --data IN/empty-dir --sequences 00 --png /proc/glidr-no/png", 1,
       "glidr-no/png"},
      {"negative threads", "slam-eval --data IN/empty-dir --sequences 00 --threads -1", 2, "--threads"},
      {"NaN kernel", "slam-eval --data IN/empty-dir --sequences 00 --kernel-scale-factor nan", 2,
       "--kernel-scale-factor"},
      {"a negative guard", "slam-eval --data IN/empty-dir --sequences 00 --guard-margin -1", 2, "--guard-margin"},
      {"a guard constraint over 1", "slam-eval --data IN/empty-dir --sequences 00 --guard-min-constraint 2", 2,
       "--guard-min-constraint"},
      {"a guard constraint not a number", "slam-eval --data IN/empty-dir --sequences 00 --guard-min-constraint nan", 2,
       "--guard-min-constraint"},
      {"guarded points to write", "augment --model MODEL --in SCAN --out OUT/a --slam-points guarded", 1,
       "a registration, not points to write"},
      {"confirmed points to write", "augment --model MODEL --in SCAN --out OUT/a --slam-points confirmed", 1,
       "a registration, not points to write"},
      {"a negative confirmation reach", "slam-eval --data IN/empty-dir --sequences 00 --confirm-sigmas -1", 2,
       "--confirm-sigmas"},
      {"NaN learning rate", "train --data IN/empty-dir --out OUT/run --lr nan", 2, "lr must be"},
      {"export of a missing checkpoint", "export --model IN/no-such.pt --out OUT/model.pt", 1, "no-such.pt"},
      {"export to an unwritable folder", "export --model MODEL --out /proc/glidr-no/model.pt", 1, "glidr-no"},
      {"negative weight decay", "train --data IN/empty-dir --out OUT/run --weight-decay -1", 2, "weight_decay must be"},
      {"no neighbours", "train --data IN/empty-dir --out OUT/run --k 0", 2, "k must be"},
      {"an image wider than a checkpoint holds", "train --data IN/empty-dir --out OUT/run --width 100000", 2,
       "width must be"},
      {"a stage of no epochs", "train --data IN/empty-dir --out OUT/run --arch dslr --epochs 4 --stage-epochs 0,1,3", 2,
       "stage_epochs must be"},
      {"negative training frames", "train --data IN/empty-dir --out OUT/run --max-train -5", 2, "--max-train"},
      {"a progress pace that is not a number, checked before anything else",
       "GLIDR_PROGRESS_SECONDS=fast train --data IN/empty-dir --out OUT/run", 1, "GLIDR_PROGRESS_SECONDS='fast'"},
      {"unknown SLAM input", "slam-eval --data IN/empty-dir --sequences 00 --slam-points masked,raw", 2,
       "--slam-points"},
      {"empty split", "eval --data IN/empty-dir --models g=MODEL", 1, "empty-dir"},
      {"corrupt checkpoint", "train --data IN/empty-dir --out IN/corrupt-run --resume", 1, "last.pt"},
      {"missing checkpoint", "train --data IN/empty-dir --out OUT/kept --resume", 1, "last.pt"},
      {"empty data set", "train --data IN/empty-dir --out OUT/run", 1, "empty-dir"},
      {"unknown topology loss", "train --data IN/empty-dir --out OUT/run --topo sparkle", 2, "--topo"},
      {"unknown recipe", "train --data IN/empty-dir --out OUT/run --recipe sparkle", 2,
       "--recipe: recipe 'sparkle' is not one of"},
      {"missing recipe file", "train --data IN/empty-dir --out OUT/run --recipe IN/absent.json", 2,
       "absent.json: cannot read the recipe"},
      {"negative weight", "train --data IN/empty-dir --out OUT/run --lambda-out -1", 2, "--lambda-out"},
      {"non-finite weight", "train --data IN/empty-dir --out OUT/run --lambda-128 nan", 2, "--lambda-128"},
      {"non-finite weight", "train --data IN/empty-dir --out OUT/run --lambda-return inf", 2, "--lambda-return"},
      {"--lambda-auto without topology", "train --data IN/empty-dir --out OUT/run --topo none --lambda-auto 0.1", 2,
       "--lambda-auto"},
      {"--lambda-auto with every term off",
       "train --data IN/empty-dir --out OUT/run --topo matched --lambda-out 0 --lambda-128 0 --lambda-512 0 "
       "--lambda-auto 0.1",
       2, "--lambda-auto"},
      {"negative calibration", "train --data IN/empty-dir --out OUT/run --bn-calibration -5", 2, "--bn-calibration"},
      {"DSLR with a learning rate", "train --data IN/empty-dir --out OUT/run --arch dslr --lr 0.01", 2, "--lr"},
      {"DSLR with a topology loss", "train --data IN/empty-dir --out OUT/run --arch dslr --topo paper", 2, "--topo"},
      {"DSLR with offsets", "train --data IN/empty-dir --out OUT/run --arch dslr --residual", 2, "--residual"},
      {"polar outputs with the recipe's offsets", "train --data IN/empty-dir --out OUT/run --coordinates polar", 2,
       "--coordinates"},
      {"polar outputs with offsets", "train --data IN/empty-dir --out OUT/run --coordinates polar --residual", 2,
       "--coordinates"},
      {"unknown coordinates", "train --data IN/empty-dir --out OUT/run --coordinates spherical", 2, "--coordinates"},
      {"unknown input image", "train --data IN/empty-dir --out OUT/run --arch dslr --input-image depth", 2,
       "--input-image"},
      {"a filled-polar input to the graph network",
       "train --data IN/empty-dir --out OUT/run --input-image filled-polar", 2, "--input-image"},
      {"a negative adversarial scale", "train --data IN/empty-dir --out OUT/run --arch dslr --adversarial-scale -1", 2,
       "--adversarial-scale"},
      {"stage epochs without DSLR", "train --data IN/empty-dir --out OUT/run --stage-epochs 1,1,1", 2,
       "--stage-epochs"},
      {"two stage epochs", "train --data IN/empty-dir --out OUT/run --arch dslr --stage-epochs 1,1", 2,
       "--stage-epochs"},
      {"stage epochs not summing to the run",
       "train --data IN/empty-dir --out OUT/run --arch dslr --epochs 4 --stage-epochs 1,1,1", 1, "do not sum"},
      {"DSLR in a distributed run", "train --data IN/empty-dir --out OUT/run --arch dslr --nproc 2", 2, "--nproc"},
      {"MOVES with a learning rate", "train --data IN/empty-dir --out OUT/run --arch moves --lr 0.01", 2, "--lr"},
      {"MOVES with offsets", "train --data IN/empty-dir --out OUT/run --arch moves --residual", 2, "--residual"},
      {"MOVES in a distributed run", "train --data IN/empty-dir --out OUT/run --arch moves --nproc 2", 2, "--nproc"},
      {"TopoAE with offsets", "train --data IN/empty-dir --out OUT/run --arch topoae --residual", 2, "--residual"},
      {"TopoAE with a GLiDR topology loss", "train --data IN/empty-dir --out OUT/run --arch topoae --topo matched", 2,
       "--topo"},
      {"TopoAE in a distributed run", "train --data IN/empty-dir --out OUT/run --arch topoae --nproc 2", 2, "--nproc"},
      {"negative latent weight", "train --data IN/empty-dir --out OUT/run --arch topoae --lambda-latent -1", 2,
       "--lambda-latent"},
      {"--lambda-auto without the latent term",
       "train --data IN/empty-dir --out OUT/run --arch topoae --lambda-latent 0 --lambda-auto 1", 2, "--lambda-auto"},
      {"no process", "train --data IN/empty-dir --out OUT/run --nproc 0", 2, "--nproc"},
      {"a batch the ranks cannot share", "train --data IN/empty-dir --out OUT/run --nproc 2 --batch 3", 2, "--batch"},
      {"a batch the ranks cannot share",
       "WORLD_SIZE=2 RANK=0 MASTER_ADDR=127.0.0.1 MASTER_PORT=29599 train --data IN/empty-dir --out OUT/run --batch 3",
       2, "--batch"},
      {"no timeout", "train --data IN/empty-dir --out OUT/run --dist-timeout 0", 2, "--dist-timeout"},
      {"world size 0", "WORLD_SIZE=0 train --data IN/empty-dir --out OUT/run", 1, "WORLD_SIZE"},
      {"world size not a number", "WORLD_SIZE=two RANK=0 train --data IN/empty-dir --out OUT/run", 1, "WORLD_SIZE"},
      {"rank beyond the world",
       "WORLD_SIZE=2 RANK=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=29599 train --data IN/empty-dir --out OUT/run", 1,
       "RANK=2"},
      {"negative rank",
       "WORLD_SIZE=2 RANK=-1 MASTER_ADDR=127.0.0.1 MASTER_PORT=29599 train --data IN/empty-dir --out OUT/run", 1,
       "RANK"},
      {"no rank", "WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=29599 train --data IN/empty-dir --out OUT/run", 1,
       "RANK"},
      {"no master", "WORLD_SIZE=2 RANK=1 MASTER_PORT=29599 train --data IN/empty-dir --out OUT/run", 1, "MASTER_ADDR"},
      {"master port out of range",
       "WORLD_SIZE=2 RANK=1 MASTER_ADDR=127.0.0.1 MASTER_PORT=70000 train --data IN/empty-dir --out OUT/run", 1,
       "MASTER_PORT"},
      {"an unreachable master",
       "WORLD_SIZE=2 RANK=1 MASTER_ADDR=127.0.0.1 MASTER_PORT=9 train --data IN/empty-dir --out OUT/run --dist-timeout "
       "1",
       1, "127.0.0.1:9"},
      {"torchrun's environment and --nproc", "WORLD_SIZE=2 RANK=0 train --data IN/empty-dir --out OUT/run --nproc 2", 1,
       "--nproc"},
      {"corrupt checkpoint", "diagnose --model IN/corrupt.pt", 1, "corrupt.pt"},
      {"missing sequence", "slam-eval --data IN/empty-dir --sequences 00 --model MODEL", 1, "00"},
      {"unwritable output", "eval --data IN/empty-dir --models g=MODEL --json /proc/glidr-no/e.json", 1, "e.json"},
      {"unwritable output", "slam-eval --data IN/empty-dir --sequences 00 --json /proc/glidr-no/s.json", 1, "s.json"},
      {"neither simulated nor real data", "slam-eval --sequences 00", 2, "--kitti"},
      {"both simulated and real data", "slam-eval --data IN/empty-dir --kitti IN/empty-dir", 2, "--kitti"},
      {"unknown ground setting", "slam-eval --data IN/empty-dir --sequences 00 --ground flat", 2, "--ground"},
      {"ground setting for real data", "slam-eval --kitti IN/empty-dir --ground keep", 2, "--ground"},
      {"no sequence ids", "slam-eval --data IN/empty-dir", 2, "--sequences"},
      {"sequence ids for a real sequence", "slam-eval --kitti IN/empty-dir --sequences 00", 2, "--sequences"},
      {"unknown deskew setting", "slam-eval --kitti IN/empty-dir --deskew sometimes", 2, "--deskew"},
      {"a real sequence too short to judge", "slam-eval --kitti KITTI", 1, "judged from frame 20"},
      {"a missing bag", "slam-eval --kitti IN/none.bag", 1, "none.bag: no such file"},
      {"--topic for a folder", "slam-eval --kitti KITTI --topic /points", 2, "--topic"},
  });
}

#endif  // GLIDR_HAS_TORCH

// ---- A full disk ------------------------------------------------------------------------------

/// A folder where writes run out of space after `bytes`: a tmpfs of that size where this process
/// may mount one (root, as CI runs), else a plain folder and a file-size limit (RLIMIT_FSIZE, with
/// SIGXFSZ ignored so that the write fails with EFBIG) applied to the command's shell.
class SmallDisk {
 public:
  SmallDisk(const TempDir& dir, std::size_t bytes) : path_(dir / "small"), bytes_(bytes) {
    std::filesystem::create_directories(path_);
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, ("size=" + std::to_string(bytes)).c_str()) == 0;
    std::printf("[ full disk: %s ]\n", mounted_ ? "a tmpfs" : "RLIMIT_FSIZE (no permission to mount)");
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string shell_prefix() const {
    return mounted_ ? "" : "trap '' XFSZ; ulimit -f " + std::to_string(bytes_ / 512) + "; ";
  }

 private:
  std::filesystem::path path_;
  std::size_t bytes_;
  bool mounted_ = false;
};

/// No partial file under `folder`: no temporaries, and every scan, label file and array whole
/// (labels as many as their scan's points, where the scan is there too).
void expect_only_whole_files(const std::filesystem::path& folder) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const auto& path = entry.path();
    SCOPED_TRACE(path.string());
    EXPECT_EQ(path.filename().string().find(".tmp-"), std::string::npos) << "a temporary was left";
    const auto ext = path.extension();
    if (ext == ".bin") {
      EXPECT_NO_THROW(data::read_bin(path));
    } else if (ext == ".npy") {
      EXPECT_NO_THROW(data::read_npy(path));
    } else if (ext == ".json") {
      EXPECT_TRUE(nlohmann::json::accept(slurp(path)));
    } else if (ext == ".label") {
      std::vector<std::uint32_t> labels;
      ASSERT_NO_THROW(labels = data::read_labels(path));
      auto scan = path.parent_path().parent_path() / "velodyne" / path.filename().replace_extension(".bin");
      if (std::filesystem::exists(scan)) {
        EXPECT_EQ(labels.size(), data::read_bin(scan).size());
      }
    }
  }
}

TEST(FullDisk, SimulateFailsClearlyAndLeavesNoPartialFile) {
  TempDir dir;
  const SmallDisk disk(dir, 3 << 20);  // a few of the 2 MB scans
  const auto run =
      test::run_glidr("simulate --preset town-tiny --sequences 1 --frames 4 --out " + (disk.path() / "sim").string(),
                      dir, disk.shell_prefix());
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(disk.path().string()), std::string::npos) << run.err;
  EXPECT_TRUE(run.err.find("No space") != std::string::npos || run.err.find("too large") != std::string::npos)
      << run.err;
  expect_only_whole_files(disk.path());
}

#ifdef GLIDR_HAS_TORCH
TEST(FullDisk, AugmentFailsClearlyAndLeavesNoPartialFile) {
  TempDir dir;
  const SmallDisk disk(dir, 256 << 10);  // the 32 kB scan fits, its 500 kB of labels do not
  const auto run = test::run_glidr("augment --model " + model_path() + " --in " + test::kitti_sample().string() +
                                       " --out " + (disk.path() / "aug").string(),
                                   dir, disk.shell_prefix());
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(disk.path().string()), std::string::npos) << run.err;
  expect_only_whole_files(disk.path());
}
#endif  // GLIDR_HAS_TORCH

}  // namespace
}  // namespace glidr
