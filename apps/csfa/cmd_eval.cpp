// csfa eval: the scan metrics for any point cloud against a mesh (the same code `csfa scan` runs).
#include <iostream>

#include "command.h"
#include "csfa/io/scan_files.h"
#include "csfa/metrics/coverage.h"
#include "mesh_source.h"
#include "option_binding.h"

namespace csfa::cli {
namespace {

struct EvalArgs {
  MeshSource mesh;
  std::string points;
  double step = 3.0, rimBand = 5.0;
  std::size_t samples = 0;
  std::uint64_t seed = 1;
};

const CommandRegistration kEval{
    "eval", "Coverage, largest gap and over-sampling of a point cloud (PLY) against a mesh",
    [](CLI::App& sub) {
      auto a = std::make_shared<EvalArgs>();
      a->mesh.addOptions(sub);
      sub.add_option("--points", a->points, "Point cloud (PLY with x y z), mm")->required();
      sub.add_option("--step", a->step, "Coverage radius d, mm, in (0, 1000]")->required();
      sub.add_option("--rim-band", a->rimBand,
                     "Exclude samples this close to boundary edges, mm (the beam radius), in [0, 100]")
          ->default_val(5.0);
      sub.add_option("--samples", a->samples, "Ground-truth samples: 0 (4 per d^2) or in [1000, 2e7]")
          ->default_val(0)
          ->check(CLI::NonNegativeNumber);
      for (const char* key : {"step", "rim_band", "samples"}) bindKeyOnly(key);  // CoverageOptions' keys
      sub.add_option("--gt-seed", a->seed, "Ground-truth sampling seed, >= 0")
          ->default_val(1)
          ->check(CLI::NonNegativeNumber);
      return [a] {
        const CoverageOptions options{a->step, a->rimBand, a->samples, a->seed};
        validate(options);  // before the mesh and the points are read
        const TriangleMesh mesh = a->mesh.load(a->step);
        const auto cloud = readPointCloud(a->points);
        const CoverageReport r = evaluateCoverage(mesh, cloud, options);
        if (const auto w = coverageWarning(r, options.rimBand))
          std::cerr << "csfa: warning: " << *w << " (--rim-band sets the band)\n";
        nlohmann::json j = toJson(r);
        j["step_mm"] = a->step;
        std::cout << j.dump(2) << "\n";
      };
    }};

}  // namespace
}  // namespace csfa::cli
