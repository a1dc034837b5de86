#pragma once
// metrics.json's content, the one assembly shared by the CLI (scan_output.h) and the Python module
// (python/csfa_module.cpp), so that both report the same keys and values. Needs only the library and
// nlohmann_json.
#include <nlohmann/json.hpp>

#include "csfa/metrics/coverage.h"
#include "csfa/scan/simulated_scan.h"

namespace csfa::cli {

// The ground-truth figures of one coverage evaluation (`csfa eval`, and metrics.json with a mesh).
nlohmann::json toJson(const CoverageReport& report);

// metrics.json of a scan; the ground-truth figures only when `groundTruth`.
nlohmann::json metricsJson(const SimulatedScan& s, double step, bool groundTruth);

}  // namespace csfa::cli
