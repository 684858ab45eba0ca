#include "view/page.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace glidr::view {

extern const char* const kViewerHtml;  // viewer.html, embedded by CMake (viewer_html.cpp.in)

namespace {

constexpr float kMetresPerUnit = 0.01f;  // int16 centimetres: +-327 m (kMaxCoordinate)
constexpr const char* kPlaceholder = "/*GLIDR_SCENE_JSON*/";

std::string base64(const std::uint8_t* bytes, std::size_t size) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t n = std::uint32_t(bytes[i]) << 16 | (i + 1 < size ? std::uint32_t(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < size ? bytes[i + 2] : 0);
    out += kAlphabet[n >> 18 & 63];
    out += kAlphabet[n >> 12 & 63];
    out += i + 1 < size ? kAlphabet[n >> 6 & 63] : '=';
    out += i + 2 < size ? kAlphabet[n & 63] : '=';
  }
  return out;
}

nlohmann::json layer_json(const Layer& layer) {
  std::vector<std::uint8_t> points;  // int16 little endian, x y z a point
  points.reserve(layer.points.size() * 6);
  for (const Eigen::Vector3f& p : layer.points) {
    for (int axis = 0; axis < 3; ++axis) {
      const auto unit = std::uint16_t(std::int16_t(std::lround(p[axis] / kMetresPerUnit)));
      points.push_back(std::uint8_t(unit & 0xFF));
      points.push_back(std::uint8_t(unit >> 8));
    }
  }
  nlohmann::json classes = nullptr;
  if (!layer.classes.empty())
    classes = base64(reinterpret_cast<const std::uint8_t*>(layer.classes.data()), layer.classes.size());
  return {{"name", layer.name},
          {"count", layer.points.size()},
          {"total", layer.total},
          {"points", base64(points.data(), points.size())},
          {"classes", classes}};
}

}  // namespace

std::string scene_json(const Scene& scene) {
  nlohmann::json frames = nlohmann::json::array();
  for (const Frame& frame : scene.frames) {
    nlohmann::json layers = nlohmann::json::array();
    for (const Layer& layer : frame.layers) layers.push_back(layer_json(layer));
    std::vector<double> pose(frame.T_world_lidar.data(), frame.T_world_lidar.data() + 16);  // Eigen: column-major
    frames.push_back({{"stem", frame.stem}, {"pose", pose}, {"layers", layers}});
  }
  const nlohmann::json j = {{"title", scene.title},
                            {"classes", scene.classes_name},
                            {"augmented", scene.augmented_name},
                            {"trajectory", scene.has_trajectory},
                            {"scale", kMetresPerUnit},
                            {"frames", frames}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string page_html(const Scene& scene) {
  if (scene.frames.empty()) throw Error("view: no frame to show");
  // Inside <script>, "</script>" or "<!--" in a title would end the block: JSON may spell "<" as \u003c.
  std::string json;
  for (char c : scene_json(scene)) json += c == '<' ? std::string("\\u003c") : std::string(1, c);
  std::string page = kViewerHtml;
  const std::size_t at = page.find(kPlaceholder);
  return page.replace(at, std::string(kPlaceholder).size(), json);
}

void write_page(const std::filesystem::path& out, const Scene& scene) {
  const std::string page = page_html(scene);
  AtomicFile file(out);
  file.write(page);
  file.commit();
}

}  // namespace glidr::view
