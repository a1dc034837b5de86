#pragma once
// Small meshes built once and shared by tests, and an analytic sensor oracle.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "csfa/mesh/triangle_mesh.h"
#include "csfa/planner/csfa.h"
#include "csfa/planner/leaf_width.h"
#include "csfa/scan/drive.h"

namespace csfa::testing {

// An analytic sensor over the plane z = 0 restricted to |x|, |y| <= h: the oracle the planner runs
// against without any ray casting.
class PlaneSensor final : public Sensor {
 public:
  explicit PlaneSensor(double h) : h_(h) {}
  std::optional<Measurement> measure(const SensorPose& pose) override {
    if (pose.axis.z() >= 0.0) return std::nullopt;
    const double s = -pose.origin.z() / pose.axis.z();
    const Eigen::Vector3d p = pose.origin + s * pose.axis;
    if (std::abs(p.x()) > h_ || std::abs(p.y()) > h_ || s < 25.0 || s > 35.0) return std::nullopt;
    return Measurement{p, Eigen::Vector3d::UnitZ()};
  }
  double standoff() const override { return 30.0; }

 private:
  double h_;
};

inline CsfaOptions planeOptions(double step, double h) {
  CsfaOptions o;
  o.step = step;
  o.leafWidth = leafWidthFlat(step);
  o.workspace = Aabb{Eigen::Vector3d(-h - 50, -h - 50, -50), Eigen::Vector3d(h + 50, h + 50, 50)};
  o.recordDropped = true;
  return o;
}

// One CSFA scan through the drive loop (scan/drive.h), no robot.
inline ScanResult scanOnce(Sensor& sensor, const Hypothesis& start, const CsfaOptions& options) {
  CsfaPlanner planner(options);
  return drive(planner, sensor, start).scan;
}

// Height field over a grid of nx by ny cells of spacing h starting at `origin` (x, y): vertices
// (x0 + h i, y0 + h j, z(x, y)), (nx+1)(ny+1) of them, two counter-clockwise triangles per cell (normals
// towards +z).
inline TriangleMesh heightField(int nx, int ny, double h, Eigen::Vector2d origin,
                                const std::function<double(double, double)>& z) {
  TriangleMesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = origin.x() + h * i, y = origin.y() + h * j;
      m.vertices.emplace_back(x, y, z(x, y));
    }
  auto id = [nx](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// Square [-h, h]^2 at height z, two triangles per cell of `n` x `n`, normals +z.
inline TriangleMesh gridPlane(double h, int n, double z = 0.0) {
  return heightField(n, n, 2 * h / n, {-h, -h}, [z](double, double) { return z; });
}

// A fresh empty folder under the system temp folder, one per test process: ctest runs the tests of one
// suite in parallel processes, and a shared name would let one process's set-up delete another's files.
inline std::filesystem::path freshTempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("csfa_test_" + name + "_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace csfa::testing
