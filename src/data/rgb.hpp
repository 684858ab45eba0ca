#pragma once
#include <array>
#include <cstdint>

namespace glidr::data {

using Rgb = std::array<std::uint8_t, 3>;

}  // namespace glidr::data
