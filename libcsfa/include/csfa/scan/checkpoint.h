#pragma once
// Checkpoint and resume of a simulated scan. A scan is the one drive loop (scan/drive.h) over a
// deterministic planner (and robot), so its whole state follows from two things: the readings the
// sensor gave so far, and where the sensor's own state (random streams, remembered lines, counters:
// Sensor::saveState) stood after the last of them. A checkpoint holds exactly that, plus the caller's
// description of the run (the CLI stores the command and its options there, so that a resumed run
// needs no other arguments and refuses other options).
//
// Resume: the same planner and robot are driven again by the same drive loop; the first K readings
// are answered from the checkpoint's log (a ReplaySensor, which also checks that every pose asked
// for is the logged one, bit for bit), then the live simulated sensor, restored to the saved state,
// takes over. The planner therefore sees the identical sequence of readings and the noise stream goes
// on where it stopped: the finished files are byte-identical to an uninterrupted run's. Replaying costs
// the planner's time but no ray casting.
//
// On disk, a folder (StagedFolder::createCheckpointFolder, beside the output folder) with
//  * readings.log: the readings, appended at each checkpoint, one record each (host byte order):
//      u8 kind (0 no data, 1 surface), 6 doubles pose (origin, axis), [6 doubles point, normal if
//      surface], u32 n, n x 6 doubles visited poses (Sensor::lastVisitedPoses; 0 for most sensors).
//    101 bytes for a surface reading, 53 for "no data", plus 48 per visited pose (the point sensor: 3).
//  * state.json: the commit point, replaced atomically (written to state.json.tmp, flushed, renamed):
//    format, the number of readings and log bytes it covers with the FNV-1a 64 hash of those bytes,
//    the sensor state (hex) with its hash, and the caller's run description. Bytes of readings.log past
//    `log_bytes` (a kill during an append) are ignored and cut off on resume, so a kill at any moment
//    leaves the previous checkpoint valid.
// Nothing is flushed to the disk (fsync): a killed process loses nothing the kernel already holds,
// and flushing cost about 14 ms per checkpoint (4 x the bowl's scan time at d = 3 mm, every 1000
// probes). After a power loss the latest checkpoint may be gone or fail its hashes: refused, never
// resumed wrongly.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "csfa/scan/record_replay.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

struct CheckpointOptions {
  std::size_t every = 0;  // probes between checkpoints; default 0 = no checkpoints; a given value must
                          // be >= 1
};

// Fields by key, as the other options structs (run.json "options", the CLI's --checkpoint-every).
template <class Fields>
void describeFields(CheckpointOptions& o, Fields&& f) {
  f("checkpoint_every", o.every,
    "Write a checkpoint every N probes (>= 1) beside --out, so that a killed scan continues with --resume");
}

// A checkpoint read back.
struct Checkpoint {
  std::string run;                      // the caller's description of the run, as it was given
  std::vector<ReadingRecord> readings;  // every reading so far; reading 0 is the start placement
  std::string sensorState;              // Sensor::saveState() after the last reading
  std::size_t probes() const { return readings.empty() ? 0 : readings.size() - 1; }
};

// True when `folder` holds a committed checkpoint (state.json).
bool hasCheckpoint(const std::filesystem::path& folder);

// Reads the checkpoint in `folder`. Throws InputError naming the file and the defect: no checkpoint,
// another format, a truncated or corrupt log or state.
Checkpoint readCheckpoint(const std::filesystem::path& folder);

// Writes checkpoints of one scan into a folder and, when resuming, replays one. Pass it as
// SimulatedScanOptions::checkpoint.
class ScanCheckpoint {
 public:
  // Checkpoints into `folder` (which exists) every `every` probes (>= 1; ParameterError
  // "checkpoint_every" otherwise); `run` is stored verbatim. With `resume` (read from `folder`), the
  // scan replays its readings first and later checkpoints extend its log.
  ScanCheckpoint(std::filesystem::path folder, std::size_t every, std::string run,
                 std::optional<Checkpoint> resume = std::nullopt);
  ~ScanCheckpoint();
  ScanCheckpoint(const ScanCheckpoint&) = delete;
  ScanCheckpoint& operator=(const ScanCheckpoint&) = delete;

  // The sensor the drive loop reads through, over the simulated `live` sensor (which must outlive this
  // object): answers the resumed readings from the log, then reads `live`, restored first to the
  // checkpoint's sensor state (InputError when that state does not fit `live`). Logs every reading and
  // writes a checkpoint after every `every`-th probe. Call once per scan.
  Sensor& attach(Sensor& live);

  // Writes a checkpoint of everything read so far, unless the last one already holds it. A scan stopped
  // by SimulatedScanOptions::cancel calls it before it returns, so it keeps every probe it took.
  // Throws InputError when the folder cannot be written. Does nothing once detached.
  void write();
  // Forgets the live sensor (the scan calls it when it ends: its sensor goes with it).
  void detach();

  std::size_t checkpointedProbes() const;  // probes the latest checkpoint holds (written or resumed)
  std::size_t replayedReadings() const;    // readings the resumed checkpoint held (0 for a fresh run)
  bool empty() const;                      // no checkpoint written or resumed yet

  // Called after every reading with the probes so far, before that probe's checkpoint is written.
  // Tests stop a run there as if it were killed; empty by default.
  std::function<void(std::size_t probes)> afterReading;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace csfa
