// libFuzzer target: readReadingsCsv (the log `csfa replay` reads). An InputError is the expected answer
// to a bad file; anything else is a finding, and every record read is finite.
#include <cstddef>
#include <cstdint>

#include "csfa/error.h"
#include "csfa/io/readings_csv.h"
#include "fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& path = csfa::fuzz::writeInput(data, size, ".csv");
  try {
    for (const csfa::ReadingRecord& r : csfa::readReadingsCsv(path))
      if (!r.pose.origin.allFinite() || !r.pose.axis.allFinite() ||
          (r.reading && !r.reading->normal.allFinite()))
        __builtin_trap();
  } catch (const csfa::InputError&) {
  }
  return 0;
}
