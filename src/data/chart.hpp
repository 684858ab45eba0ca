#pragma once
// Small pictures for people: text in a 3 x 5 pixel font and line charts (loss curves).
#include <string>
#include <vector>

#include "data/png.hpp"

namespace glidr::data {

/// Draws `text` (digits, letters, . - : / _ % = ( ) and space; letters in upper case) with its
/// top-left corner at (x, y), each font pixel `scale` pixels wide.
void draw_text(RgbImage& image, int x, int y, const std::string& text, Rgb colour, int scale = 2);

struct Series {
  std::string name;
  std::vector<double> values;  // one per x = 1, 2, ...; non-finite values are skipped
  Rgb colour;
};

/// A line chart of the series against their index, with a legend, the y range labelled, and a
/// logarithmic y axis when `log_y` (non-positive values are then skipped).
RgbImage line_chart(const std::string& title, const std::string& x_label, const std::vector<Series>& series, bool log_y,
                    int width = 900, int height = 520);

}  // namespace glidr::data
