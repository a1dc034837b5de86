#pragma once
// An output folder written all-or-nothing.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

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
//
// Checkpoints (scan/checkpoint.h) of a run into `final` live in ".NAME.checkpoint" beside it, with
// csfa's checkpoint marker inside. Unlike the staging folder they outlive the run when it stops
// uncommitted, by a signal or a kill: that is what they are for. commit() removes it (the published
// folder supersedes it); a checkpointed run starting afresh replaces it.
class StagedFolder {
 public:
  // `writes`: some of the files the run will write (e.g. points.ply, run.json). When given, an earlier
  // csfa output folder that holds none of them is another kind of output (a scan, where a curvature or
  // raster run is asked to write), and is refused at once (InputError) rather than replaced.
  explicit StagedFolder(std::filesystem::path final, std::vector<std::string> writes = {});
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  void commit();
  // A run that reads `input` (given by `option`) refuses to write over it: throws InputError when
  // `input` is one of the earlier run's files in the output folder (listed in .csfa-files, or any file
  // of a csfa folder without that list), which commit() would remove. `csfa replay --readings
  // S/readings.csv --out S` would otherwise replace the scan it replays.
  void reads(const std::filesystem::path& input, const std::string& option) const;

  // ".NAME.checkpoint" beside the output folder, whether or not it exists.
  std::filesystem::path checkpointFolder() const;
  // The checkpoint folder if it exists and is csfa's (has the marker); nothing otherwise.
  std::optional<std::filesystem::path> existingCheckpoint() const;
  // An empty checkpoint folder with the marker, replacing an earlier csfa one. Throws InputError when
  // a file or folder of that name exists that csfa did not make.
  std::filesystem::path createCheckpointFolder();

 private:
  void lock();
  void createStaging();
  std::filesystem::path final_, staging_, lockPath_;
  int lockFd_ = -1;
  std::uint64_t cleanupId_ = 0;
  bool committed_ = false;
};

// One output file written all-or-nothing: the bytes go to a hidden ".NAME.<pid>-<n>.partial" beside
// `final` and replace it by rename() on commit(), so a reader sees the old file or the new one, never
// a part. Uncommitted (an error, SIGINT/SIGTERM), the temporary file is removed and `final` is
// untouched. Concurrent writers of one file each publish a complete file; the last rename wins.
class StagedFile {
 public:
  explicit StagedFile(std::filesystem::path final);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  const std::filesystem::path& path() const { return temp_; }  // where to write
  void commit();

 private:
  std::filesystem::path final_, temp_;
  std::uint64_t cleanupId_ = 0;
  bool committed_ = false;
};

}  // namespace csfa
