#pragma once
// metrics.json's content, the one assembly shared by the CLI (scan_output.h) and the Python module
// (python/csfa_module.cpp), so that both report the same keys and values. Needs only the library and
// nlohmann_json.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "csfa/metrics/coverage.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa::cli {

// The ground-truth figures of one coverage evaluation (`csfa eval`, and metrics.json with a mesh).
// When every sample lies within the rim band (a part narrower than twice the band), `coverage`,
// `coverage_raster` and `largest_gap_mm` count no sample and are null; the raw figures stand.
nlohmann::json toJson(const CoverageReport& report);
// The warning for such a report (one line, without a "warning:" prefix), or nothing.
std::optional<std::string> coverageWarning(const CoverageReport& report, double rimBand);

// metrics.json of a scan; the ground-truth figures only when `groundTruth`.
nlohmann::json metricsJson(const SimulatedScan& s, double step, bool groundTruth);

}  // namespace csfa::cli
