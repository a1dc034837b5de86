#include "scan_metrics.h"

#include <cmath>
#include <sstream>

#include "csfa/planner/online_curvature.h"

namespace csfa::cli {

nlohmann::json toJson(const CoverageReport& r) {
  const auto inner = [&r](double v) { return r.countsNoSample() ? nlohmann::json() : nlohmann::json(v); };
  return {
      {"coverage", inner(r.coverage)},
      {"coverage_raw", r.rawCoverage},
      {"coverage_raster", inner(r.rasterCoverage)},
      {"largest_gap_mm", inner(r.largestGap)},
      {"largest_gap_raw_mm", r.largestGapRaw},
      {"ground_truth_samples", r.samples},
      {"rim_samples_excluded", r.rimSamples},
      {"area_mm2", r.area},
      {"points", r.points},
      {"over_sampling", r.overSampling},
  };
}

std::optional<std::string> coverageWarning(const CoverageReport& r, double rimBand) {
  if (!r.countsNoSample()) return std::nullopt;
  std::ostringstream s;
  s << "every one of the " << r.samples << " ground-truth samples lies within the rim band (" << rimBand
    << " mm of a boundary edge): the figures that leave the band out (coverage, "
    << "coverage_raster, largest_gap_mm) are null";
  return s.str();
}

namespace {

nlohmann::json robotMetrics(const SimulatedScan& s) {
  const RobotScanReport& rr = *s.robot;
  std::vector<double> travel(rr.travel.data(), rr.travel.data() + 6);
  nlohmann::json out = {
      {"start_reachable", rr.startReachable},
      {"reachable", rr.reachable},
      {"unreachable", rr.unreachable.size()},
      {"unreachable_area_mm2", s.unreachableArea},
      {"unreachable_samples", s.unreachableSamples},
      {"push_backs", rr.pushBacks},
      {"push_back_picks", rr.pushBackPicks},
      {"transits", rr.transits},
      {"transits_without_safe_point", rr.transitsWithoutSafePoint},
      {"unwinds", rr.unwinds},
      {"convex_rejections", rr.convexRejections},
      {"joint_travel_rad", travel},
      {"joint_travel_total_rad", rr.travel.sum()},
      {"motion_time_s", rr.motionSeconds},
      {"dwell_time_s", rr.dwellSeconds},
      {"scan_time_s", rr.totalSeconds()},
  };
  // The push-back threshold the scan ran with (resolved from the step when --motion-limit is not given).
  out["motion_limit_rad"] = std::isfinite(rr.motionLimit) ? nlohmann::json(rr.motionLimit) : nlohmann::json();
  if (rr.truth) {
    out["collisions"] = rr.truth->collisions;
    out["min_clearance_mm"] = rr.truth->minClearance;
    out["colliding_moves"] = rr.truth->collidingMoves;
    out["collision_samples"] = rr.truth->samples;
    out["measuring_contacts"] = rr.truth->measuringContacts;
    out["contact_probes"] = rr.truth->contactProbes;
    out["coverage_clear"] = rr.truth->clearCoverage;
  }
  if (rr.avoidance) {
    const AvoidanceReport& a = *rr.avoidance;
    out["avoidance"] = {{"checked_moves", a.checkedMoves},
                        {"blocked_moves", a.blockedMoves},
                        {"planned_transits", a.plannedTransits},
                        {"planned_moves", a.plannedMoves},
                        {"via_safe_point", a.viaSafePoint},
                        {"planning_failures", a.planningFailures},
                        {"waypoints", a.waypoints},
                        {"branch_changes", a.branchChanges},
                        {"blocked_targets", a.blockedTargets},
                        {"skipped_targets", a.skippedTargets},
                        {"shifted_standoffs", a.shiftedStandoffs},
                        {"tilted_poses", a.tiltedPoses},
                        {"guessed_points", a.guessedPoints},
                        {"camera_views", a.cameraViews},
                        {"camera_points", a.cameraPoints},
                        {"seen_targets", a.seenTargets},
                        {"revisited_targets", a.revisitedTargets},
                        {"start_refused", a.startRefused}};
  }
  return out;
}

// The crease retries (planner/csfa.h): counts by kind, and one row per retry probe with its target, for
// a figure of where they happened.
nlohmann::json retryMetrics(const ScanResult& scan) {
  std::size_t shorter = 0, tilted = 0, along = 0, withData = 0;
  nlohmann::json rows = nlohmann::json::array();
  for (const RetryRecord& r : scan.retries) {
    const ProbeRecord probe = scan.probe(r.probe);
    const bool surface = probe.outcome == ProbeOutcome::Surface;
    (r.kind == RetryKind::Shorter ? shorter : r.kind == RetryKind::Along ? along : tilted) += 1;
    withData += surface ? 1 : 0;
    const char* kind = r.kind == RetryKind::Shorter ? "shorter"
                       : r.kind == RetryKind::Along ? "along"
                                                    : "tilted";
    rows.push_back({r.probe, kind, r.rung, surface, probe.target.x(), probe.target.y(), probe.target.z()});
  }
  nlohmann::json out = {{"count", scan.retries.size()},
                        {"shorter", shorter},
                        {"tilted", tilted},
                        {"with_data", withData},
                        {"primary_probes", scan.primaryProbes},
                        {"sharp_turns", scan.sharpTurns},
                        {"columns", {"probe", "kind", "rung", "with_data", "x_mm", "y_mm", "z_mm"}},
                        {"rows", rows}};
  // Fine steps along crease lines (CreaseRetryOptions::refine): only when there were any, so that the
  // files of scans without them stay as they were.
  if (along > 0) out["along"] = along;
  return out;
}

}  // namespace

nlohmann::json metricsJson(const SimulatedScan& s, double step, bool groundTruth) {
  nlohmann::json metrics =
      groundTruth ? toJson(s.coverage) : nlohmann::json{{"points", s.scan.points.size()}};
  metrics["step_mm"] = step;
  metrics["leaf_width_mm"] = s.leafWidth;
  metrics["probes"] = s.path.probes;
  metrics["boundary_probes"] = s.path.boundaryProbes;
  metrics["hypotheses"] = s.scan.hypotheses;
  metrics["aliased"] = s.scan.aliased;
  metrics["outside_workspace"] = s.scan.outsideWorkspace;
  metrics["occupied_leaves"] = s.scan.occupiedLeaves;
  metrics["budget_exhausted"] = s.scan.budgetExhausted;
  const OnlineCurvatureSummary measured = summarize(s.scan.stepCurvature);
  metrics["measured_curvature_per_mm"] = {
      {"max_abs", measured.maxAbs}, {"q99_abs", measured.q99Abs}, {"median_abs", measured.medianAbs}};
  metrics["path_length_mm"] = s.path.pathLength;
  metrics["target_path_length_mm"] = s.path.targetPathLength;
  metrics["rearrangements"] = s.path.rearrangements;
  metrics["rearrangement_length_mm"] = s.path.rearrangementLength;
  // The shortest order's saddle rows and turned rows (planner/csfa.h): only when there were any, so
  // that the files of other scans stay as they were.
  if (s.scan.sectionRowPoints > 0) metrics["saddle_row_points"] = s.scan.sectionRowPoints;
  if (s.scan.rowsTurned) metrics["rows_turned"] = true;
  metrics["retries"] = retryMetrics(s.scan);
  if (s.robot) metrics["robot"] = robotMetrics(s);
  const auto stats = [](const ErrorStats& e) {
    return nlohmann::json{{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"count", e.count}};
  };
  if (groundTruth && s.accuracy) {
    metrics["point_error_mm"] = stats(s.accuracy->pointErrorMm);
    metrics["normal_error_deg"] = stats(s.accuracy->normalErrorDeg);
  }
  metrics["sensor"] = {{"readings_rejected", s.rejectedReadings},
                       {"readings_remeasured", s.remeasuredReadings},
                       {"extra_moves", s.sensorMoves},
                       {"extra_moves_mm", s.sensorMovesLength}};
  return metrics;
}

}  // namespace csfa::cli
