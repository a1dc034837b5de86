#pragma once
// What must go when the process is ended by a signal before a StagedFolder could clean up after itself:
// StagedFolder registers its staging folder and lock file here, the interrupt watchdog removes whatever
// is registered before it ends the process. Private to the io area.
#include <cstdint>
#include <filesystem>
#include <mutex>

namespace csfa::io_internal {

struct PendingCleanup {
  std::filesystem::path staging;  // removed with everything in it (csfa created it, with a unique name)
  std::filesystem::path lock;     // the lock file beside the output folder; removed
  bool committed = false;         // the results are published: nothing is lost by ending the process
};

// Held by StagedFolder while it creates, commits or removes its staging folder, and by the watchdog
// while it cleans up, so that the watchdog never ends the process in the middle of a commit.
std::mutex& pendingCleanupMutex();

// Callers hold pendingCleanupMutex().
std::uint64_t addPendingCleanup(const PendingCleanup& cleanup);
void markPendingCleanupCommitted(std::uint64_t id);
void removePendingCleanup(std::uint64_t id);

}  // namespace csfa::io_internal
