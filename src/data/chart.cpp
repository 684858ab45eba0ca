#include "data/chart.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace glidr::data {
namespace {

/// 3 x 5 glyphs, one row of 3 bits per entry (bit 2 is the left column), top row first.
const std::map<char, std::array<int, 5>>& font() {
  static const std::map<char, std::array<int, 5>> glyphs = {
      {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 3, 1, 7}},
      {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 2, 2}},
      {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'A', {2, 5, 7, 5, 5}}, {'B', {6, 5, 6, 5, 6}},
      {'C', {3, 4, 4, 4, 3}}, {'D', {6, 5, 5, 5, 6}}, {'E', {7, 4, 6, 4, 7}}, {'F', {7, 4, 6, 4, 4}},
      {'G', {3, 4, 5, 5, 3}}, {'H', {5, 5, 7, 5, 5}}, {'I', {7, 2, 2, 2, 7}}, {'J', {1, 1, 1, 5, 2}},
      {'K', {5, 5, 6, 5, 5}}, {'L', {4, 4, 4, 4, 7}}, {'M', {5, 7, 7, 5, 5}}, {'N', {6, 5, 5, 5, 5}},
      {'O', {2, 5, 5, 5, 2}}, {'P', {6, 5, 6, 4, 4}}, {'Q', {2, 5, 5, 6, 3}}, {'R', {6, 5, 6, 5, 5}},
      {'S', {3, 4, 2, 1, 6}}, {'T', {7, 2, 2, 2, 2}}, {'U', {5, 5, 5, 5, 7}}, {'V', {5, 5, 5, 5, 2}},
      {'W', {5, 5, 7, 7, 5}}, {'X', {5, 5, 2, 5, 5}}, {'Y', {5, 5, 2, 2, 2}}, {'Z', {7, 1, 2, 4, 7}},
      {'.', {0, 0, 0, 0, 2}}, {'-', {0, 0, 7, 0, 0}}, {':', {0, 2, 0, 2, 0}}, {'/', {1, 1, 2, 4, 4}},
      {'_', {0, 0, 0, 0, 7}}, {'%', {5, 1, 2, 4, 5}}, {'=', {0, 7, 0, 7, 0}}, {'(', {1, 2, 2, 2, 1}},
      {')', {4, 2, 2, 2, 4}}, {'+', {0, 2, 7, 2, 0}}, {' ', {0, 0, 0, 0, 0}}};
  return glyphs;
}

void put(RgbImage& image, int x, int y, Rgb colour) {
  if (x >= 0 && y >= 0 && x < image.width && y < image.height) image.at(x, y) = colour;
}

void line(RgbImage& image, int x0, int y0, int x1, int y1, Rgb colour) {
  const int steps = std::max({std::abs(x1 - x0), std::abs(y1 - y0), 1});
  for (int s = 0; s <= steps; ++s) {
    const int x = x0 + (x1 - x0) * s / steps, y = y0 + (y1 - y0) * s / steps;
    put(image, x, y, colour);
    put(image, x, y + 1, colour);  // two pixels thick
  }
}

std::string format_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, std::fabs(v) >= 1e4 || (std::fabs(v) < 1e-2 && v != 0) ? "%.2E" : "%.3G", v);
  return text;
}

}  // namespace

void draw_text(RgbImage& image, int x, int y, const std::string& text, Rgb colour, int scale) {
  for (char raw : text) {
    const char c = char(std::toupper(static_cast<unsigned char>(raw)));
    const auto it = font().find(c);
    if (it != font().end()) {
      for (int row = 0; row < 5; ++row)
        for (int col = 0; col < 3; ++col)
          if (it->second[std::size_t(row)] & (4 >> col))
            for (int dy = 0; dy < scale; ++dy)
              for (int dx = 0; dx < scale; ++dx) put(image, x + col * scale + dx, y + row * scale + dy, colour);
    }
    x += 4 * scale;
  }
}

RgbImage line_chart(const std::string& title, const std::string& x_label, const std::vector<Series>& series, bool log_y,
                    int width, int height) {
  RgbImage image(width, height, {255, 255, 255});
  const int left = 90, right = width - 20, top = 40, bottom = height - 120;
  const Rgb ink = {40, 40, 40}, grid = {225, 225, 225};
  auto transform = [&](double v) { return log_y ? std::log10(v) : v; };
  auto usable = [&](double v) { return std::isfinite(v) && (!log_y || v > 0); };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::size_t count = 0;
  for (const auto& s : series) {
    count = std::max(count, s.values.size());
    for (double v : s.values)
      if (usable(v)) lo = std::min(lo, transform(v)), hi = std::max(hi, transform(v));
  }
  draw_text(image, left, 12, title, ink, 3);
  if (!(lo <= hi)) return image;
  if (hi - lo < 1e-12) hi = lo + 1;
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  auto to_x = [&](std::size_t i) {
    return left + int(double(right - left) * (count > 1 ? double(i) / double(count - 1) : 0.5));
  };
  auto to_y = [&](double v) { return bottom - int(double(bottom - top) * (transform(v) - lo) / (hi - lo)); };
  for (int g = 0; g <= 4; ++g) {
    const double t = lo + (hi - lo) * g / 4.0;
    const int y = bottom - (bottom - top) * g / 4;
    line(image, left, y, right, y, grid);
    draw_text(image, 4, y - 5, format_number(log_y ? std::pow(10.0, t) : t), ink, 2);
  }
  line(image, left, top, left, bottom, ink);
  line(image, left, bottom, right, bottom, ink);
  draw_text(image, left, bottom + 10, "1", ink, 2);
  draw_text(image, right - 30, bottom + 10, std::to_string(count), ink, 2);
  draw_text(image, (left + right) / 2 - 4 * int(x_label.size()), bottom + 10, x_label, ink, 2);
  int legend_y = bottom + 40;
  int legend_x = left;
  for (const auto& s : series) {
    for (std::size_t i = 1; i < s.values.size(); ++i) {
      if (usable(s.values[i - 1]) && usable(s.values[i])) {
        line(image, to_x(i - 1), to_y(s.values[i - 1]), to_x(i), to_y(s.values[i]), s.colour);
      }
    }
    if (s.values.size() == 1 && usable(s.values[0]))
      line(image, to_x(0) - 3, to_y(s.values[0]), to_x(0) + 3, to_y(s.values[0]), s.colour);
    line(image, legend_x, legend_y + 5, legend_x + 20, legend_y + 5, s.colour);
    draw_text(image, legend_x + 26, legend_y, s.name, ink, 2);
    legend_x += 40 + 8 * int(s.name.size());
    if (legend_x > right - 150) {
      legend_x = left;
      legend_y += 20;
    }
  }
  return image;
}

}  // namespace glidr::data
