#include "augment/ensemble.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <utility>

#include "core/error.hpp"

namespace glidr::augment {

bool is_ensemble_manifest(const std::filesystem::path& model) { return model.extension() == ".json"; }

std::vector<std::filesystem::path> ensemble_members(const std::filesystem::path& model) {
  if (!is_ensemble_manifest(model)) return {model};
  std::ifstream in(model);
  if (!in) fail_io(model, "cannot open the ensemble manifest");
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    fail(model, "not an ensemble manifest (not JSON)");
  }
  if (!manifest.is_object() || !manifest.contains("ensemble") || !manifest["ensemble"].is_array()) {
    fail(model, "an ensemble manifest needs an \"ensemble\" list of checkpoints");
  }
  const auto& list = manifest["ensemble"];
  if (list.empty() || list.size() > std::size_t(kMaxEnsembleMembers)) {
    fail(model, "an ensemble holds 1 to " + std::to_string(kMaxEnsembleMembers) + " checkpoints, not " +
                    std::to_string(list.size()));
  }
  std::vector<std::filesystem::path> members;
  for (const auto& entry : list) {
    if (!entry.is_string() || entry.get<std::string>().empty()) fail(model, "an ensemble member is not a path");
    const std::filesystem::path member = model.parent_path() / entry.get<std::string>();
    if (is_ensemble_manifest(member)) fail(model, "member " + member.string() + " is a manifest, not a checkpoint");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(member, ec))
      fail_io(model, "member " + member.string() + ": no such checkpoint");
    members.push_back(member);
  }
  return members;
}

Inference median_of_members(std::vector<Inference> members) {
  if (members.empty()) throw Error("augment: an ensemble of no members");
  if (members.size() == 1) return std::move(members.front());
  const std::size_t nodes = members.front().empty.size();
  for (const auto& m : members) {
    if (m.empty.size() != nodes || m.xyz.size() != 3 * nodes)
      throw Error("augment: ensemble members of different sizes");
  }
  const int count = int(members.size());
  Inference combined;
  combined.xyz.resize(3 * nodes);
  combined.empty.resize(nodes);
  std::vector<std::pair<float, int>> ranges(members.size());  // (range or +inf, member)
  for (std::size_t p = 0; p < nodes; ++p) {
    for (int k = 0; k < count; ++k) {
      const float* q = members[std::size_t(k)].xyz.data() + 3 * p;
      float range = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
      if (members[std::size_t(k)].empty[p] || !(range <= std::numeric_limits<float>::max())) {
        range = std::numeric_limits<float>::infinity();  // NaN too: the ordering must stay strict
      }
      ranges[std::size_t(k)] = {range, k};
    }
    const auto median = ranges.begin() + (count - 1) / 2;
    std::nth_element(ranges.begin(), median, ranges.end());  // (range, member) pairs: a strict order
    const auto& chosen = members[std::size_t(median->second)];
    std::copy_n(chosen.xyz.data() + 3 * p, 3, combined.xyz.data() + 3 * p);
    combined.empty[p] = chosen.empty[p];
  }
  return combined;
}

}  // namespace glidr::augment
