#pragma once
// Constants shared by the modules.

namespace glidr {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace glidr
