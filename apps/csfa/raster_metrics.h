#pragma once
// raster.json's figures, the one assembly shared by `csfa raster` (cmd_raster.cpp) and the Python module
// (python/csfa_module.cpp), so that both report the same keys and values. Needs only the library and
// nlohmann_json.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>

#include "csfa/metrics/coverage.h"
#include "csfa/planner/raster_path.h"

namespace csfa::cli {

// The raster's figures for a cloud of `points` at pitch `spacing`; coverage and coverage_raster null
// without a mesh's report.
nlohmann::json rasterMetricsJson(const RasterPath& r, std::size_t points, double spacing,
                                 const std::optional<CoverageReport>& coverage);

}  // namespace csfa::cli
