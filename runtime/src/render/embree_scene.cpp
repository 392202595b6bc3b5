#include "specpoly/render/embree_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace specpoly::render {

namespace {

void check_device(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("embree: ") + what + " failed (error " +
                             std::to_string(static_cast<int>(error)) + ")");
}

}  // namespace

EmbreeScene::EmbreeScene(const Scene& scene) : scene_(scene) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("embree: cannot create a device");
  rtc_ = rtcNewScene(device_);
  // Robust mode: the path's own vertices often sit exactly on shared edges.
  rtcSetSceneFlags(rtc_, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               scene.positions.size()));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), scene.triangles.size()));
  check_device(device_, "allocating the triangle buffers");
  Vec lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec& p : scene.positions)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  // Embree stores floats: relative to the scene's centre they keep the scene's own resolution
  // wherever it sits (a scene translated by 1e3 would otherwise lose 1e-4 to rounding).
  if (!scene.positions.empty()) centre_ = (lo + hi) * 0.5;
  for (size_t i = 0; i < scene.positions.size(); ++i)
    for (int c = 0; c < 3; ++c)
      vertices[3 * i + c] = static_cast<float>(scene.positions[i][c] - centre_[c]);
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) indices[3 * t + c] = static_cast<unsigned>(scene.triangles[t][c]);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(rtc_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(rtc_);
  check_device(device_, "building the scene");
  // Embree stores float positions: offsets below a few float ulps of the coordinates (and a
  // millionth of the scene) are not resolvable, whatever the scene's placement or scale.
  double extent = 0, magnitude = 0;
  for (int c = 0; c < 3; ++c) {
    if (scene.positions.empty()) break;
    extent = std::max(extent, hi[c] - lo[c]);
    magnitude = std::max({magnitude, std::abs(lo[c] - centre_[c]), std::abs(hi[c] - centre_[c])});
  }
  epsilon_ = std::max(1e-6 * extent, 64 * std::numeric_limits<float>::epsilon() * magnitude);
  if (epsilon_ == 0) epsilon_ = 1e-6;
}

EmbreeScene::~EmbreeScene() {
  if (rtc_) rtcReleaseScene(rtc_);
  if (device_) rtcReleaseDevice(device_);
}

int EmbreeScene::first_hit(const Vec& origin, const Vec& d, double t_near, double t_far, int skip_a,
                           int skip_b, double* t) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (int attempt = 0; attempt < 16 && t_near < t_far; ++attempt) {
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(origin.x - centre_.x);
    rh.ray.org_y = static_cast<float>(origin.y - centre_.y);
    rh.ray.org_z = static_cast<float>(origin.z - centre_.z);
    rh.ray.dir_x = static_cast<float>(d.x);
    rh.ray.dir_y = static_cast<float>(d.y);
    rh.ray.dir_z = static_cast<float>(d.z);
    rh.ray.tnear = static_cast<float>(t_near);
    rh.ray.tfar = static_cast<float>(std::min(t_far, 3e38));
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc_, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return kMiss;
    const int triangle = static_cast<int>(rh.hit.primID);
    if (triangle != skip_a && triangle != skip_b) {
      *t = rh.ray.tfar;
      return triangle;
    }
    t_near = rh.ray.tfar + epsilon_;
  }
  return t_near < t_far ? kGaveUp : kMiss;
}

Hit EmbreeScene::intersect(const Vec& origin, const Vec& dir, int skip, double t_max) const {
  const double scale = 1.0 / length(dir);
  const Vec d = dir * scale;
  double t = 0;
  const int triangle = first_hit(origin, d, epsilon_, t_max / scale, skip, skip, &t);
  if (triangle < 0) return {};
  // Refine in double on the triangle's plane: Embree's float hit is only a locator.
  const auto& tri = scene_.triangles[triangle];
  const Vec& p0 = scene_.positions[tri[0]];
  const Vec n = cross(scene_.positions[tri[1]] - p0, scene_.positions[tri[2]] - p0);
  const double denominator = dot(n, d);
  if (denominator != 0) t = dot(n, p0 - origin) / denominator;
  Hit hit;
  hit.triangle = triangle;
  hit.t = t * scale;
  hit.position = origin + d * t;
  barycentrics(scene_, triangle, hit.position, &hit.u, &hit.v);
  return hit;
}

bool EmbreeScene::visible(const Vec& a, const Vec& b, int skip_a, int skip_b) const {
  const Vec ab = b - a;
  const double distance = length(ab);
  if (distance <= 2 * epsilon_) return true;
  double t = 0;
  return first_hit(a, ab * (1.0 / distance), epsilon_, distance - epsilon_, skip_a, skip_b, &t) ==
         kMiss;
}

void barycentrics(const Scene& scene, int triangle, const Vec& p, double* u, double* v) {
  const auto& tri = scene.triangles[triangle];
  const Vec& p0 = scene.positions[tri[0]];
  const Vec e1 = scene.positions[tri[1]] - p0, e2 = scene.positions[tri[2]] - p0, w = p - p0;
  const double d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2);
  const double w1 = dot(w, e1), w2 = dot(w, e2);
  const double det = d11 * d22 - d12 * d12;
  *u = (d22 * w1 - d12 * w2) / det;
  *v = (d11 * w2 - d12 * w1) / det;
}

Vec shading_normal(const Scene& scene, int triangle, double u, double v) {
  const auto& tri = scene.triangles[triangle];
  const Vec& n0 = scene.normals[tri[0]];
  return normalize(n0 + (scene.normals[tri[1]] - n0) * u + (scene.normals[tri[2]] - n0) * v);
}

Vec geometric_normal(const Scene& scene, int triangle) {
  const auto& tri = scene.triangles[triangle];
  const Vec& p0 = scene.positions[tri[0]];
  Vec n = normalize(cross(scene.positions[tri[1]] - p0, scene.positions[tri[2]] - p0));
  const Vec mean = scene.normals[tri[0]] + scene.normals[tri[1]] + scene.normals[tri[2]];
  return dot(n, mean) < 0 ? -n : n;
}

}  // namespace specpoly::render
