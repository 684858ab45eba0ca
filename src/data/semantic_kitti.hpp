#pragma once
// The SemanticKITTI class table (semantic-kitti.yaml of the SemanticKITTI API): id, name and
// whether the class is movable (can be dynamic). Paired-scan generation and the simulator remove
// exactly the movable classes to make static scans.
#include <cstdint>
#include <string_view>
#include <vector>

#include "data/rgb.hpp"

namespace glidr::data {

struct SemanticClass {
  std::uint16_t id;
  std::string_view name;
  bool movable;
  Rgb colour;  // the SemanticKITTI palette (semantic-kitti.yaml), as RGB
};

/// Every class, sorted by id.
const std::vector<SemanticClass>& semantic_classes();

/// The class name, or "unknown" for an id not in the table.
std::string_view class_name(std::uint16_t semantic);

/// The class colour; grey for an id not in the table.
Rgb class_colour(std::uint16_t semantic);

/// Movable: car 10, bicycle 11, bus 13, motorcycle 15, on-rails 16, truck 18, other-vehicle 20,
/// person 30, bicyclist 31, motorcyclist 32 and the moving-* classes 252-259.
bool is_movable(std::uint16_t semantic);

/// Moving: the moving-* classes 252-259 only (a parked car is movable, not moving).
bool is_moving(std::uint16_t semantic);

/// Named ids the rest of the code refers to.
namespace semantic {
inline constexpr std::uint16_t kUnlabeled = 0, kCar = 10, kBicycle = 11, kBus = 13, kTruck = 18, kOtherVehicle = 20,
                               kPerson = 30, kBicyclist = 31, kRoad = 40, kParking = 44, kSidewalk = 48,
                               kOtherGround = 49, kBuilding = 50, kFence = 51, kOtherStructure = 52, kLaneMarking = 60,
                               kVegetation = 70, kTrunk = 71, kTerrain = 72, kPole = 80, kTrafficSign = 81,
                               kOtherObject = 99, kMovingCar = 252, kMovingBicyclist = 253, kMovingPerson = 254,
                               kMovingBus = 257, kMovingTruck = 258, kMovingOtherVehicle = 259;
}  // namespace semantic

}  // namespace glidr::data
