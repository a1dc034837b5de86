#pragma once
// The Complete-Surface-Finding Algorithm (Algorithm 2 of Poole et al. 2021): a 3D flood fill over a
// memory of visited leaves, driven only by what the sensor measures.
//
// Deliberate deviation from the printed pseudo-code (AliasRule::Consuming, the default). As printed, the
// memory holds *measured* points but is tested with *hypothesised* ones, so a hypothesis whose leaf never
// receives a measured point can be hypothesised again and again and the scan has no termination bound
// (it over-samples a tube by two orders of magnitude and may not finish on a part with creases). Here:
//   * a probe occupies the leaf of its hypothesis as well as the leaf of the point it measured;
//   * a hypothesis popped from the open list whose leaf has meanwhile been taken is skipped (aliased);
//   * a probe with no data marks its hypothesis leaf as ambient space (a boundary) and hypothesises
//     nothing.
// Every probe therefore consumes a leaf that was free, so probes <= leaves in the workspace: termination
// by construction. AliasRule::Literal keeps the printed behaviour, bounded by a probe budget.
//
// Crease retries (CreaseRetryOptions, off unless enabled; `--online` enables them by default). At a
// crease the flood fill's step of d lands where the tri-laser cannot read: past a convex crease a beam
// misses, before a concave one a beam reads the second face too short or misses behind it, and the
// fill stopped at the first crease. A probe of a neighbour at the full step (a primary probe) that
// returns no data starts a ladder of at most K retries from the same parent point p (unit normal n)
// in the same tangent direction t, each probed only if the one before it returned no data:
//   rungs 1..H        the step d/2, ..., d/2^H along t with normal n (up to the crease);
//   rungs H+1, H+2    the half step, the sensor tilted by +theta (towards t) and by -theta: a
//                     footprint straddling the crease, a point near the crease line;
//   rungs H+3 ... K   the second face guessed bent by +theta, -theta, +2 theta, -2 theta, ... (convex,
//                     > 0, up to 135 degrees; concave up to 90: past that one face hides the other):
//                     the crease guessed one aperture a ahead of p, the sensor along the guessed face's
//                     normal cos(phi) n + sin(phi) t, aimed a + d/2 along that face.
// With theta = 30: K = H + 2 + 7. A retry that reads a point ends its ladder: the point is stored
// and hypothesises its neighbours like any other, so the fill goes on over the second face. Except a
// shorter rung's point (still before the crease): its own step along t mostly falls in the failed
// step's leaf or ball and is never probed, so the same ladder goes on from that point (its normal, t
// projected into its tangent plane) with the next rung, the next halving or the tilts; rungs keep
// increasing, so a failed primary step still starts at most K retries in all. A rung
// whose target lies within r_f = d / 2^(H+1) of a point already measured is skipped, and each retry
// probed consumes a free ball of radius r_f in pose space (the pose (q, n) taken as the point q + d n),
// so no pose is retried twice. Bound: primary probes consume free leaves (balls) as above and each
// starts at most one ladder, so
//   retry probes <= K x primary probes,  probes <= (K + 1) x primary probes,
// and every probe consumes a free cell (a leaf or ball of the memory, or a retry's pose ball):
//   probes <= ScanResult::occupiedLeaves, which counts both.
// (ScanResult::retries and ::primaryProbes report them; tests/planner/crease_retry_test.cpp checks
// the bound on several pieces, orders and memories.)
// Fine steps along the crease line (refine N > 0). A footprint of radius a reads no nearer to a crease
// than a/2 to a from either face, depending on how the beam circle is turned, so at the step d
// the crease line itself is within d of a reading only where the circle happens to be turned
// favourably. A pose on the bisector of the two faces aimed at the crease line straddles it and reads
// a point within d of the line and of both faces' first millimetre (2.9 mm off a right-angle crease,
// 1.1-1.7 mm off 30-60 degree ones), so the planner walks such poses along the line at the fine step
// s = d/2^N. Face normals are the normals many readings share (a plane's readings all read the
// same; readings straddling a crease or on a curved surface scatter): a walk starts at a reading with
// a face normal whose ancestor a few steps back has another face normal, turned by 20-155 degrees
// (a crossing read while either bin had too few votes waits until both have), with the crease line
// where their tangent planes meet (within 2 (a + d) of both points) and not walked yet. The first
// pose is on the line (the target moved by (a/2) tan(turn/2) into the part at a convex crease and out
// of it at a concave one, so that the beams' ranges centre on the stand-off); then the walk goes one
// way and the other by s, each step taken only if the last one read a point that straddles the crease
// (its normal more than 3 degrees from both faces' and within 20 of the step before), lies within d
// of the line and not within 0.6 s of a point another walk read. Each fine step consumes a free ball
// of radius s/2 in pose space (the pose as the point q + d n, as for the retries), so the walks add
// a finite number of probes, counted in occupiedLeaves: probes <= ScanResult::occupiedLeaves still
// holds. They are RetryKind::Along records in ScanResult::retries (rung: the step's position on its
// walk), outside the ladders' bound of K per primary probe.
// At a convex crease where (a/2) tan(turn/2) exceeds a/2 + 0.25 mm (sharper than about 95 degrees) a
// straddling pose's beams spread over more depth than the window holds, or read far from the line, so
// each face's edge is walked instead: the sensor square on to the face, its axis a/2 + 0.25 mm from
// the line, the beam triangle turned (Hypothesis::roll, SensorPose::roll) so that two beams lie 0.25
// mm inside the face side by side along the line and the third across, away from it; the same steps
// of s, each taken while the reading lies on that face and within d of the line.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "csfa/geometry/aabb.h"
#include "csfa/memory/visited_memory.h"
#include "csfa/planner/planner.h"

namespace csfa {

enum class AliasRule {
  Consuming,  // every probe consumes a free leaf (default; terminates by construction)
  Literal,    // Algorithm 2 exactly as printed; needs a probe budget
};
AliasRule parseAliasRule(const std::string& name);  // "consuming" | "literal"; throws ParameterError
std::string toString(AliasRule rule);

// Which open hypothesis is probed next. All orders push the same four neighbours per point (rotated
// into the --prefer direction when one is given) and consume a free leaf per probe, so the termination
// bound and the coverage do not depend on the order; only the path does.
enum class ProbeOrder {
  Lifo,      // Algorithm 2: the open list is a stack, pushed -x, +x, -y, +y (default)
  Scanline,  // the paper's scanline variant: rows along a travel direction kept from the parent's (or
             // --prefer), boustrophedon row changes
  Shortest,  // scanline pushes; when the top of the stack is more than one step (1.01 d) away, of the
             // free open hypotheses no more than d/4 farther than the nearest, the one with the fewest
             // free neighbours (then the nearest, then the topmost) instead: the frontier is followed;
             // when the top is one step on, a free hypothesis as near (+ d/4) with fewer free
             // neighbours than the top goes first (a row's end, a point beyond the rim). A neighbour
             // within a step of a probe that read nothing counts as not free (it most likely lies off
             // the surface), so a void's rim is taken as the rows pass it. After a row change the
             // step back along the new row goes first, unless the previous row came round to its own
             // start (a closed row): then the new row runs back at once. The first row runs as
             // CsfaOptions::rowsAcross says. On saddle-shaped ground (the normal curvatures measured
             // along and across the rows of opposite signs) rows keep to plane sections and the
             // override takes no candidate more than d/2 ahead across the row (CsfaOptions::saddleRows);
             // where the surface bends less across the first row than along it, the rows turn a
             // quarter turn at the first row change (CsfaOptions::flatterRows), and with a robot also
             // where the step across cost the arm less (CsfaOptions::armRows)
};
ProbeOrder parseProbeOrder(
    const std::string& name);  // "lifo" | "scanline" | "shortest"; throws ParameterError
std::string toString(ProbeOrder order);

// The crease retries described at the top of this file.
struct CreaseRetryOptions {
  bool enabled = false;      // retry steps that return no data; default off (the online mode: on)
  std::size_t halvings = 2;  // H: retries at d/2 ... d/2^H before the tilts; default 2; [0, 6]
  double tiltDeg = 30.0;     // theta, the tilt step of the tilted retries, degrees; 0 = no tilts;
                             // default 30; [0, 80]
  double aperture = 5.0;     // a: radius of the sensor's footprint (the tri-laser's beam circle), mm;
                             // where the tilted retries aim; default 5; (0, 100]
  double sharpDeg = 30.0;    // a reading whose normal turns more than this from its parent's counts as a
                             // sharp turn (ScanResult::sharpTurns), degrees; default 30; (0, 180]
  std::size_t refine = 1;    // N: walks along crease lines at the fine step d/2^N (above); 0 = none;
                             // default 1; [0, 3]
};
void validate(const CreaseRetryOptions& options);  // throws ParameterError naming the option
// K: the most retries one failed primary probe can start (H + 2 with tilts, H without); 0 when off.
std::size_t maxRetriesPerProbe(const CreaseRetryOptions& options);

struct CsfaOptions {
  double step = 3.0;             // step d between neighbouring hypotheses, mm; default 3; (0, 1000]
  double leafWidth = 0.0;        // leaf width w of the octree/hash memory, mm; required for those,
                                 // > 0 and within [step / 100, 100 step] (see leaf_width.h)
  double exclusionRadius = 0.0;  // ball radius of the proximity memory, mm; required for it, > 0 and
                                 // within [step / 100, 100 step]
  Aabb workspace;                // reach Delta X: hypotheses outside are dropped; required, non-empty
  AliasRule rule = AliasRule::Consuming;
  MemoryBackend memory =
      MemoryBackend::Hash;              // visited-memory container; default hash (same answers as octree)
  std::size_t probeBudget = 0;          // stop after this many probes; 0 = none (Literal: 0 means 2e7)
  bool recordDropped = false;           // keep aliased hypotheses in ScanResult::dropped (diagnostics, tests)
  ProbeOrder order = ProbeOrder::Lifo;  // see ProbeOrder; default lifo
  std::optional<Eigen::Vector3d> prefer;      // row direction, projected into each tangent plane; non-zero,
                                              // finite; scanline and shortest only; default none
  std::optional<Eigen::Vector3d> rowsAcross;  // shortest without prefer: its first row runs along the
                                              // tangent frame axis more nearly perpendicular to this
                                              // direction; default none: along the frame's y axis, as
                                              // lifo's stack runs. A scan with a robot sets it to the
                                              // horizontal direction from the base to the start, so that
                                              // the base joint sweeps the rows; non-zero, finite
  bool saddleRows = true;     // shortest without prefer, and a leaf or ball of at least d / sqrt(2): on
                              // saddle-shaped ground each row keeps to the plane section normal to the
                              // across direction where the ground first measured so, and the one-step
                              // override takes no candidate more than d/2 ahead across the row
                              // (planner/csfa.cpp, "Saddle rows"); ScanResult::sectionRowPoints counts the
                              // points; default on (false: the rows follow the tangent frame everywhere)
  bool flatterRows = true;    // shortest without prefer: at the first row change (once the curvature
                              // noise is known), when the surface bends less across the rows than along
                              // them by more than 1/500 mm^-1 and three times a step's noise, the rows
                              // turn to run across (along a cylinder's axis, along a wing's span);
                              // ScanResult::rowsTurned; default on
  bool armRows = false;       // shortest without prefer, with a robot (Planner::noteMove): at the first row
                              // change, when the step across cost the arm less than 0.8 of the first row's
                              // mean step (8 or more of them), the rows turn a quarter turn as the flatter
                              // rows turn them (planner/csfa.cpp, "Arm rows"); ScanResult::rowsTurned. One
                              // step across, where the first row ends, decides for the whole part: with
                              // the UR10e on -X it shortens the bowl's scan, on -Y it lengthens it;
                              // default off (CLI --arm-rows)
  bool parallelRows = false;  // shortest without prefer, and a leaf or ball of at least d / sqrt(2): rows
                              // keep parallel to the first row (to the turned one when the rows turn),
                              // its travel projected into each tangent plane as --prefer's is, where it
                              // lies well out of the normal (|t0 . n| < 0.9), is more than 2 degrees off
                              // the tangent frame's axis (flat ground keeps the axis) and no plane
                              // section (saddleRows) applies; with a robot (rowsAcross) the first row's
                              // travel made level. Rows on curved ground then do not drift and crowd
                              // (fewer probes, a shorter robot scan on the bowl and the sphere), but on a
                              // closed part they converge where the reference meets the normal, and
                              // the path per probe grows (planner/csfa.cpp, "Parallel rows"); default
                              // off (CLI --parallel-rows)
  bool staggerRows = false;   // shortest, a leaf or ball of at least d / sqrt(2), no crease retries: rows
                              // 1.2 d apart, each half a step along from the last, so that between the
                              // rows no surface point lies farther from a probe than on the d x d
                              // lattice (0.704 d against d / sqrt(2)), with 1/1.2 of its probes; beside
                              // an edge along the rows the last row may stop up to 1.2 d short
                              // (planner/csfa.cpp, "Staggered rows"); default off (CLI --stagger-rows)
  CreaseRetryOptions retry;   // crease retries; default off
};
void validate(const CsfaOptions& options);  // throws ParameterError naming the option

// The rules of the rows that need no leaf width to check: which order each applies to, --prefer, and
// the crease retries. validate(CsfaOptions) checks them; a scan's set-up checks them before it loads
// the mesh (scan/planner_setup.h), and a sweep before it writes its folder.
struct RowRules {
  ProbeOrder order = ProbeOrder::Lifo;
  bool prefer = false;  // a --prefer direction is given
  bool armRows = false, parallelRows = false, staggerRows = false;
  bool retries = false;  // crease retries are on
};
void validate(const RowRules& rules);  // throws ParameterError naming the option

// The planner lives across a scan: open list, memory and result. The drive loop (scan/drive.h) runs it
// against a sensor, with or without a robot.
class CsfaPlanner final : public Planner {
 public:
  explicit CsfaPlanner(const CsfaOptions& options);                  // validates; begin() must follow
  CsfaPlanner(const CsfaOptions& options, const Hypothesis& start);  // the same, then begin(start)
  ~CsfaPlanner() override;
  CsfaPlanner(CsfaPlanner&&) noexcept;
  CsfaPlanner& operator=(CsfaPlanner&&) noexcept;

  void begin(const Hypothesis& first) override;  // throws ParameterError outside the workspace
  // Pops the next hypothesis worth probing (skipping aliased ones), or nothing when the scan is over.
  std::optional<Hypothesis> next() override;
  // The ones set aside go back on top of the stack, aside[0] topmost.
  void putBack(const std::vector<Hypothesis>& aside) override;
  void report(const Hypothesis& h, const SensorPose& pose,
              const std::optional<Measurement>& reading) override;
  std::size_t openTargets() const override;
  std::span<const Hypothesis> lastPushed() const override;
  void noteMove(double seconds) override;  // CsfaOptions::armRows
  const ScanResult& result() const override;
  ScanResult takeResult() override;
  void streamProbes(const ProbeStreamOptions& options) override;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace csfa
