#pragma once
// Whole reads and writes at an offset of a file descriptor (pread / pwrite until done, retried on
// EINTR), for the scan's spill files: the probe records (planner/planner.cpp) and the proximity
// memory's exact points (memory/proximity_memory.cpp).
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <string>

#include "csfa/error.h"

namespace csfa::internal {

// Reads `size` bytes at offset `at` into `out`; throws InputError("<what> failed (<errno text>)").
inline void readAllAt(int fd, void* out, std::size_t size, off_t at, const std::string& what) {
  char* p = static_cast<char*>(out);
  while (size > 0) {
    const ssize_t n = ::pread(fd, p, size, at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw InputError(what + " failed (" + std::strerror(errno) + ")");
    p += n;
    size -= static_cast<std::size_t>(n);
    at += n;
  }
}

// Writes `size` bytes of `data` at offset `at`; throws InputError("<what> failed (<errno text>)").
inline void writeAllAt(int fd, const void* data, std::size_t size, off_t at, const std::string& what) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::pwrite(fd, p, size, at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw InputError(what + " failed (" + std::strerror(errno) + ")");
    p += n;
    size -= static_cast<std::size_t>(n);
    at += n;
  }
}

}  // namespace csfa::internal
