#pragma once
// A Planner for the robot tests: hands out a fixed list of targets (put-back ones first) and records
// what it is told, so a test can drive the scan loop or a motion policy target by target.
#include <Eigen/Core>
#include <optional>
#include <utility>
#include <vector>

#include "csfa/planner/planner.h"

namespace csfa::testing {

class ListPlanner : public Planner {
 public:
  explicit ListPlanner(std::vector<Hypothesis> targets) : open_(std::move(targets)) {}
  void begin(const Hypothesis&) override {}
  std::optional<Hypothesis> next() override {
    if (open_.empty()) return std::nullopt;
    Hypothesis h = open_.front();
    open_.erase(open_.begin());
    return h;
  }
  void putBack(const std::vector<Hypothesis>& aside) override {
    open_.insert(open_.begin(), aside.begin(), aside.end());
  }
  void report(const Hypothesis& h, const SensorPose& pose,
              const std::optional<Measurement>& reading) override {
    reported.push_back({h.point, pose, reading.has_value()});
    result_.addProbe({h.point, pose, reading ? ProbeOutcome::Surface : ProbeOutcome::Boundary}, -1);
  }
  std::size_t openTargets() const override { return open_.size(); }
  // Surface the scan has discovered, as a test sets it (what result() reports as points and normals).
  void discover(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
    result_.points.push_back(point);
    result_.normals.push_back(normal);
  }
  const ScanResult& result() const override { return result_; }
  ScanResult takeResult() override { return std::move(result_); }
  void streamProbes(const ProbeStreamOptions&) override {}

  struct Report {
    Eigen::Vector3d target;
    SensorPose pose;
    bool data = false;  // the reading had data
  };
  std::vector<Report> reported;

 private:
  std::vector<Hypothesis> open_;
  ScanResult result_;
};

}  // namespace csfa::testing
