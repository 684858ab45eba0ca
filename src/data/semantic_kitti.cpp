#include "data/semantic_kitti.hpp"

#include <algorithm>

namespace glidr::data {

const std::vector<SemanticClass>& semantic_classes() {
  static const std::vector<SemanticClass> table = {
      {0, "unlabeled", false},         {1, "outlier", false},
      {10, "car", true},               {11, "bicycle", true},
      {13, "bus", true},               {15, "motorcycle", true},
      {16, "on-rails", true},          {18, "truck", true},
      {20, "other-vehicle", true},     {30, "person", true},
      {31, "bicyclist", true},         {32, "motorcyclist", true},
      {40, "road", false},             {44, "parking", false},
      {48, "sidewalk", false},         {49, "other-ground", false},
      {50, "building", false},         {51, "fence", false},
      {52, "other-structure", false},  {60, "lane-marking", false},
      {70, "vegetation", false},       {71, "trunk", false},
      {72, "terrain", false},          {80, "pole", false},
      {81, "traffic-sign", false},     {99, "other-object", false},
      {252, "moving-car", true},       {253, "moving-bicyclist", true},
      {254, "moving-person", true},    {255, "moving-motorcyclist", true},
      {256, "moving-on-rails", true},  {257, "moving-bus", true},
      {258, "moving-truck", true},     {259, "moving-other-vehicle", true},
  };
  return table;
}

namespace {
const SemanticClass* find_class(std::uint16_t semantic) {
  const auto& table = semantic_classes();
  const auto it = std::lower_bound(table.begin(), table.end(), semantic,
                                   [](const SemanticClass& c, std::uint16_t id) { return c.id < id; });
  return (it != table.end() && it->id == semantic) ? &*it : nullptr;
}
}  // namespace

std::string_view class_name(std::uint16_t semantic) {
  const auto* c = find_class(semantic);
  return c ? c->name : std::string_view("unknown");
}

bool is_movable(std::uint16_t semantic) {
  const auto* c = find_class(semantic);
  return c && c->movable;
}

}  // namespace glidr::data
