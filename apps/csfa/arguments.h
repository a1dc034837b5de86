#pragma once
// Checks on the raw command line made before CLI11 sees it.
#include <optional>
#include <string>
#include <vector>

namespace csfa::cli {

// The one-line error for the first argument that is not valid UTF-8 (every argument ends up in
// run.json, and JSON is UTF-8), naming the option it belongs to and the offending byte; nullopt when
// all are valid.
std::optional<std::string> invalidUtf8Argument(const std::vector<std::string>& args);

}  // namespace csfa::cli
