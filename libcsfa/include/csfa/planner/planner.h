#pragma once
// The planner seam (DESIGN.md, "Data flow"): a planner is asked for the next target and told what the
// sensor read there. It never knows whether the sensor is simulated, a replayed log or real hardware,
// nor whether a robot carries it. CSFA (planner/csfa.h) is one implementation; the drive loop
// (scan/drive.h) runs any of them.
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "csfa/sensor/sensor.h"

namespace csfa {

// A position to probe: the hypothesised surface point and the normal of the point it came from. The
// sensor is placed at stand-off along that normal and looks along its negative.
struct Hypothesis {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;
  std::int64_t parent = -1;  // index into ScanResult::points of the point it was hypothesised from
  double roll = 0.0;         // the sensor's turn about its axis (SensorPose::roll); default 0
};

// Where the sensor goes for `h`: origin at `standoff` along h.normal, looking along -h.normal, turned
// by h.roll.
SensorPose poseFor(const Hypothesis& h, double standoff);

enum class ProbeOutcome { Surface, Boundary };

// One probe as the consumers read it (ScanResult::probe, ScanResult::probeRecords). It is rebuilt from
// the compact record below; nothing holds a ProbeRecord per probe.
struct ProbeRecord {
  Eigen::Vector3d target;  // hypothesised surface point, mm
  SensorPose pose;         // where the sensor was
  ProbeOutcome outcome = ProbeOutcome::Boundary;
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();  // surface point measured (Surface only)
};

// A probe as stored: 40 bytes instead of the 104 of a ProbeRecord.
//  * The target stays double. path.csv prints targets with 6 decimals; a float has 24 mantissa bits, so
//    at 2048-4096 mm (a 3.2 m part) its spacing is 2^-12 mm = 0.24 um (0.12 um at 1-2 m): enough for
//    the geometry, not for the sixth decimal, and the files would change. Doubles keep them
//    byte-identical to full records.
//  * The measured point is not stored: it is ScanResult::points[point] (a Surface reading is the point
//    the planner appends right after the probe, so points are stored once).
//  * The pose is derived when it is exactly poseFor({target, normals[parent]}, standoff), which is what
//    the drive loop asks for whenever no robot or crease retry changed it: `pose` then holds the parent
//    point's index. Any other pose (the start, tilted retries, a robot's) is kept whole in the list's
//    table of explicit poses and `pose` indexes it. Derivation is checked bit for bit when the record is
//    added, so every pose read back equals the one reported.
struct CompactProbe {
  double target[3] = {0.0, 0.0, 0.0};  // mm
  std::uint32_t point = 0;             // Surface: index into ScanResult::points of the measured point
  std::uint32_t pose = 0;              // kExplicitPose clear: parent point index; set: explicit pose index
  std::uint8_t flags = 0;              // kSurface | kExplicitPose
  std::uint8_t reserved[7] = {};       // zero (the records are written to disk as they are)
  static constexpr std::uint8_t kSurface = 1, kExplicitPose = 2;
};
static_assert(sizeof(CompactProbe) <= 40, "a stored probe record must stay within 40 bytes");

// Where probe records go beyond an in-memory limit: an unnamed file (created and unlinked at once, so
// it never shows in `folder` and nothing is left behind by a crash) that the records are appended to in
// blocks; reads of those records come back from it. What a scan's memory then holds per probe is
// nothing: the cost of a 10^7-probe scan's records moves from 400 MB to at most `memoryLimit` x 40 B.
struct ProbeStreamOptions {
  std::size_t memoryLimit = 0;  // records kept in memory at most; 0 = all in memory (no file)
  std::string folder;           // where the file lives (the staged output folder); empty: system temp
};

namespace internal {
struct ProbeSpill;  // the file (planner.cpp)
}

// The probe records of a scan, in order: compact records in memory, the older ones in a file when
// streamed. Copies share the file (read-only for all but the one that keeps growing).
class ProbeList {
 public:
  ProbeList();
  ~ProbeList();
  ProbeList(const ProbeList&);
  ProbeList& operator=(const ProbeList&);
  ProbeList(ProbeList&&) noexcept;
  ProbeList& operator=(ProbeList&&) noexcept;

  std::size_t size() const { return spilled_ + tail_.size(); }
  bool empty() const { return size() == 0; }
  // Appends `r`, hypothesised from point `parent` (-1: none) of a scan with `normals`; `point` is the
  // index the measured point has (or will have, appended next) in the scan's points. Throws
  // InputError when the file cannot be written.
  void push(const ProbeRecord& r, std::int64_t parent, std::size_t point,
            const std::vector<Eigen::Vector3d>& normals);
  CompactProbe at(std::size_t i) const;  // i < size(); a streamed one is read from the file
  // Records [first, first + count) into out (count <= size() - first), one read for the streamed ones.
  void read(std::size_t first, std::size_t count, CompactProbe* out) const;
  // f(first, records) for consecutive blocks of at most `block` records [first, first + records.size()),
  // in order, streamed ones too (one read each).
  template <class F>
  void forEachBlock(std::size_t block, F&& f) const {
    std::vector<CompactProbe> buffer(std::min(block, size()));
    for (std::size_t first = 0; first < size(); first += block) {
      const std::size_t n = std::min(block, size() - first);
      read(first, n, buffer.data());
      f(first, std::span<const CompactProbe>(buffer.data(), n));
    }
  }
  const SensorPose& explicitPose(std::uint32_t k) const { return poses_[k]; }
  double standoff() const { return standoff_; }  // of the derived poses; NaN until one was derived
  std::size_t explicitPoses() const { return poses_.size(); }
  std::size_t inMemory() const { return tail_.size(); }  // records held in memory now
  std::size_t streamed() const { return spilled_; }      // records in the file
  std::size_t maxInMemory() const { return maxTail_; }   // the most records memory held at once

  // Streams from now on (call before the first push): at most o.memoryLimit records stay in memory.
  // Throws ParameterError("stream_folder", ...) when the file cannot be created.
  void stream(const ProbeStreamOptions& o);
  // Reserves address space (memory/internal/address_space.h) for `count` in-memory records.
  void reserveAddressSpace(std::size_t count);

 private:
  void spill();
  std::vector<CompactProbe> tail_;  // records [spilled_, size())
  std::vector<SensorPose> poses_;   // explicit poses
  std::size_t spilled_ = 0, maxTail_ = 0, limit_ = 0;
  double standoff_;
  std::shared_ptr<internal::ProbeSpill> spill_;
};

// A probe the crease retries (planner/csfa.h, CreaseRetryOptions) added after a step that failed.
enum class RetryKind : std::uint8_t {
  Shorter,  // the same direction at a shorter step, d/2, d/4, ...
  Tilted,   // the sensor tilted about the crease axis towards the probable second face
  Along,    // a fine step along a crease line from a reading near it (CreaseRetryOptions::refine)
};
struct RetryRecord {
  std::size_t probe = 0;  // index into the scan's probes (ScanResult::probe: its target and pose say where)
  RetryKind kind = RetryKind::Shorter;
  int rung = 1;  // position on the failed step's ladder, 1 = first retry (Along: on its walk)
};

struct ScanResult {
  std::vector<Eigen::Vector3d> points;   // discovered surface points, in discovery order, mm
  std::vector<Eigen::Vector3d> normals;  // their measured unit normals (sensor side)
  std::vector<double> stepCurvature;     // per point: normal curvature along the step from its parent
                                         // (planner/online_curvature.h), 1/mm; NaN for the start
  ProbeList probeList;                   // every probe in order (probe(i), probeRecords())
  std::size_t hypotheses = 0;            // hypotheses put on the open list
  std::size_t aliased = 0;               // hypotheses dropped because their leaf was already taken
  std::size_t outsideWorkspace = 0;      // hypotheses dropped outside the workspace box
  std::size_t boundaryProbes = 0;        // probes that returned no data
  std::size_t occupiedLeaves = 0;        // leaves taken at the end, with the crease retries' pose
                                         // balls (planner/csfa.h): every probe consumed one
  std::size_t memoryBytes = 0;           // memory backend footprint at the end
  bool budgetExhausted = false;          // stopped by the probe budget with targets left
  std::vector<Eigen::Vector3d> dropped;  // aliased hypotheses (only when the planner records them)
  std::vector<RetryRecord> retries;      // crease retries, in probe order (empty when they are off)
  std::size_t primaryProbes = 0;         // probes of neighbours at the full step (not retries)
  std::size_t sharpTurns = 0;            // readings whose normal turned more than the sharp angle from
                                         // the parent's (CreaseRetryOptions::sharpDeg)
  std::size_t sectionRowPoints = 0;      // shortest order: points whose rows kept to a plane section on
                                         // saddle-shaped ground (planner/csfa.h)
  bool rowsTurned = false;               // shortest order: the rows turned onto the flatter direction
                                         // at the first row change (CsfaOptions::flatterRows)

  // The probe records, rebuilt from probeList (their measured points from `points`, derived poses from
  // `normals`).
  class ProbeRange;
  std::size_t probeCount() const { return probeList.size(); }
  ProbeRecord probe(std::size_t i) const;  // i < probeCount()
  ProbeRecord expand(const CompactProbe& c) const;
  ProbeRange probeRecords() const;  // for (const ProbeRecord& p : scan.probeRecords()), in order
  // Appends a probe hypothesised from point `parent` (-1: none). A Surface record's measured point is
  // the one appended to `points` next (points.size() now), as both planners do.
  void addProbe(const ProbeRecord& r, std::int64_t parent) {
    probeList.push(r, parent, points.size(), normals);
  }
};

// Reads the records in blocks (from the file when streamed); input iterators yielding values.
class ScanResult::ProbeRange {
 public:
  explicit ProbeRange(const ScanResult& scan) : scan_(&scan) {}
  class iterator {
   public:
    using iterator_category = std::input_iterator_tag;
    using value_type = ProbeRecord;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = ProbeRecord;
    iterator(const ProbeRange* r, std::size_t i) : r_(r), i_(i) {}
    ProbeRecord operator*() const { return r_->get(i_); }
    iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator==(const iterator& o) const { return i_ == o.i_; }
    bool operator!=(const iterator& o) const { return i_ != o.i_; }

   private:
    const ProbeRange* r_;
    std::size_t i_;
  };
  iterator begin() const { return {this, 0}; }
  iterator end() const { return {this, scan_->probeCount()}; }
  std::size_t size() const { return scan_->probeCount(); }

 private:
  ProbeRecord get(std::size_t i) const;
  static constexpr std::size_t kBlock = 4096;
  const ScanResult* scan_;
  mutable std::vector<CompactProbe> block_;
  mutable std::size_t first_ = 0;
};

inline ScanResult::ProbeRange ScanResult::probeRecords() const { return ProbeRange(*this); }

// Ask/tell. The drive loop calls begin() once with the start reading (P1, N1), then alternates
// next() and report() until next() returns nothing; a robot's motion policy may take several targets
// with next() and hand back the ones it does not probe with putBack() before the next report().
class Planner {
 public:
  virtual ~Planner() = default;
  // The first target: the reading at the operator's placement (Algorithm 2, lines 3-5).
  virtual void begin(const Hypothesis& first) = 0;
  // The next target worth probing, or nothing when the scan is over.
  virtual std::optional<Hypothesis> next() = 0;
  // Returns targets taken with next() but not probed; aside[0] is offered again first.
  virtual void putBack(const std::vector<Hypothesis>& aside) = 0;
  // The reading taken at `pose` for target `h` (nothing = no data: ambient space or out of reach).
  virtual void report(const Hypothesis& h, const SensorPose& pose,
                      const std::optional<Measurement>& reading) = 0;
  // A robot's scan: the arm's motion time to the target about to be reported, s (called just before
  // report(); default: ignored).
  virtual void noteMove(double /*seconds*/) {}
  virtual std::size_t openTargets() const = 0;  // targets still waiting (for progress reports)
  // The targets the last report() put on the open list, in push order (a hint for Sensor::prefetch;
  // default: none). Valid until the next call of any other method.
  virtual std::span<const Hypothesis> lastPushed() const { return {}; }
  virtual const ScanResult& result() const = 0;
  virtual ScanResult takeResult() = 0;  // ends the scan: the planner is spent afterwards
  // Where the result's probe records go (ProbeList::stream); before begin().
  virtual void streamProbes(const ProbeStreamOptions& options) = 0;
};

struct ScanProgress {
  std::size_t probes = 0, points = 0, open = 0;
};
using ProgressCallback = std::function<void(const ScanProgress&)>;
// The result so far, on the scan's thread, for work beside the scan (scan/beside_scan.h): a call copies
// what it needs and returns; the result changes after it (points, normals and probes are only appended).
using ScanObserver = std::function<void(const ScanResult&)>;

}  // namespace csfa
