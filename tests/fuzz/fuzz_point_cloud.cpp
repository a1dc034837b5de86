// libFuzzer target: readPointCloud (the PLY reader behind `csfa eval --points`). An InputError is the
// expected answer to a bad file; anything else is a finding.
#include <cstddef>
#include <cstdint>

#include "csfa/error.h"
#include "csfa/io/scan_files.h"
#include "fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& path = csfa::fuzz::writeInput(data, size, ".ply");
  try {
    for (const auto& p : csfa::readPointCloud(path))
      if (!p.allFinite()) __builtin_trap();  // readPointCloud promises finite coordinates
  } catch (const csfa::InputError&) {
  }
  return 0;
}
