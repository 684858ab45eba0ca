#pragma once
// The augmentation as a picture: three bird's-eye views side by side, as in the paper's figures:
// the input scan (grey), the augmented static scan (coloured by height), and the input coloured
// by the mask (dynamic blue, static red, unlabelled light grey), each titled, the mask with its
// legend, in a band above the panels.
#include <cstdint>
#include <vector>

#include "data/png.hpp"

namespace glidr::mask {

data::RgbImage augmentation_picture(const Scan& input, const Scan& augmented,
                                    const std::vector<std::uint32_t>& mask_labels, float half_extent = 40.f,
                                    int panel = 600);

}  // namespace glidr::mask
