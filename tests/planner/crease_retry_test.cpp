// The crease retries of the CSFA planner (planner/csfa.h, "Crease retries"): the ladder on an analytic
// crease of two half-planes read by an analytic tri-laser, the termination bound with retries on
// several pieces, orders and memories, the new pieces' coverage targets in the online mode, and no
// regression on a smooth piece.
#include "planner/internal/crease_retry.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"
#include "csfa/meshes/test_pieces.h"
#include "csfa/planner/csfa.h"
#include "csfa/scan/simulated_scan.h"
#include "csfa/sensor/tri_laser.h"
#include "support/fixtures.h"

namespace csfa {
namespace {

constexpr double kPi = std::numbers::pi;

// Two half-planes meeting on the y axis: face A is z = 0 for x <= 0 (normal +z), face B leaves the
// crease along (cos b, 0, -sin b) for a bend b (> 0 convex, < 0 concave), both |y| <= h and up to L
// from the crease. Read as the tri-laser reads a mesh: three beams parallel to the axis on a circle
// of radius 5, the nearest hit of each in range 25-35, the plane through the three hits.
class CreaseSensor final : public Sensor {
 public:
  CreaseSensor(double bendDeg, double h, double length) : h_(h), length_(length) {
    const double b = bendDeg * kPi / 180;
    dirB_ = Eigen::Vector3d(std::cos(b), 0, -std::sin(b));
    normalB_ = Eigen::Vector3d(std::sin(b), 0, std::cos(b));
  }
  std::optional<Measurement> measure(const SensorPose& pose) override {
    const std::array<Eigen::Vector3d, 3> offsets = beamOffsets(pose.axis, pose.roll);
    std::array<Eigen::Vector3d, 3> hits;
    for (int k = 0; k < 3; ++k) {
      const std::optional<double> s = cast(pose.origin + offsets[k], pose.axis);
      if (!s || *s < 25.0 || *s > 35.0) return std::nullopt;
      hits[k] = pose.origin + offsets[k] + *s * pose.axis;
    }
    Eigen::Vector3d n = (hits[1] - hits[0]).cross(hits[2] - hits[0]).normalized();
    if (n.dot(pose.axis) > 0) n = -n;
    const double s = (hits[0] - pose.origin).dot(n) / pose.axis.dot(n);
    return Measurement{pose.origin + s * pose.axis, n};
  }
  double standoff() const override { return 30.0; }
  // Samples of both faces near the crease (|x| within `band` along each face), mm.
  std::vector<Eigen::Vector3d> samples(double band, double pitch) const {
    std::vector<Eigen::Vector3d> out;
    for (double y = -h_ + 10; y <= h_ - 10; y += pitch)
      for (double u = 0; u <= band; u += pitch) {
        out.emplace_back(-u, y, 0);
        out.push_back(Eigen::Vector3d(0, y, 0) + u * dirB_);
      }
    return out;
  }
  bool onB(const Eigen::Vector3d& p) const { return (p - Eigen::Vector3d(0, p.y(), 0)).dot(dirB_) > 1.0; }

 private:
  // 120 degrees apart on a circle of radius 5 about the axis: without a roll from axis.unitOrthogonal(),
  // with one turned by it from the axis's tangent frame, as the tri-laser turns them (tri_laser.h).
  static std::array<Eigen::Vector3d, 3> beamOffsets(const Eigen::Vector3d& axis, double roll) {
    const TangentFrame f = tangentFrame(axis);
    const Eigen::Vector3d u = roll == 0.0 ? axis.unitOrthogonal() : f.x, v = axis.cross(u);
    std::array<Eigen::Vector3d, 3> o;
    for (int k = 0; k < 3; ++k) {
      const double t = roll + 2 * kPi * k / 3;
      o[k] = 5.0 * (std::cos(t) * u + std::sin(t) * v);
    }
    return o;
  }
  std::optional<double> cast(const Eigen::Vector3d& o, const Eigen::Vector3d& dir) const {
    std::optional<double> best;
    const auto plane = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& along, bool a) {
      const double den = dir.dot(n);
      if (std::abs(den) < 1e-12) return;
      const double s = -o.dot(n) / den;
      if (s <= 0) return;
      const Eigen::Vector3d p = o + s * dir;
      const double u = a ? -p.x() : p.dot(along);
      if (u < 0 || u > length_ || std::abs(p.y()) > h_) return;
      if (!best || s < *best) best = s;
    };
    plane(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), true);
    plane(normalB_, dirB_, false);
    return best;
  }
  double h_, length_;
  Eigen::Vector3d dirB_, normalB_;
};

CsfaOptions creaseOptions(bool retries) {
  CsfaOptions o;
  o.step = 3.0;
  o.memory = MemoryBackend::Proximity;
  o.exclusionRadius = kOnlineRadiusPerStep * o.step;
  o.workspace = Aabb{Eigen::Vector3d(-120, -80, -120), Eigen::Vector3d(120, 80, 120)};
  o.retry.enabled = retries;
  return o;
}

// The retry bound of planner/csfa.h: the ladders' retries at most K per primary probe with rungs 1..K,
// and every probe (primary, retry or fine step along a crease line) on a free cell; the fine steps'
// poses (q + d n) pairwise at least their ball radius s/2 apart.
void expectBounded(const ScanResult& r, const CreaseRetryOptions& o, const std::string& what,
                   double step = 3.0) {
  const std::size_t k = maxRetriesPerProbe(o);
  std::size_t ladder = 0;
  std::vector<Eigen::Vector3d> fine;
  for (const RetryRecord& retry : r.retries) {
    EXPECT_GE(retry.rung, 1) << what;
    if (retry.kind == RetryKind::Along) {
      const ProbeRecord probe = r.probe(retry.probe);
      fine.push_back(probe.target + step * (probe.pose.origin - probe.target).normalized());
      continue;
    }
    ++ladder;
    EXPECT_LE(retry.rung, static_cast<int>(k)) << what;
  }
  EXPECT_LE(ladder, k * r.primaryProbes) << what;
  EXPECT_EQ(r.probeCount(), r.primaryProbes + r.retries.size()) << what;
  EXPECT_LE(r.probeCount(), r.occupiedLeaves) << what << ": a probe without a free cell";
  const double ball = 0.5 * std::ldexp(step, -static_cast<int>(o.refine));
  std::size_t close = 0;
  for (std::size_t i = 0; i < fine.size(); ++i)
    for (std::size_t j = i + 1; j < fine.size(); ++j) close += (fine[i] - fine[j]).norm() < ball - 1e-9;
  EXPECT_EQ(close, 0u) << what << ": two fine steps in one pose ball";
}

class AnalyticCrease : public ::testing::TestWithParam<double> {};

TEST_P(AnalyticCrease, RetriesCrossTheCreaseAndCoverItsBand) {
  const double bend = GetParam();
  CreaseSensor without(bend, 40, 60), with(bend, 40, 60);
  const Hypothesis start{Eigen::Vector3d(-30, 0, 0), Eigen::Vector3d::UnitZ()};
  const ScanResult before = testing::scanOnce(without, start, creaseOptions(false));
  const ScanResult after = testing::scanOnce(with, start, creaseOptions(true));
  std::size_t onB = 0;
  for (const auto& p : after.points) onB += with.onB(p) ? 1 : 0;
  EXPECT_GT(onB, 100u) << "the fill goes on over the second face";
  EXPECT_TRUE(before.retries.empty());
  EXPECT_FALSE(after.retries.empty());
  // The band of 15 mm either side of the crease: more of it within d of a point than without
  // retries, and all of the second face from one aperture and a step past the crease on (8-15 mm),
  // which the fill covers as it covers a plane.
  const auto covered = [](const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
    for (const auto& p : pts)
      if ((p - q).norm() <= 3.0) return true;
    return false;
  };
  std::size_t coveredBefore = 0, coveredAfter = 0;
  for (const auto& q : with.samples(15, 1.0)) {
    coveredBefore += covered(before.points, q);
    coveredAfter += covered(after.points, q);
  }
  EXPECT_GE(coveredAfter, coveredBefore) << bend;
  if (std::abs(bend) > 90) {
    EXPECT_GT(coveredAfter, coveredBefore) << bend;
  }
  std::size_t far = 0, farCovered = 0;
  for (const auto& q : with.samples(15, 1.0)) {
    const double u = (q - Eigen::Vector3d(0, q.y(), 0)).norm();
    if (!with.onB(q) || u < 8.0) continue;
    ++far;
    farCovered += covered(after.points, q);
  }
  ASSERT_GT(far, 0u);
  EXPECT_GE(farCovered, 0.99 * far) << bend;
  expectBounded(after, creaseOptions(true).retry, "bend " + std::to_string(bend));
}

class AnalyticCreaseLine : public ::testing::TestWithParam<double> {};

// The fine steps along the crease line (refine N = 1): the samples within 1 mm of the crease line,
// which no reading of the fill and the ladders reaches on a right-angle crease, within d of a point,
// and walks along the line that read most of their steps.
TEST_P(AnalyticCreaseLine, FineStepsCoverTheCreaseBand) {
  const double bend = GetParam();
  CreaseSensor without(bend, 40, 60), with(bend, 40, 60);
  const Hypothesis start{Eigen::Vector3d(-30, 0, 0), Eigen::Vector3d::UnitZ()};
  CsfaOptions ladderOnly = creaseOptions(true);
  ladderOnly.retry.refine = 0;
  const ScanResult before = testing::scanOnce(without, start, ladderOnly);
  const ScanResult after = testing::scanOnce(with, start, creaseOptions(true));
  const auto covered = [](const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
    for (const auto& p : pts)
      if ((p - q).norm() <= 3.0) return true;
    return false;
  };
  std::size_t band = 0, coveredBefore = 0, coveredAfter = 0;
  for (const auto& q : with.samples(1.0, 0.25)) {
    ++band;
    coveredBefore += covered(before.points, q);
    coveredAfter += covered(after.points, q);
  }
  std::size_t fine = 0, fineWithData = 0;
  for (const RetryRecord& r : after.retries)
    if (r.kind == RetryKind::Along) {
      ++fine;
      fineWithData += after.probe(r.probe).outcome == ProbeOutcome::Surface;
    }
  EXPECT_EQ(std::count_if(before.retries.begin(), before.retries.end(),
                          [](const RetryRecord& r) { return r.kind == RetryKind::Along; }),
            0);
  EXPECT_GT(fine, 0u);
  EXPECT_GE(fineWithData, 0.8 * fine) << bend;
  EXPECT_GE(coveredAfter, 0.99 * band) << bend << ": " << coveredBefore << " without fine steps";
  EXPECT_GE(coveredAfter, coveredBefore) << bend;
  // At a right angle the fill and the ladders alone leave part of the band uncovered.
  if (std::abs(bend) == 90.0) {
    EXPECT_LT(coveredBefore, 0.99 * band) << bend;
  }
  expectBounded(after, creaseOptions(true).retry, "bend " + std::to_string(bend));
}

std::string bendName(const ::testing::TestParamInfo<double>& p) {
  return std::string(p.param > 0 ? "Convex" : "Concave") +
         std::to_string(static_cast<int>(std::abs(p.param)));
}
// Convex 30-150 and concave 30 degrees, and the right angles: there the shorter rung reads a point
// whose own step towards the crease falls in the failed step's ball, so the ladder must go on from
// that point (planner/csfa.h) or the fill never crosses.
INSTANTIATE_TEST_SUITE_P(Bends, AnalyticCrease, ::testing::Values(30.0, 150.0, -30.0), bendName);
INSTANTIATE_TEST_SUITE_P(RightAngles, AnalyticCrease, ::testing::Values(90.0, -90.0), bendName);
INSTANTIATE_TEST_SUITE_P(Bends, AnalyticCreaseLine, ::testing::Values(90.0, -90.0, 60.0, -60.0), bendName);
// Sharp convex ridges: no straddling pose reads within d of the line; the faces' edges are walked.
INSTANTIATE_TEST_SUITE_P(SharpRidges, AnalyticCreaseLine, ::testing::Values(120.0, 150.0), bendName);

TEST(CreaseRetry, LadderRungsAreTheDocumentedOnes) {
  CreaseRetryOptions o;
  o.enabled = true;
  o.halvings = 2;
  o.tiltDeg = 30;
  EXPECT_EQ(maxRetriesPerProbe(o), 2u + 2u + 7u);  // +-30 near; +30 -30 +60 -60 +90 -90 +120 aimed
  const Eigen::Vector3d p(1, 2, 3), n = Eigen::Vector3d::UnitZ(), t = Eigen::Vector3d::UnitX();
  for (int r = 1; r <= 2; ++r) {
    const auto rung = internal::ladderRung(o, 3.0, p, n, t, r);
    ASSERT_TRUE(rung);
    EXPECT_EQ(rung->kind, RetryKind::Shorter);
    EXPECT_NEAR((rung->point - p - std::ldexp(3.0, -r) * t).norm(), 0.0, 1e-12);
    EXPECT_EQ(rung->normal, n);
  }
  const double tilts[] = {30, -30, 30, -30, 60, -60, 90, -90, 120};
  for (int r = 3; r <= 11; ++r) {
    const auto rung = internal::ladderRung(o, 3.0, p, n, t, r);
    ASSERT_TRUE(rung);
    EXPECT_EQ(rung->kind, RetryKind::Tilted);
    const double phi = tilts[r - 3] * kPi / 180;
    EXPECT_NEAR((rung->normal - (std::cos(phi) * n + std::sin(phi) * t)).norm(), 0.0, 1e-12) << r;
    if (r >= 5) {
      // Aimed a + d/2 along the guessed face from the crease one aperture ahead: on that face.
      const Eigen::Vector3d crease = p + o.aperture * t;
      EXPECT_NEAR((rung->point - crease).dot(rung->normal), 0.0, 1e-9) << r;
      EXPECT_NEAR((rung->point - crease).norm(), o.aperture + 1.5, 1e-9) << r;
    }
  }
  EXPECT_FALSE(internal::ladderRung(o, 3.0, p, n, t, 12));
  o.enabled = false;
  EXPECT_EQ(maxRetriesPerProbe(o), 0u);
}

TEST(CreaseRetry, RejectsAbsurdOptions) {
  CsfaOptions o = creaseOptions(true);
  o.retry.halvings = 7;
  EXPECT_THROW(validate(o), ParameterError);
  o = creaseOptions(true);
  o.retry.tiltDeg = 90;
  EXPECT_THROW(validate(o), ParameterError);
  o.retry.tiltDeg = std::nan("");
  EXPECT_THROW(validate(o), ParameterError);
  o = creaseOptions(true);
  o.retry.aperture = 0;
  EXPECT_THROW(validate(o), ParameterError);
  o = creaseOptions(true);
  o.retry.halvings = 0;
  o.retry.tiltDeg = 0;
  EXPECT_THROW(validate(o), ParameterError);
  o = creaseOptions(true);
  o.retry.refine = 4;
  EXPECT_THROW(validate(o), ParameterError);
}

// The fine steps' first pose on a right-angle crease between z = 0 (normal +z, x <= 0) and x = 0
// (normal +x, z <= 0): on the bisector of the two normals, the line along y, the target moved by
// (a/2) tan(45 deg) = a/2 from the line into the part (convex) or out of it (concave); nothing for a
// turn under 20 degrees or a line far from the points.
TEST(CreaseRetry, CreaseLinePoseAimsAtTheLineAlongTheBisector) {
  const CreaseRetryOptions o;
  const Eigen::Vector3d nA = Eigen::Vector3d::UnitZ(), nB = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d bisector = (nA + nB).normalized(), onLine(0, 7, 0);
  Eigen::Vector3d along, line;
  // Convex: the second point lies below the first one's plane.
  auto pose = internal::creaseLinePose(o, 3.0, {-2, 7, 0}, nA, {0, 7.5, -3}, nB, along, line);
  ASSERT_TRUE(pose);
  EXPECT_NEAR(std::abs(along.y()), 1.0, 1e-12);
  EXPECT_NEAR((line - Eigen::Vector3d(0, line.y(), 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((pose->normal - bisector).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pose->point - (line - 0.5 * o.aperture * bisector)).norm(), 0.0, 1e-9);
  // Concave: the wall x = 0 rises from the floor, normal -x.
  pose = internal::creaseLinePose(o, 3.0, {-2, 7, 0}, nA, {0, 7, 3}, -nB, along, line);
  ASSERT_TRUE(pose);
  const Eigen::Vector3d inward = (nA - nB).normalized();
  EXPECT_NEAR((pose->point - (line + 0.5 * o.aperture * inward)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((line - onLine).norm(), 0.0, 1e-9);
  // A gentle turn is no crease; a line far from both points is no crease between them.
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(10 * kPi / 180, Eigen::Vector3d::UnitY()) * nA;
  EXPECT_FALSE(internal::creaseLinePose(o, 3.0, {-2, 7, 0}, nA, {0, 7, -0.3}, tilted, along, line));
  EXPECT_FALSE(internal::creaseLinePose(o, 3.0, {-40, 7, 0}, nA, {0, 7, -40}, nB, along, line));
}

// A face-edge walk's first pose (sharp convex creases): square on to its face, a/2 + margin from the
// line along `side`, and the beam triangle turned so that beams 1 and 2 lie `margin` from the line,
// side by side along it (a sqrt(3) apart), and beam 0 across, a/2 + margin + a from it.
TEST(CreaseRetry, FaceEdgePoseTurnsTwoBeamsAlongTheLine) {
  const CreaseRetryOptions o;
  const double a = o.aperture, margin = 0.25;
  const Eigen::Vector3d onLine(3, 7, -2);
  for (const double tiltDeg : {0.0, 35.0, 75.0, 140.0}) {
    const Eigen::AngleAxisd turn(tiltDeg * kPi / 180, Eigen::Vector3d::UnitY());
    const Eigen::Vector3d n = turn * Eigen::Vector3d::UnitZ(), side = turn * -Eigen::Vector3d::UnitX();
    const Hypothesis h = internal::faceEdgePose(o, onLine, n, side, margin);
    EXPECT_NEAR((h.point - (onLine + (0.5 * a + margin) * side)).norm(), 0.0, 1e-12) << tiltDeg;
    EXPECT_NEAR((h.normal - n).norm(), 0.0, 1e-12) << tiltDeg;
    const SensorPose pose = poseFor(h, 30.0);
    EXPECT_EQ(pose.roll, h.roll);
    const auto offsets = beamOffsets(pose.axis, a, pose.roll);
    std::array<double, 3> across{}, along{};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d foot = pose.origin + offsets[k] + 30.0 * pose.axis - onLine;
      EXPECT_NEAR(foot.dot(n), 0.0, 1e-9) << tiltDeg;  // on the face's plane
      across[k] = foot.dot(side);
      along[k] = foot.y();
    }
    EXPECT_NEAR(across[0], 1.5 * a + margin, 1e-9) << tiltDeg;
    EXPECT_NEAR(across[1], margin, 1e-9) << tiltDeg;
    EXPECT_NEAR(across[2], margin, 1e-9) << tiltDeg;
    EXPECT_NEAR(std::abs(along[1] - along[2]), a * std::sqrt(3.0), 1e-9) << tiltDeg;
  }
}

// A crossing read before its faces have their votes: the fill reads face A (z = 0, normal +z), then
// crosses onto face B (x = 0, normal +x) when B has no votes yet and goes on there far from the
// crossing. The walk along the crease line starts when B's bin reaches its votes, not before.
TEST(CreaseRetry, CrossingWaitsForItsFacesVotes) {
  CreaseRetryOptions o;
  o.enabled = true;
  internal::CreaseRetries retries(o, 3.0,
                                  Aabb{Eigen::Vector3d(-100, -100, -100), Eigen::Vector3d(100, 100, 100)});
  std::vector<Eigen::Vector3d> points, normals;
  const auto read = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n, std::int64_t parent) {
    points.push_back(p);
    normals.push_back(n);
    retries.read(Hypothesis{p, n, parent}, std::nullopt, points, normals);
  };
  read({-30, 0, 0}, Eigen::Vector3d::UnitZ(), -1);
  for (int k = 1; k < 12; ++k) read({-30 + 2.5 * k, 0, 0}, Eigen::Vector3d::UnitZ(), k - 1);  // to x = -2.5
  // Onto face B from the last reading of A, then down B in a chain.
  read({0, 0, -3}, Eigen::Vector3d::UnitX(), 11);
  for (int k = 1; k < 9; ++k) read({0, 0, -3.0 - 3 * k}, Eigen::Vector3d::UnitX(), 11 + k);
  EXPECT_TRUE(retries.empty()) << "B has nine votes: no face yet";
  read({0, 3, -30}, Eigen::Vector3d::UnitX(), 19);  // B's tenth, far from A
  ASSERT_FALSE(retries.empty());
  const Hypothesis start = retries.pop();
  // The straddling walk's first pose of a right-angle convex crease on the y axis.
  EXPECT_NEAR(start.normal.dot((Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitZ()).normalized()), 1.0,
              1e-9);
  EXPECT_NEAR(std::hypot(start.point.x(), start.point.z()), 0.5 * o.aperture, 1e-9);
}

SimulatedScan scanPiece(const std::string& piece, bool online, ProbeOrder order = ProbeOrder::Lifo,
                        std::optional<MemoryBackend> memory = {}) {
  SimulatedScanOptions o;
  o.step = 3.0;
  if (online) {
    o.online = true;
    o.creaseRetry = "auto";
  } else {
    o.kappa = meshes::pieceInfo(piece).kappaMax;  // Eq. (3), the faces' curvature
    o.memory = memory;
    o.creaseRetry = "on";
  }
  o.order = order;
  return simulateScan(meshes::makePiece(piece), o);
}

struct BoundCase {
  std::string piece;
  ProbeOrder order;
  bool online;
  std::optional<MemoryBackend> memory;
};

class RetryBound : public ::testing::TestWithParam<BoundCase> {};

TEST_P(RetryBound, ProbesStayWithinTheDocumentedBound) {
  const BoundCase c = GetParam();
  const SimulatedScan s = scanPiece(c.piece, c.online, c.order, c.memory);
  EXPECT_FALSE(s.scan.budgetExhausted);
  EXPECT_FALSE(s.scan.retries.empty());
  CreaseRetryOptions o;
  o.enabled = true;
  expectBounded(s.scan, o, c.piece + " " + toString(c.order));
}

INSTANTIATE_TEST_SUITE_P(
    Pieces, RetryBound,
    ::testing::Values(BoundCase{"l_bracket", ProbeOrder::Lifo, true, {}},
                      BoundCase{"l_bracket", ProbeOrder::Scanline, true, {}},
                      BoundCase{"creases", ProbeOrder::Shortest, true, {}},
                      BoundCase{"filleted_box", ProbeOrder::Scanline, true, {}},
                      BoundCase{"l_bracket", ProbeOrder::Shortest, false, MemoryBackend::Hash},
                      BoundCase{"stiffened_panel", ProbeOrder::Lifo, false, MemoryBackend::Octree}),
    [](const auto& p) {
      return p.param.piece + "_" + toString(p.param.order) + (p.param.online ? "_online" : "_leaf");
    });

class NewPieceOnline : public ::testing::TestWithParam<std::string> {};

// The targets for parts with creases and fillets, with no curvature input.
TEST_P(NewPieceOnline, CoversAtLowOverSampling) {
  const SimulatedScan s = scanPiece(GetParam(), true);
  EXPECT_GE(s.coverage.coverage, 0.99) << GetParam();
  EXPECT_LE(s.coverage.overSampling, 1.5) << GetParam();
}

// `creases` holds the sharp convex ridges (120 and 150 degrees) that only the face-edge walks, with
// the beam triangle turned, read within d of.
INSTANTIATE_TEST_SUITE_P(CreasedPieces, NewPieceOnline,
                         ::testing::Values("l_bracket", "filleted_box", "stiffened_panel", "creases"));

TEST(CreaseRetry, SmoothPieceKeepsItsFigures) {
  // No regression where there is no crease: the online mode's targets on a smooth piece with rims
  // (every rim probe starts a ladder) and on a closed one.
  for (const std::string piece : {"flat_plate", "sphere"}) {
    const SimulatedScan s = scanPiece(piece, true);
    EXPECT_GE(s.coverage.coverage, 0.999) << piece;
    EXPECT_LE(s.coverage.overSampling, 1.2) << piece;
  }
}

}  // namespace
}  // namespace csfa
