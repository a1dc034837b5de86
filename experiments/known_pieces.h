#pragma once
// The experiments' --pieces check: every name must be a built-in test piece (meshes/test_pieces.h).
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "csfa/meshes/test_pieces.h"

namespace csfa::experiments {

// The first name in `names` that is no built-in test piece, reported on one line as `tool: --pieces: ...`;
// true when every name is one.
inline bool knownPieces(const std::vector<std::string>& names, const char* tool) {
  const auto& all = meshes::pieces();
  for (const std::string& name : names)
    if (std::none_of(all.begin(), all.end(), [&](const auto& p) { return p.name == name; })) {
      std::cerr << tool << ": --pieces: unknown piece '" << name << "'\n";
      return false;
    }
  return true;
}

}  // namespace csfa::experiments
