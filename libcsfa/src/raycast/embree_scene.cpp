#include "csfa/raycast/embree_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <limits>
#include <string>

#include "csfa/error.h"

namespace csfa {

// Lifetime (Embree's minimal tutorial): device -> scene -> geometry (attached, then released) ->
// commit. The device's error callback records the first error; every entry point checks it and throws.
struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Eigen::Vector3d> faceNormals;  // per face, unit, as the mesh orients it
  std::string error;

  static void onError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    if (self->error.empty())
      self->error =
          "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
  }
  void check(const char* where) {
    if (!error.empty()) {
      std::string e = std::move(error);
      error.clear();
      throw BackendError(std::string(where) + ": " + e);
    }
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

EmbreeScene::EmbreeScene(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.faces.empty()) throw InputError("ray scene: the mesh has no faces");
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    throw BackendError("Embree: cannot create device (error " + std::to_string(rtcGetDeviceError(nullptr)) +
                       ")");
  rtcSetDeviceErrorFunction(impl_->device, &Impl::onError, impl_.get());

  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  // Watertight traversal: without it a beam landing within ~1e-6 mm of an edge shared by two triangles
  // can slip between them, and the tri-laser reports a false boundary in the middle of a plate.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.faces.size()));
  impl_->check("Embree geometry buffers");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  impl_->faceNormals.resize(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = mesh.faces[f][k];
    impl_->faceNormals[f] = faceNormal(mesh, f);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  impl_->check("Embree scene build");
}

EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

namespace {

void setRay(RTCRayHit& rh, const Ray& ray) {
  rh.ray.org_x = static_cast<float>(ray.origin.x());
  rh.ray.org_y = static_cast<float>(ray.origin.y());
  rh.ray.org_z = static_cast<float>(ray.origin.z());
  rh.ray.dir_x = static_cast<float>(ray.direction.x());
  rh.ray.dir_y = static_cast<float>(ray.direction.y());
  rh.ray.dir_z = static_cast<float>(ray.direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = ray.tMax < 3e38 ? static_cast<float>(ray.tMax) : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

std::optional<RayHit> EmbreeScene::intersect(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  setRay(rh, ray);
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return RayHit{static_cast<double>(rh.ray.tfar), impl_->faceNormals[rh.hit.primID], rh.hit.primID};
}

// Three single-ray queries. A 4-wide rtcIntersect4 packet with the fourth lane masked off was measured
// against this on the same tri-laser poses (bench/, 2 cores, Embree 3.13): 1.2x faster on a flat plate
// but 1.3-1.5x slower on the bowl and on a 1.4e6-triangle mesh, so single rays are kept. Embree's
// single-ray traversal already tests the BVH node's children with SIMD.
void EmbreeScene::intersect3(const Ray (&rays)[3], std::optional<RayHit> (&hits)[3]) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int i = 0; i < 3; ++i) {
    RTCRayHit rh;
    setRay(rh, rays[i]);
    rtcIntersect1(impl_->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
      hits[i].reset();
    else
      hits[i] = RayHit{static_cast<double>(rh.ray.tfar), impl_->faceNormals[rh.hit.primID], rh.hit.primID};
  }
}

namespace {

// Lane `k` of an SOA packet, set as setRay() sets a single ray (the same float conversions).
template <class Packet>
void setLane(Packet& p, int k, const Ray& ray) {
  p.ray.org_x[k] = static_cast<float>(ray.origin.x());
  p.ray.org_y[k] = static_cast<float>(ray.origin.y());
  p.ray.org_z[k] = static_cast<float>(ray.origin.z());
  p.ray.dir_x[k] = static_cast<float>(ray.direction.x());
  p.ray.dir_y[k] = static_cast<float>(ray.direction.y());
  p.ray.dir_z[k] = static_cast<float>(ray.direction.z());
  p.ray.tnear[k] = 0.0f;
  p.ray.tfar[k] = ray.tMax < 3e38 ? static_cast<float>(ray.tMax) : std::numeric_limits<float>::infinity();
  p.ray.mask[k] = 0xFFFFFFFFu;
  p.ray.flags[k] = 0;
  p.ray.time[k] = 0.0f;
  p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
  p.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
}

template <int K, class Packet, class Trace>
void tracePacket(RTCScene scene, const std::vector<Eigen::Vector3d>& normals, std::span<const Ray> rays,
                 std::span<std::optional<RayHit>> hits, Trace trace) {
  alignas(64) Packet p;
  alignas(64) int valid[K];
  const int n = static_cast<int>(rays.size());
  for (int k = 0; k < K; ++k) {
    valid[k] = k < n ? -1 : 0;
    setLane(p, k, rays[k < n ? k : 0]);
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  trace(valid, scene, &context, &p);
  for (int k = 0; k < n; ++k) {
    if (p.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID)
      hits[k].reset();
    else
      hits[k] = RayHit{static_cast<double>(p.ray.tfar[k]), normals[p.hit.primID[k]], p.hit.primID[k]};
  }
}

}  // namespace

void EmbreeScene::intersectMany(std::span<const Ray> rays, std::span<std::optional<RayHit>> hits) const {
  for (std::size_t first = 0; first < rays.size(); first += 16) {
    const std::size_t n = std::min<std::size_t>(16, rays.size() - first);
    const auto r = rays.subspan(first, n);
    const auto h = hits.subspan(first, n);
    if (n <= 4)
      tracePacket<4, RTCRayHit4>(impl_->scene, impl_->faceNormals, r, h, rtcIntersect4);
    else if (n <= 8)
      tracePacket<8, RTCRayHit8>(impl_->scene, impl_->faceNormals, r, h, rtcIntersect8);
    else
      tracePacket<16, RTCRayHit16>(impl_->scene, impl_->faceNormals, r, h, rtcIntersect16);
  }
}

}  // namespace csfa
