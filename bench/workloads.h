#pragma once
// Data shared by the Google Benchmark programs (micro.cpp) and the JSON report (report.cpp): the parts,
// recorded scans, their sensor poses and memory traces. Everything is seeded and deterministic.
#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "csfa/memory/memory_trace.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/planner/csfa.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/raycast/embree_scene.h"
#include "csfa/scan/drive.h"
#include "csfa/sensor/tri_laser.h"

namespace csfa::bench {

// One CSFA scan through the drive loop, no robot.
inline csfa::ScanResult scanOnce(csfa::Sensor& sensor, const csfa::Hypothesis& start,
                                 const csfa::CsfaOptions& o) {
  csfa::CsfaPlanner planner(o);
  return csfa::drive(planner, sensor, start).scan;
}

inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Each face split into four at its edge midpoints: the same surface with 4x the triangles.
inline TriangleMesh subdivide(const TriangleMesh& m) {
  TriangleMesh out;
  out.vertices = m.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto [it, fresh] =
        mid.try_emplace({key.first, key.second}, static_cast<std::uint32_t>(out.vertices.size()));
    if (fresh) out.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
    return it->second;
  };
  out.faces.reserve(4 * m.faces.size());
  for (const auto& f : m.faces) {
    const std::uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
    out.faces.push_back({f[0], ab, ca});
    out.faces.push_back({ab, f[1], bc});
    out.faces.push_back({ca, bc, f[2]});
    out.faces.push_back({ab, bc, ca});
  }
  return out;
}

struct Part {
  std::string name;
  TriangleMesh mesh;
  double step = 3.0;      // mm
  double kappa = 0.0;     // 1/mm, for Eq. (3)
  Eigen::Vector3d start;  // near the start point; the nearest surface point and its normal are used
  std::string alias;      // a second, stable report key ("plate"); empty when the name is the key
};

// Large plate (1.2 m square, step 2 mm), the bowl (step 1 mm) and the bowl split to > 10^6 triangles.
inline std::vector<Part> parts() {
  std::vector<Part> out;
  out.push_back({"plate_1200mm", meshes::flatPlate(1200, 1200, 20), 2.0, 0.0, {0, 0, 0}, "plate"});
  const TriangleMesh bowl = meshes::bowl();
  const Aabb box = boundingBox(bowl);
  // The bowl's lowest point, scanned from inside (above).
  Eigen::Vector3d bottom(0.5 * (box.min.x() + box.max.x()), 0.5 * (box.min.y() + box.max.y()), box.min.z());
  out.push_back({"bowl", bowl, 1.0, 1.0 / 150.0, bottom, ""});
  TriangleMesh fine = subdivide(bowl);
  while (fine.faces.size() < 1'000'000) fine = subdivide(fine);
  out.push_back({"bowl_" + std::to_string(fine.faces.size() / 1000) + "k_tri", std::move(fine), 1.0,
                 1.0 / 150.0, bottom, ""});
  return out;
}

inline CsfaOptions plannerOptions(const Part& part, MemoryBackend memory) {
  CsfaOptions o;
  o.step = part.step;
  o.leafWidth = part.kappa > 0.0 ? leafWidthForCurvature(part.step, part.kappa) : leafWidthFlat(part.step);
  o.workspace = boundingBox(part.mesh).grown(50.0);
  o.memory = memory;
  return o;
}

inline Hypothesis startOf(const Part& part) {
  const ClosestPoint cp = closestPoint(part.mesh, part.start);
  return {cp.point, cp.normal, -1};
}

// The three beams of the tri-laser at `pose`, exactly as TriLaser::measure builds them.
inline void beams(const SensorPose& pose, const TriLaserOptions& o, Ray (&rays)[3]) {
  const Eigen::Vector3d axis = pose.axis.normalized();
  const auto offsets = beamOffsets(axis, o.beamRadius);
  for (int k = 0; k < 3; ++k) rays[k] = Ray{pose.origin + offsets[k], axis, o.maxRange + 1.0};
}

// The readings of a recorded scan handed back in order by a sensor that casts nothing: the drive loop
// and the planner alone on the same steps (the benches' bookkeeping figures).
class ReplaySensor final : public csfa::Sensor {
 public:
  explicit ReplaySensor(const std::vector<std::optional<csfa::Measurement>>& readings)
      : readings_(readings) {}
  std::optional<csfa::Measurement> measure(const csfa::SensorPose&) override { return readings_.at(next_++); }
  double standoff() const override { return csfa::TriLaserOptions{}.standoff; }

 private:
  const std::vector<std::optional<csfa::Measurement>>& readings_;
  std::size_t next_ = 0;
};

// Every reading of a tri-laser scan of `part`, in order (the start's first).
inline std::vector<std::optional<csfa::Measurement>> recordReadings(const csfa::EmbreeScene& scene,
                                                                    const Part& part,
                                                                    const csfa::CsfaOptions& options) {
  class Recording final : public csfa::Sensor {
   public:
    explicit Recording(csfa::Sensor& inner) : inner_(inner) {}
    std::optional<csfa::Measurement> measure(const csfa::SensorPose& pose) override {
      return readings.emplace_back(inner_.measure(pose));
    }
    double standoff() const override { return inner_.standoff(); }
    std::vector<std::optional<csfa::Measurement>> readings;

   private:
    csfa::Sensor& inner_;
  };
  csfa::TriLaser laser(scene, {});
  Recording recording(laser);
  scanOnce(recording, startOf(part), options);
  return std::move(recording.readings);
}

}  // namespace csfa::bench
