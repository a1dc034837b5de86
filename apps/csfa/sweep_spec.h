#pragma once
// A sweep SPEC (README, Sweeps): a JSON object whose "pieces" and/or "meshes" list the parts and whose
// every other key is a `csfa scan` option key (a describeFields key of SimulatedScanOptions, RobotSetup
// or ScanFileOptions) with a list of values. The cases are the Cartesian product of the lists in spec
// order, the first list varying slowest; "pieces" and "meshes" together are one axis, at the place of
// the first of them. Each case is a set of option values applied exactly as `csfa scan --key VALUE`
// would apply them, so a case run in process and its emitted command line scan the same thing.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "csfa/io/ply_format.h"
#include "csfa/scan/simulated_scan.h"
#include "mesh_source.h"

namespace csfa::cli {

struct SweepSetting {
  std::string key;               // option key, e.g. "step"
  nlohmann::ordered_json value;  // as given in the SPEC
};

struct SpecCase {
  std::size_t index = 0;               // position in the product
  MeshSource mesh;                     // a piece, or a mesh file by absolute path
  std::vector<SweepSetting> settings;  // this case's value of every option axis, in spec order
  SimulatedScanOptions options;        // defaults with the settings applied
  ScanFileOptions files;
  std::string folder;  // its folder's name under the sweep's output folder
};

struct SweepPlan {
  nlohmann::ordered_json spec;          // as given, mesh paths made absolute (written as sweep_spec.json)
  std::vector<std::string> optionKeys;  // the option axes, in spec order
  std::vector<SpecCase> cases;          // in product order
};

// Throws InputError (one line, naming the offending key) for malformed JSON, an unknown key, a value
// that is not a non-empty list, a value an option refuses, an unknown piece or an empty product.
SweepPlan readSweepSpec(const std::filesystem::path& file);
SweepPlan planSweep(const nlohmann::ordered_json& spec);

// The `csfa scan` arguments that run the case into `out` (after the program name).
std::vector<std::string> scanArguments(const SpecCase& c, const std::filesystem::path& out);
// The options object the case's run.json holds (all fields by key, as `csfa scan` writes them).
nlohmann::json optionsJson(const SpecCase& c);

// A word for a POSIX shell: as is when safe, else single-quoted.
std::string shellQuote(const std::string& word);

}  // namespace csfa::cli
