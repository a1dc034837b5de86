#pragma once
// An output folder written all-or-nothing.
#include <cstdint>
#include <filesystem>
#include <string>

namespace csfa {

// Files go to a hidden staging folder beside `final` (".NAME.<pid>-<n>.partial", unique to the run)
// and are moved into `final` on commit(); if the object dies uncommitted (an error, or an Interrupted
// exception after SIGINT/SIGTERM) the staging folder is removed and `final` is untouched.
//
// `final` may be new, empty, or an earlier csfa output folder (it has csfa's manifest .csfa-files or a
// run.json): then the files the earlier run wrote (listed in .csfa-files) are replaced and anything else
// in the folder is left alone. Any other non-empty folder is refused.
//
// One run at a time per folder: the constructor takes an exclusive lock (flock on ".NAME.lock" beside
// `final`, held until destruction, the file removed then) and throws InputError at once, naming the
// other run's pid, when another csfa run holds it. Holding the lock, it removes staging folders that
// killed runs left behind, recognised by csfa's marker file inside them; nothing without the marker
// is ever deleted.
class StagedFolder {
 public:
  explicit StagedFolder(std::filesystem::path final);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  void commit();

 private:
  void lock();
  void createStaging();
  std::filesystem::path final_, staging_, lockPath_;
  int lockFd_ = -1;
  std::uint64_t cleanupId_ = 0;
  bool committed_ = false;
};

}  // namespace csfa
