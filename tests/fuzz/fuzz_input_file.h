#pragma once
// csfa's parsers read files by path: each fuzz input is written to one scratch file per process
// (under /dev/shm when it exists, so that no disk is touched) and parsed from there.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace csfa::fuzz {

// Removed when the fuzzer exits normally (after -max_total_time or -runs); a crash leaves it behind
// next to the crash-* file libFuzzer writes, which holds the same bytes.
struct ScratchFile {
  std::filesystem::path path;
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};

inline const std::filesystem::path& scratchFile(const std::string& extension) {
  static const ScratchFile file{[&] {
    const std::filesystem::path dir =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    return dir / ("csfa-fuzz-" + std::to_string(::getpid()) + extension);
  }()};
  return file.path;
}

inline const std::filesystem::path& writeInput(const std::uint8_t* data, std::size_t size,
                                               const std::string& extension) {
  const std::filesystem::path& path = scratchFile(extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace csfa::fuzz
