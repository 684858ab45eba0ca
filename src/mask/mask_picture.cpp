#include "mask/mask_picture.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "data/chart.hpp"
#include "mask/dynamic_mask.hpp"

namespace glidr::mask {

data::RgbImage augmentation_picture(const Scan& input, const Scan& augmented,
                                    const std::vector<std::uint32_t>& mask_labels, float half_extent, int panel) {
  if (mask_labels.size() != input.size()) throw Error("augmentation picture: one mask label per input point needed");
  const std::vector<data::Rgb> grey(input.size(), data::Rgb{90, 90, 90});
  std::vector<data::Rgb> height(augmented.size());
  for (std::size_t i = 0; i < augmented.size(); ++i)
    height[i] = data::colour_map(std::clamp((augmented[i].z + 2.f) / 5.f, 0.f, 1.f));
  std::vector<data::Rgb> mask(input.size());
  for (std::size_t i = 0; i < input.size(); ++i) {
    mask[i] = mask_labels[i] == kDynamicLabel  ? data::Rgb{20, 60, 230}
              : mask_labels[i] == kStaticLabel ? data::Rgb{220, 40, 40}
                                               : data::Rgb{200, 200, 200};
  }
  // Static points first, then the dynamic ones on top so that they stay visible.
  Scan dynamic_last = input;
  std::vector<std::size_t> order(input.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_partition(order.begin(), order.end(), [&](std::size_t i) { return mask_labels[i] != kDynamicLabel; });
  std::vector<data::Rgb> mask_ordered(input.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    dynamic_last[k] = input[order[k]];
    mask_ordered[k] = mask[order[k]];
  }
  const data::RgbImage views[3] = {data::birds_eye_view(input, grey, half_extent, panel),
                                   data::birds_eye_view(augmented, height, half_extent, panel, 3),
                                   data::birds_eye_view(dynamic_last, mask_ordered, half_extent, panel)};
  // A band above the panels for their titles and the mask's legend.
  const int gap = 8, band = 44;
  data::RgbImage picture(3 * panel + 2 * gap, panel + band, {255, 255, 255});
  for (int v = 0; v < 3; ++v)
    for (int row = 0; row < panel; ++row)
      for (int col = 0; col < panel; ++col)
        picture.at(v * (panel + gap) + col, band + row) = views[v].pixels[std::size_t(row) * panel + col];
  const data::Rgb ink{20, 20, 20};
  const char* titles[3] = {"INPUT SCAN", "AUGMENTED STATIC SCAN (COLOUR: HEIGHT)", "MASK OF THE INPUT POINTS"};
  for (int v = 0; v < 3; ++v) data::draw_text(picture, v * (panel + gap) + 8, 6, titles[v], ink);
  int x = 2 * (panel + gap) + 8;
  for (const auto& [colour, name] :
       {std::pair{data::Rgb{20, 60, 230}, "DYNAMIC"}, std::pair{data::Rgb{220, 40, 40}, "STATIC"},
        std::pair{data::Rgb{200, 200, 200}, "UNLABELLED"}}) {
    for (int row = 24; row < 34; ++row)
      for (int col = x; col < x + 10; ++col) picture.at(col, row) = colour;
    data::draw_text(picture, x + 14, 24, name, ink);
    x += 14 + 8 * int(std::string(name).size()) + 16;
  }
  return picture;
}

}  // namespace glidr::mask
