#include "csfa/io/staged_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string_view>
#include <system_error>
#include <vector>

#include "csfa/error.h"
#include "io/internal/pending_cleanup.h"

namespace csfa {

namespace fs = std::filesystem;

namespace {

// Names of the files the previous run put in a folder, so that a rerun replaces exactly those.
constexpr const char* kManifest = ".csfa-files";
// Written first into every staging folder: only folders holding it are ever removed as stale.
constexpr const char* kStagingMarker = ".csfa-staging";
// Inside every checkpoint folder: only folders holding it are ever removed or written into.
constexpr const char* kCheckpointMarker = ".csfa-checkpoint";
// First line of csfa's lock file; a file of that name with other content is not csfa's.
constexpr const char* kLockTag = "csfa output lock";

// ".NAME<suffix>" for the folder `folder` (appended piecewise: GCC 12 warns wrongly on "." + string).
std::string hiddenName(const fs::path& folder, const std::string& suffix) {
  std::string name(1, '.');
  name += folder.filename().string();
  name += suffix;
  return name;
}

void writeAll(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw InputError("--out: cannot write " + path.string());
}

std::string readHead(int fd) {
  char buf[128] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

// The lock file still names the inode we locked (a run that finished may have removed it meanwhile).
bool sameFile(int fd, const fs::path& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

// "<pid>-<n>": the part of a staging folder's name createStaging() puts between ".NAME." and ".partial".
bool isRunTag(std::string_view tag) {
  const auto dash = tag.find('-');
  auto digits = [](std::string_view t) {
    return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  return dash != std::string_view::npos && digits(tag.substr(0, dash)) && digits(tag.substr(dash + 1));
}

// Staging folders a killed run left for `name` in `parent`: ".NAME.<pid>-<n>.partial" with csfa's marker.
// (The exact pattern: ".scan.x.1-0.partial" belongs to a run into "scan.x", not to one into "scan".)
void removeStaleStaging(const fs::path& parent, const std::string& name) {
  const std::string prefix = hiddenName(parent / name, "."), suffix = ".partial";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() <= prefix.size() + suffix.size() || n.rfind(prefix, 0) != 0 ||
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0 ||
        !isRunTag(std::string_view(n).substr(prefix.size(), n.size() - prefix.size() - suffix.size())))
      continue;
    std::error_code ignored;
    if (e.is_directory(ignored) && fs::is_regular_file(e.path() / kStagingMarker, ignored))
      fs::remove_all(e.path(), ignored);
  }
}

}  // namespace

StagedFolder::StagedFolder(fs::path final, std::vector<std::string> writes) {
  if (final.empty()) throw ParameterError("--out: no output folder given");
  std::error_code ec;
  // "out/", "." and "a/../b" all name a folder: normalise so that the staging folder is a sibling.
  fs::path normal = fs::absolute(final).lexically_normal();
  if (!normal.has_filename()) normal = normal.parent_path();  // "out/" -> "out"
  final_ = fs::weakly_canonical(normal, ec);
  if (ec) throw InputError("--out: cannot resolve " + final.string() + ": " + ec.message());
  if (!final_.has_filename() || final_ == final_.root_path())
    throw ParameterError("--out: " + final.string() + " is not a folder csfa can write into");
  const fs::path parent = final_.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError("--out: cannot create " + parent.string() + ": " + ec.message());
  if (fs::exists(final_) && !fs::is_directory(final_))
    throw InputError("--out: " + final.string() + " exists and is not a folder");
  // Only an earlier csfa output or an empty folder may be written into.
  if (fs::is_directory(final_) && !fs::is_empty(final_) && !fs::exists(final_ / kManifest) &&
      !fs::exists(final_ / "run.json"))
    throw InputError("--out: " + final.string() + " is a non-empty folder that is not a csfa output folder");
  if (!writes.empty() && fs::is_directory(final_)) {
    // The earlier run's files: its manifest, or a run.json alone (a folder from before manifests).
    std::vector<std::string> earlier;
    std::ifstream manifest(final_ / kManifest);
    for (std::string name; std::getline(manifest, name);)
      if (!name.empty()) earlier.push_back(name);
    if (earlier.empty() && !fs::exists(final_ / kManifest) && fs::exists(final_ / "run.json"))
      earlier.push_back("run.json");
    const auto ours = [&](const std::string& name) {
      return std::find(writes.begin(), writes.end(), name) != writes.end();
    };
    if (!earlier.empty() && std::none_of(earlier.begin(), earlier.end(), ours)) {
      std::string listed;
      for (std::size_t i = 0; i < earlier.size() && i < 4; ++i) listed += (i ? ", " : "") + earlier[i];
      if (earlier.size() > 4) listed += ", ...";
      throw InputError("--out: " + final.string() + " holds another kind of csfa output (" + listed +
                       "), which this run would replace: choose another folder");
    }
  }
  lock();
  try {
    removeStaleStaging(parent, final_.filename().string());
    createStaging();
  } catch (...) {
    {
      std::lock_guard guard(io_internal::pendingCleanupMutex());
      std::error_code ignored;
      if (!staging_.empty()) fs::remove_all(staging_, ignored);
      io_internal::removePendingCleanup(cleanupId_);
    }
    ::unlink(lockPath_.c_str());
    ::close(lockFd_);
    throw;
  }
}

void StagedFolder::lock() {
  lockPath_ = final_.parent_path() / hiddenName(final_, ".lock");
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = ::open(lockPath_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError("--out: cannot create " + lockPath_.string() + ": " + std::strerror(errno));
    const std::string head = readHead(fd);
    if (!head.empty() && head.rfind(kLockTag, 0) != 0) {
      ::close(fd);
      throw InputError("--out: " + lockPath_.string() + " exists and is not csfa's lock file; move it away");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err != EWOULDBLOCK)
        throw InputError("--out: cannot lock " + lockPath_.string() + ": " + std::strerror(err));
      const auto pid = head.find("pid ");
      throw InputError("--out: " + final_.string() + " is being written by another csfa run" +
                       (pid == std::string::npos
                            ? std::string()
                            : " (" + head.substr(pid, head.find('\n', pid) - pid) + ")") +
                       "; wait for it or choose another folder");
    }
    if (!sameFile(fd, lockPath_)) {  // removed by the run that held it: lock the new one
      ::close(fd);
      continue;
    }
    const std::string text = std::string(kLockTag) + "\npid " + std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, text.data(), text.size(), 0) != ssize_t(text.size())) {
      ::close(fd);
      throw InputError("--out: cannot write " + lockPath_.string() + ": " + std::strerror(errno));
    }
    lockFd_ = fd;
    return;
  }
  throw InputError("--out: cannot lock " + lockPath_.string() + ": it keeps being replaced");
}

void StagedFolder::createStaging() {
  const fs::path parent = final_.parent_path();
  std::string pid = std::to_string(::getpid());
  const std::string base = hiddenName(final_, pid.insert(0, 1, '.').append(1, '-'));
  std::lock_guard guard(io_internal::pendingCleanupMutex());
  for (int n = 0;; ++n) {
    std::error_code ec;
    const fs::path candidate = parent / (base + std::to_string(n) + ".partial");
    if (fs::create_directory(candidate, ec)) {  // false: the name exists (not ours), try the next one
      staging_ = candidate;
      break;
    }
    if (ec) throw InputError("--out: cannot create " + candidate.string() + ": " + ec.message());
  }
  cleanupId_ = io_internal::addPendingCleanup({staging_, lockPath_, false});
  writeAll(staging_ / kStagingMarker, "staging folder of csfa for " + final_.string() + "\n");
}

StagedFolder::~StagedFolder() {
  {
    std::lock_guard guard(io_internal::pendingCleanupMutex());
    std::error_code ec;
    if (!committed_) fs::remove_all(staging_, ec);
    io_internal::removePendingCleanup(cleanupId_);
  }
  // Removed while still locked, so that no other run can hold a lock on a file nobody can find.
  ::unlink(lockPath_.c_str());
  ::close(lockFd_);
}

void StagedFolder::commit() {
  std::lock_guard guard(io_internal::pendingCleanupMutex());
  std::error_code ec;
  fs::remove(staging_ / kStagingMarker, ec);
  std::vector<std::string> names;  // sorted: the manifest's bytes do not depend on the file system
  for (const auto& e : fs::directory_iterator(staging_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string manifest;
  for (const std::string& name : names) manifest += name + "\n";
  if (!fs::exists(final_)) {
    writeAll(staging_ / kManifest, manifest);
    fs::rename(staging_, final_, ec);
    if (ec) throw InputError("--out: cannot move results into " + final_.string() + ": " + ec.message());
  } else {
    // Rerun into an earlier output folder: remove what the earlier run wrote, move the new files in
    // (replacing files of the same name), and leave anything else the user put there alone.
    {
      std::ifstream in(final_ / kManifest);
      std::string name;
      while (std::getline(in, name))
        if (!name.empty() && name.find('/') == std::string::npos && fs::is_regular_file(final_ / name, ec))
          fs::remove(final_ / name, ec);
    }
    for (const std::string& name : names) {
      fs::rename(staging_ / name, final_ / name, ec);
      if (ec)
        throw InputError("--out: cannot move " + name + " into " + final_.string() + ": " + ec.message());
    }
    writeAll(final_ / kManifest, manifest);
    fs::remove_all(staging_, ec);
  }
  committed_ = true;
  io_internal::markPendingCleanupCommitted(cleanupId_);
  if (const auto checkpoint = existingCheckpoint()) fs::remove_all(*checkpoint, ec);
}

void StagedFolder::reads(const fs::path& input, const std::string& option) const {
  std::error_code ec;
  const fs::path in = fs::weakly_canonical(fs::absolute(input).lexically_normal(), ec);
  if (ec || in.parent_path() != final_ || !fs::is_directory(final_, ec)) return;
  const std::string name = in.filename().string();
  bool earlier = !fs::exists(final_ / kManifest, ec) && fs::exists(final_ / "run.json", ec);
  std::ifstream manifest(final_ / kManifest);
  for (std::string line; !earlier && std::getline(manifest, line);) earlier = line == name;
  if (earlier)
    throw InputError("--out: " + final_.string() + " is the folder " + option + " reads " + name +
                     " from; writing there would replace what it holds: choose another folder");
}

fs::path StagedFolder::checkpointFolder() const {
  return final_.parent_path() / hiddenName(final_, ".checkpoint");
}

std::optional<fs::path> StagedFolder::existingCheckpoint() const {
  const fs::path folder = checkpointFolder();
  std::error_code ec;
  if (fs::is_directory(folder, ec) && fs::is_regular_file(folder / kCheckpointMarker, ec)) return folder;
  return std::nullopt;
}

fs::path StagedFolder::createCheckpointFolder() {
  const fs::path folder = checkpointFolder();
  std::error_code ec;
  if (existingCheckpoint()) {
    fs::remove_all(folder, ec);
    if (ec)
      throw InputError("--out: cannot remove the old checkpoint " + folder.string() + ": " + ec.message());
  } else if (fs::exists(fs::symlink_status(folder, ec))) {
    throw InputError("--out: " + folder.string() +
                     " exists and is not csfa's checkpoint folder; move it away");
  }
  if (!fs::create_directory(folder, ec) || ec)
    throw InputError("--out: cannot create " + folder.string() + ": " + ec.message());
  writeAll(folder / kCheckpointMarker, "checkpoint folder of csfa for " + final_.string() + "\n");
  return folder;
}

StagedFile::StagedFile(fs::path final) {
  if (final.empty() || !final.has_filename()) throw InputError("--out: no output file given");
  final_ = fs::absolute(final).lexically_normal();
  const fs::path parent = final_.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw InputError("--out: " + parent.string() + " is not a folder");
  if (fs::is_directory(final_, ec)) throw InputError("--out: " + final.string() + " is a folder");
  std::string pid = std::to_string(::getpid());
  const std::string base = hiddenName(final_, pid.insert(0, 1, '.').append(1, '-'));
  std::lock_guard guard(io_internal::pendingCleanupMutex());
  for (int n = 0;; ++n) {
    const fs::path candidate = parent / (base + std::to_string(n) + ".partial");
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      temp_ = candidate;
      break;
    }
    if (errno != EEXIST)
      throw InputError("--out: cannot create " + candidate.string() + ": " + std::strerror(errno));
  }
  cleanupId_ = io_internal::addPendingCleanup({temp_, fs::path(), false});
}

StagedFile::~StagedFile() {
  std::lock_guard guard(io_internal::pendingCleanupMutex());
  std::error_code ec;
  if (!committed_) fs::remove(temp_, ec);
  io_internal::removePendingCleanup(cleanupId_);
}

void StagedFile::commit() {
  std::lock_guard guard(io_internal::pendingCleanupMutex());
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) throw InputError("--out: cannot move the file into " + final_.string() + ": " + ec.message());
  committed_ = true;
  io_internal::markPendingCleanupCommitted(cleanupId_);
}

}  // namespace csfa
