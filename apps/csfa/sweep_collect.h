#pragma once
// `csfa sweep collect DIR`: finds each case of DIR/sweep_spec.json among DIR's scan folders by what
// its run.json says it ran (the part and every option), not by folder name, so folders written by
// emitted jobs, by another host or by an earlier local run count alike.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sweep_spec.h"

namespace csfa::cli {

struct CollectReport {
  std::size_t cases = 0, found = 0;
  std::vector<std::string> missing;     // folders of cases no scan folder holds
  std::vector<std::string> duplicated;  // folders of cases that two or more scan folders hold
  std::vector<std::string> stray;       // scan folders that hold no case of the spec
};

// The JSON in `file`, or nothing when it is absent or unreadable.
std::optional<nlohmann::json> readJsonFile(const std::filesystem::path& file);

// True when `folder` holds a finished scan (metrics.json and run.json) of exactly this case.
bool holdsCase(const std::filesystem::path& folder, const SpecCase& c);

// Writes DIR/sweep.csv (one row per found case in spec order, no timing columns), DIR/sweep.json and
// DIR/sweep_timings.csv. Throws InputError when DIR has no sweep_spec.json.
CollectReport collectSweep(const std::filesystem::path& dir);

}  // namespace csfa::cli
