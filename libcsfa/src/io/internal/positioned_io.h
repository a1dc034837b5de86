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

// pread / pwrite of `size` bytes at offset `at`, repeated until all are moved; EINTR is retried, an
// error or end of file throws InputError("<what> failed (<reason>)").
template <class Byte, class Transfer>
void transferAllAt(Transfer transfer, int fd, Byte* p, std::size_t size, off_t at, const std::string& what) {
  while (size > 0) {
    const ssize_t n = transfer(fd, p, size, at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw InputError(what + " failed (" +
                       (n == 0 ? "no bytes transferred: end of file or full device" : std::strerror(errno)) +
                       ")");
    p += n;
    size -= static_cast<std::size_t>(n);
    at += n;
  }
}

// Reads `size` bytes at offset `at` into `out`.
inline void readAllAt(int fd, void* out, std::size_t size, off_t at, const std::string& what) {
  transferAllAt(::pread, fd, static_cast<char*>(out), size, at, what);
}

// Writes `size` bytes of `data` at offset `at`.
inline void writeAllAt(int fd, const void* data, std::size_t size, off_t at, const std::string& what) {
  transferAllAt(::pwrite, fd, static_cast<const char*>(data), size, at, what);
}

}  // namespace csfa::internal
