#include "ros_io/point_cloud.hpp"

#include <cmath>
#include <cstring>

#include "core/error.hpp"

namespace glidr::ros_io {
namespace {

using Field = sensor_msgs::PointField;

std::size_t datatype_size(std::uint8_t datatype) {
  switch (datatype) {
    case Field::INT8:
    case Field::UINT8:
      return 1;
    case Field::INT16:
    case Field::UINT16:
      return 2;
    case Field::INT32:
    case Field::UINT32:
    case Field::FLOAT32:
      return 4;
    case Field::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

double value_at(std::uint8_t datatype, const std::uint8_t* p) {
  switch (datatype) {
    case Field::INT8:
      return double(*reinterpret_cast<const std::int8_t*>(p));
    case Field::UINT8:
      return double(*p);
    case Field::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Field::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Field::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Field::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Field::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
}

/// The field `name`, checked to lie inside a point; null when the cloud has none.
const Field* find_field(const sensor_msgs::PointCloud2& cloud, const std::string& name) {
  for (const auto& f : cloud.fields) {
    if (f.name != name) continue;
    const std::size_t size = datatype_size(f.datatype);
    if (size == 0) throw Error("PointCloud2 field " + name + " has unknown datatype " + std::to_string(f.datatype));
    if (std::size_t(f.offset) + size > cloud.point_step) {
      throw Error("PointCloud2 field " + name + " at byte " + std::to_string(f.offset) + " lies outside the " +
                  std::to_string(cloud.point_step) + "-byte point");
    }
    return &f;
  }
  return nullptr;
}

/// Little-endian reads from a message's bytes, each checked against what is left.
class Bytes {
 public:
  Bytes(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  template <class T>
  T next() {
    T v;
    std::memcpy(&v, take(sizeof v), sizeof v);
    return v;
  }
  std::string text() {
    const auto len = next<std::uint32_t>();
    const auto* p = take(len);
    return std::string(reinterpret_cast<const char*>(p), len);
  }
  const std::uint8_t* take(std::size_t len) {
    if (len > n_ - at_)
      throw Error("PointCloud2 message is cut short: " + std::to_string(len) + " bytes wanted at byte " +
                  std::to_string(at_) + " of " + std::to_string(n_));
    const auto* p = p_ + at_;
    at_ += len;
    return p;
  }
  std::size_t left() const { return n_ - at_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_, at_ = 0;
};

}  // namespace

sensor_msgs::PointCloud2 parse_cloud(const std::uint8_t* bytes, std::size_t size) {
  Bytes in(bytes, size);
  sensor_msgs::PointCloud2 c;
  c.header.seq = in.next<std::uint32_t>();
  c.header.stamp.sec = in.next<std::uint32_t>();
  c.header.stamp.nsec = in.next<std::uint32_t>();
  c.header.frame_id = in.text();
  c.height = in.next<std::uint32_t>();
  c.width = in.next<std::uint32_t>();
  const auto fields = in.next<std::uint32_t>();
  if (fields > in.left() / 13)
    throw Error("PointCloud2 message claims " + std::to_string(fields) + " fields in " + std::to_string(in.left()) +
                " bytes");
  c.fields.resize(fields);
  for (auto& f : c.fields) {
    f.name = in.text();
    f.offset = in.next<std::uint32_t>();
    f.datatype = in.next<std::uint8_t>();
    f.count = in.next<std::uint32_t>();
  }
  c.is_bigendian = in.next<std::uint8_t>();
  c.point_step = in.next<std::uint32_t>();
  c.row_step = in.next<std::uint32_t>();
  const auto data = in.next<std::uint32_t>();
  const auto* p = in.take(data);
  c.data.assign(p, p + data);
  c.is_dense = in.next<std::uint8_t>();
  if (in.left() != 0) throw Error("PointCloud2 message has " + std::to_string(in.left()) + " bytes after its end");
  return c;
}

Scan from_cloud(const sensor_msgs::PointCloud2& cloud) {
  if (cloud.is_bigendian) throw Error("PointCloud2 is big-endian (only little-endian clouds are read)");
  const Field* fx = find_field(cloud, "x");
  const Field* fy = find_field(cloud, "y");
  const Field* fz = find_field(cloud, "z");
  if (!fx || !fy || !fz) throw Error("PointCloud2 has no x, y, z fields");
  for (const Field* f : {fx, fy, fz}) {
    if (f->datatype != Field::FLOAT32 && f->datatype != Field::FLOAT64)
      throw Error("PointCloud2 field " + f->name + " is not float32 or float64");
  }
  const Field* fi = find_field(cloud, "intensity");
  const std::size_t width = cloud.width, height = cloud.height;
  if (width == 0 || height == 0) return {};
  if (width * height > kMaxCloudPoints) {
    throw Error("PointCloud2 of " + std::to_string(width * height) + " points is more than the " +
                std::to_string(kMaxCloudPoints) + " this reader accepts");
  }
  if (std::size_t(cloud.row_step) < width * cloud.point_step) {
    throw Error("PointCloud2 row_step " + std::to_string(cloud.row_step) + " is less than width x point_step (" +
                std::to_string(width) + " x " + std::to_string(cloud.point_step) + ")");
  }
  if (cloud.data.size() < height * cloud.row_step) {
    throw Error("PointCloud2 data holds " + std::to_string(cloud.data.size()) +
                " bytes, not height x row_step = " + std::to_string(height * cloud.row_step) + " (a partial message)");
  }
  Scan points(width * height);
  for (std::size_t r = 0; r < height; ++r) {
    for (std::size_t c = 0; c < width; ++c) {
      const std::uint8_t* p = cloud.data.data() + r * cloud.row_step + c * cloud.point_step;
      points[r * width + c] = {
          float(value_at(fx->datatype, p + fx->offset)), float(value_at(fy->datatype, p + fy->offset)),
          float(value_at(fz->datatype, p + fz->offset)), fi ? float(value_at(fi->datatype, p + fi->offset)) : 0.f};
    }
  }
  return points;
}

sensor_msgs::PointCloud2 to_cloud(const Scan& points, std::int64_t stamp_ns, const std::string& frame_id,
                                  const std::vector<std::uint32_t>* labels) {
  if (labels && labels->size() != points.size()) {
    throw Error("PointCloud2: " + std::to_string(labels->size()) + " labels for " + std::to_string(points.size()) +
                " points");
  }
  sensor_msgs::PointCloud2 cloud;
  cloud.header.stamp.fromNSec(std::uint64_t(stamp_ns));
  cloud.header.frame_id = frame_id;
  cloud.height = 1;
  cloud.width = std::uint32_t(points.size());
  std::uint32_t offset = 0;
  for (const char* name : {"x", "y", "z", "intensity"}) {
    Field f;
    f.name = name;
    f.offset = offset;
    f.datatype = Field::FLOAT32;
    f.count = 1;
    cloud.fields.push_back(f);
    offset += 4;
  }
  if (labels) {
    Field f;
    f.name = "label";
    f.offset = offset;
    f.datatype = Field::UINT32;
    f.count = 1;
    cloud.fields.push_back(f);
    offset += 4;
  }
  cloud.is_bigendian = false;
  cloud.point_step = offset;
  if (points.size() > kMaxCloudPoints)
    throw Error("PointCloud2: " + std::to_string(points.size()) + " points is more than a cloud holds here");
  cloud.row_step = offset * cloud.width;  // at most 2^26 x 20 bytes: no overflow
  cloud.data.resize(std::size_t(cloud.row_step));
  bool dense = true;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* p = cloud.data.data() + i * offset;
    std::memcpy(p, &points[i], 16);
    if (labels) std::memcpy(p + 16, &(*labels)[i], 4);
    dense &= std::isfinite(points[i].x) && std::isfinite(points[i].y) && std::isfinite(points[i].z);
  }
  cloud.is_dense = dense;
  return cloud;
}

std::vector<std::uint32_t> cloud_labels(const sensor_msgs::PointCloud2& cloud) {
  const Field* f = find_field(cloud, "label");
  if (!f || f->datatype != Field::UINT32) throw Error("PointCloud2 has no uint32 label field");
  const std::size_t n = std::size_t(cloud.width) * cloud.height;
  if (cloud.data.size() < std::size_t(cloud.height) * cloud.row_step ||
      cloud.row_step < std::size_t(cloud.width) * cloud.point_step) {
    throw Error("PointCloud2 data is shorter than its points");
  }
  std::vector<std::uint32_t> labels(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = i / cloud.width, c = i % cloud.width;
    std::memcpy(&labels[i], cloud.data.data() + r * cloud.row_step + c * cloud.point_step + f->offset, 4);
  }
  return labels;
}

}  // namespace glidr::ros_io
