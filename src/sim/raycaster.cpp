#include "sim/raycaster.hpp"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "data/kitti.hpp"
#include "data/semantic_kitti.hpp"

namespace glidr::sim {
namespace {

namespace sk = data::semantic;

/// splitmix64: a counter-based generator, so each ray's noise depends only on (seed, ray).
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
float unit_float(std::uint64_t bits) { return float((bits >> 40) + 1) * (1.f / 16777217.f); }  // (0, 1)

RTCGeometry triangle_geometry(RTCDevice device, const Mesh& mesh) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) vertices[3 * i + std::size_t(c)] = mesh.vertices[i][c];
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int c = 0; c < 3; ++c) indices[3 * i + std::size_t(c)] = unsigned(mesh.triangles[i][c]);
  rtcCommitGeometry(geometry);
  return geometry;
}

struct Hit {
  float range = 0.f;  // 0: none
  std::uint32_t label = 0;
  float cos_incidence = 1.f;
};

}  // namespace

float class_albedo(std::uint16_t semantic) {
  switch (semantic) {
    case sk::kRoad:
    case sk::kParking:
      return 0.12f;
    case sk::kLaneMarking:
      return 0.75f;
    case sk::kSidewalk:
      return 0.3f;
    case sk::kTerrain:
      return 0.35f;
    case sk::kBuilding:
      return 0.28f;
    case sk::kFence:
      return 0.4f;
    case sk::kVegetation:
      return 0.45f;
    case sk::kTrunk:
      return 0.3f;
    case sk::kPole:
      return 0.5f;
    case sk::kTrafficSign:
      return 0.95f;
    default:
      return 0.55f;  // vehicles and people
  }
}

struct RayCaster::Impl {
  const Town& town;
  RTCDevice device = nullptr;
  RTCScene static_scene = nullptr, movable_scene = nullptr;
  std::vector<std::uint16_t> static_class;  // by static geometry id; kUnlabeled marks the ground
  std::vector<RTCScene> prototypes;         // by AgentKind
  std::vector<unsigned> instance_geometry;  // by agent index
  std::vector<std::uint32_t> agent_label;   // by agent index

  explicit Impl(const Town& t) : town(t) {
    device = rtcNewDevice("threads=0");
    if (!device) throw Error("embree: cannot create a device");
    static_scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(static_scene, RTC_BUILD_QUALITY_HIGH);
    add_static(height_field(town.x_min, town.y_min, town.x_max, town.y_max, town.options.ground_cell,
                            [&](const Eigen::Vector2f& p) { return town.ground_height(p); }),
               sk::kUnlabeled);
    for (const auto& [semantic, mesh] : town.static_meshes)
      if (mesh.size() > 0) add_static(mesh, semantic);
    rtcCommitScene(static_scene);

    for (AgentKind kind : {AgentKind::Car, AgentKind::Van, AgentKind::Truck, AgentKind::Cyclist, AgentKind::Pedestrian,
                           AgentKind::Bus}) {
      RTCScene prototype = rtcNewScene(device);
      RTCGeometry g = triangle_geometry(device, agent_mesh(kind));
      rtcAttachGeometry(prototype, g);
      rtcReleaseGeometry(g);
      rtcCommitScene(prototype);
      prototypes.push_back(prototype);
    }
    movable_scene = rtcNewScene(device);
    rtcSetSceneFlags(movable_scene, RTC_SCENE_FLAG_DYNAMIC);
    for (const Agent& agent : town.agents) {
      RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(instance, prototypes[std::size_t(agent.kind)]);
      instance_geometry.push_back(rtcAttachGeometry(movable_scene, instance));
      rtcReleaseGeometry(instance);
      agent_label.push_back(data::make_label(agent.semantic(), agent.instance));
    }
  }

  ~Impl() {
    if (movable_scene) rtcReleaseScene(movable_scene);
    for (RTCScene p : prototypes) rtcReleaseScene(p);
    if (static_scene) rtcReleaseScene(static_scene);
    if (device) rtcReleaseDevice(device);
  }

  void add_static(const Mesh& mesh, std::uint16_t semantic) {
    RTCGeometry g = triangle_geometry(device, mesh);
    const unsigned id = rtcAttachGeometry(static_scene, g);
    rtcReleaseGeometry(g);
    static_class.resize(std::max<std::size_t>(static_class.size(), id + 1), 0);
    static_class[id] = semantic;
  }

  /// Nearest hit of one ray in `scene` within (min_range, max_range).
  static bool intersect(RTCScene scene, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float near,
                        float far, RTCRayHit& rh) {
    rh.ray.org_x = origin.x();
    rh.ray.org_y = origin.y();
    rh.ray.org_z = origin.z();
    rh.ray.dir_x = dir.x();
    rh.ray.dir_y = dir.y();
    rh.ray.dir_z = dir.z();
    rh.ray.tnear = near;
    rh.ray.tfar = far;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.ray.time = 0.f;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(scene, &context, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  }

  static float cos_incidence(const RTCRayHit& rh, const Eigen::Vector3f& dir) {
    const Eigen::Vector3f n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    const float norm = n.norm();
    return norm > 0 ? std::fabs(n.dot(dir)) / norm : 1.f;
  }
};

RayCaster::RayCaster(const Town& town) : impl_(std::make_unique<Impl>(town)) {}
RayCaster::~RayCaster() = default;

void RayCaster::set_time(double t, const Eigen::Vector2f& sensor_xy, float clear_radius) {
  for (std::size_t a = 0; a < impl_->town.agents.size(); ++a) {
    const Agent& agent = impl_->town.agents[a];
    Eigen::Vector2f where;
    float yaw;
    agent.pose_at(t, where, yaw);
    RTCGeometry instance = rtcGetGeometry(impl_->movable_scene, impl_->instance_geometry[a]);
    if ((where - sensor_xy).norm() < clear_radius) {
      rtcDisableGeometry(instance);
      continue;
    }
    rtcEnableGeometry(instance);
    // On the ground where it stands (its body follows the heading only: a car's pitch over the
    // road's centimetres is not seen at its few metres of length).
    const float z = impl_->town.ground_height(where);
    Eigen::Affine3f T_world_agent =
        Eigen::Translation3f(where.x(), where.y(), z) * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ());
    const Eigen::Matrix<float, 3, 4, Eigen::ColMajor> m = T_world_agent.matrix().topRows<3>();
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m.data());
    rtcCommitGeometry(instance);
  }
  rtcCommitScene(impl_->movable_scene);
}

void RayCaster::cast(const LidarModel& lidar, const Eigen::Matrix4d& T_world_lidar, std::uint64_t noise_seed,
                     FramePair& out) const {
  const std::size_t rays = std::size_t(lidar.beams) * std::size_t(lidar.columns);
  out.beams = lidar.beams;
  out.columns = lidar.columns;
  for (auto* v : {&out.dynamic_range, &out.static_range, &out.dynamic_intensity, &out.static_intensity})
    v->assign(rays, 0.f);
  out.dynamic_label.assign(rays, 0u);
  out.static_label.assign(rays, 0u);
  const Eigen::Matrix3f R = T_world_lidar.block<3, 3>(0, 0).cast<float>();
  const Eigen::Vector3f origin = T_world_lidar.block<3, 1>(0, 3).cast<float>();
  const Impl& impl = *impl_;
  tbb::parallel_for(0, lidar.beams, [&](int beam) {
    for (int column = 0; column < lidar.columns; ++column) {
      const std::size_t ray = std::size_t(beam) * std::size_t(lidar.columns) + std::size_t(column);
      const std::uint64_t bits = mix(noise_seed ^ mix(ray));
      if (unit_float(bits) < lidar.dropout) continue;
      const float u1 = unit_float(mix(bits)), u2 = unit_float(mix(bits + 1));
      const float noise = lidar.range_noise * std::sqrt(-2.f * std::log(u1)) * std::cos(2.f * float(M_PI) * u2);
      const Eigen::Vector3f dir = R * lidar.direction(beam, column);

      Hit static_hit, movable_hit;
      RTCRayHit rh;
      if (Impl::intersect(impl.static_scene, origin, dir, lidar.min_range, lidar.max_range, rh)) {
        static_hit.range = rh.ray.tfar;
        std::uint16_t semantic = impl.static_class[rh.hit.geomID];
        if (semantic == sk::kUnlabeled) {  // the ground plane: classify by position
          const Eigen::Vector3f p = origin + rh.ray.tfar * dir;
          semantic = impl.town.ground_class(p.head<2>());
        }
        static_hit.label = semantic;
        static_hit.cos_incidence = Impl::cos_incidence(rh, dir);
      }
      const float movable_far = static_hit.range > 0 ? static_hit.range : lidar.max_range;
      if (Impl::intersect(impl.movable_scene, origin, dir, lidar.min_range, movable_far, rh)) {
        movable_hit.range = rh.ray.tfar;
        movable_hit.label = impl.agent_label[rh.hit.instID[0]];
        movable_hit.cos_incidence = Impl::cos_incidence(rh, dir);
      }
      auto store = [&](const Hit& hit, float& range, std::uint32_t& label, float& intensity) {
        if (hit.range <= 0) return;
        const float noisy = hit.range + noise;
        if (noisy < lidar.min_range || noisy > lidar.max_range) return;
        range = noisy;
        label = hit.label;
        intensity = class_albedo(data::semantic_id(hit.label)) * (0.3f + 0.7f * hit.cos_incidence);
      };
      store(static_hit, out.static_range[ray], out.static_label[ray], out.static_intensity[ray]);
      store(movable_hit.range > 0 ? movable_hit : static_hit, out.dynamic_range[ray], out.dynamic_label[ray],
            out.dynamic_intensity[ray]);
    }
  });
}

}  // namespace glidr::sim
