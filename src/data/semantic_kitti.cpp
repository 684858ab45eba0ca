#include "data/semantic_kitti.hpp"

#include <algorithm>

namespace glidr::data {

const std::vector<SemanticClass>& semantic_classes() {
  static const std::vector<SemanticClass> table = {
      {0, "unlabeled", false, {0, 0, 0}},
      {1, "outlier", false, {255, 0, 0}},
      {10, "car", true, {100, 150, 245}},
      {11, "bicycle", true, {100, 230, 245}},
      {13, "bus", true, {100, 80, 250}},
      {15, "motorcycle", true, {30, 60, 150}},
      {16, "on-rails", true, {0, 0, 255}},
      {18, "truck", true, {80, 30, 180}},
      {20, "other-vehicle", true, {0, 0, 255}},
      {30, "person", true, {255, 30, 30}},
      {31, "bicyclist", true, {255, 40, 200}},
      {32, "motorcyclist", true, {150, 30, 90}},
      {40, "road", false, {255, 0, 255}},
      {44, "parking", false, {255, 150, 255}},
      {48, "sidewalk", false, {75, 0, 75}},
      {49, "other-ground", false, {175, 0, 75}},
      {50, "building", false, {255, 200, 0}},
      {51, "fence", false, {255, 120, 50}},
      {52, "other-structure", false, {255, 150, 0}},
      {60, "lane-marking", false, {150, 255, 170}},
      {70, "vegetation", false, {0, 175, 0}},
      {71, "trunk", false, {135, 60, 0}},
      {72, "terrain", false, {150, 240, 80}},
      {80, "pole", false, {255, 240, 150}},
      {81, "traffic-sign", false, {255, 0, 0}},
      {99, "other-object", false, {50, 255, 255}},
      {252, "moving-car", true, {100, 150, 245}},
      {253, "moving-bicyclist", true, {255, 40, 200}},
      {254, "moving-person", true, {255, 30, 30}},
      {255, "moving-motorcyclist", true, {150, 30, 90}},
      {256, "moving-on-rails", true, {0, 0, 255}},
      {257, "moving-bus", true, {100, 80, 250}},
      {258, "moving-truck", true, {80, 30, 180}},
      {259, "moving-other-vehicle", true, {0, 0, 255}},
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

Rgb class_colour(std::uint16_t semantic) {
  const auto* c = find_class(semantic);
  return c ? c->colour : Rgb{128, 128, 128};
}

bool is_movable(std::uint16_t semantic) {
  // A lookup table: this runs once per point in pair generation and masks.
  static const std::vector<bool> movable = [] {
    std::vector<bool> table(semantic_classes().back().id + 1u, false);
    for (const auto& c : semantic_classes()) table[c.id] = c.movable;
    return table;
  }();
  return semantic < movable.size() && movable[semantic];
}

bool is_moving(std::uint16_t semantic) {
  return semantic >= semantic::kMovingCar && semantic <= semantic::kMovingOtherVehicle;
}

}  // namespace glidr::data
