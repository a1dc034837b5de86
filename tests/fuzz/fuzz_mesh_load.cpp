// libFuzzer target: loadMesh on one format (CSFA_FUZZ_EXTENSION: ".stl", ".obj", ".ply" or ".off").
// A MeshError (or another InputError) is the expected answer to a bad file; anything else that escapes,
// a crash, a sanitizer report, a timeout or running out of memory is a finding.
#include <cstddef>
#include <cstdint>

#include "csfa/error.h"
#include "csfa/mesh/load.h"
#include "fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& path = csfa::fuzz::writeInput(data, size, CSFA_FUZZ_EXTENSION);
  try {
    const csfa::LoadResult r = csfa::loadMesh(path);
    if (r.mesh.faces.empty()) __builtin_trap();  // loadMesh promises at least one face
  } catch (const csfa::InputError&) {
  }
  return 0;
}
