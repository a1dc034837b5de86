#include "csfa/robot/ur10e.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "csfa/error.h"
#include "csfa/geometry/tangent_frame.h"

namespace csfa {

namespace {

constexpr double kPi = std::numbers::pi;

const DhTable& table() {
  static const DhTable t{{180.7, 0.0, 0.0, 174.15, 119.85, 116.55},
                         {0.0, -612.7, -571.55, 0.0, 0.0, 0.0},
                         {kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0}};
  return t;
}

// T_{i-1,i} = Rz(q) Tz(d_i) Tx(a_i) Rx(alpha_i), i zero-based.
Eigen::Isometry3d dh(double q, int i) {
  const DhTable& t = table();
  const double cq = std::cos(q), sq = std::sin(q), ca = std::cos(t.alpha[i]), sa = std::sin(t.alpha[i]);
  Eigen::Matrix4d m;
  m << cq, -sq * ca, sq * sa, t.a[i] * cq,  //
      sq, cq * ca, -cq * sa, t.a[i] * sq,   //
      0.0, sa, ca, t.d[i],                  //
      0.0, 0.0, 0.0, 1.0;
  return Eigen::Isometry3d(m);
}

// acos/asin argument near +-1: clamp within tol, report out of range beyond it.
bool clampUnit(double& x, double tol) {
  if (std::abs(x) > 1.0 + tol || !std::isfinite(x)) return false;
  x = std::clamp(x, -1.0, 1.0);
  return true;
}

bool sameConfiguration(const JointVector& a, const JointVector& b) {
  for (int j = 0; j < 6; ++j)
    if (std::abs(wrapAngle(a[j] - b[j])) > 1e-9) return false;
  return true;
}

bool finitePose(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

}  // namespace

double wrapAngle(double angle) {
  double r = std::remainder(angle, 2.0 * kPi);  // [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

DhTable ur10eDh() { return table(); }

std::array<Eigen::Isometry3d, 7> ur10eFrames(const JointVector& q) {
  std::array<Eigen::Isometry3d, 7> f;
  f[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) f[i + 1] = f[i] * dh(q[i], i);
  return f;
}

Eigen::Isometry3d ur10eForward(const JointVector& q) { return ur10eFrames(q)[6]; }

std::vector<IkSolution> ur10eInverse(const Eigen::Isometry3d& T, const IkOptions& o) {
  std::vector<IkSolution> out;
  if (!finitePose(T)) return out;
  const DhTable& t = table();
  const double d4 = t.d[3], d6 = t.d[5], a2 = t.a[1], a3 = t.a[2];
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d p06 = T.translation();
  const Eigen::Vector3d p05 = p06 - d6 * R.col(2);  // wrist centre

  // q1: the wrist centre lies on the plane z1 . p = d4, z1 = (s1, -c1, 0)  =>  r sin(q1 - phi) = d4.
  const double r = std::hypot(p05.x(), p05.y());
  if (!(r > 0.0)) return out;
  double s = d4 / r;
  if (!clampUnit(s, o.branchTol)) return out;  // inside the cylinder r < d4 about the base axis
  const double phi = std::atan2(p05.y(), p05.x());
  const double shoulderAngles[2] = {phi + std::asin(s), phi + kPi - std::asin(s)};

  for (int sh = 0; sh < 2; ++sh) {
    const double q1 = shoulderAngles[sh];
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const Eigen::Isometry3d T01inv = dh(q1, 0).inverse();
    // Joint 2 axis z1 seen in the flange frame is n = (s5 c6, -s5 s6, c5). (With q1 solved the position
    // condition z1 . p06 = d4 + d6 c5 holds identically, so q5 always exists; reading |s5| off n rather
    // than taking acos(c5) keeps q5 well conditioned near the wrist singularity.)
    const Eigen::Vector3d n = R.transpose() * Eigen::Vector3d(s1, -c1, 0.0);
    const double s5abs = std::hypot(n.x(), n.y());
    const bool singular = s5abs < o.singularTol;
    for (int wr = 0; wr < (singular ? 1 : 2); ++wr) {  // the two wrist branches coincide when singular
      const double sign = wr == 0 ? 1.0 : -1.0;
      const double q5 = std::atan2(sign * s5abs, n.z());
      const double q6 = singular ? o.referenceQ6 : std::atan2(-sign * n.y(), sign * n.x());
      // Frame 4 in frame 1: Rz(q2 + q3 + q4) Rx(pi/2), origin (a2 c2 + a3 c23, a2 s2 + a3 s23, d4).
      const Eigen::Isometry3d T14 = T01inv * T * (dh(q5, 4) * dh(q6, 5)).inverse();
      const double px = T14.translation().x(), py = T14.translation().y();
      double c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
      if (!clampUnit(c3, o.branchTol)) continue;
      const double q234 = std::atan2(T14.linear()(1, 0), T14.linear()(0, 0));
      for (int el = 0; el < 2; ++el) {
        const double q3 = (el == 0 ? 1.0 : -1.0) * std::acos(c3);
        const double q2 = std::atan2(py, px) - std::atan2(a3 * std::sin(q3), a2 + a3 * std::cos(q3));
        const double q4 = q234 - q2 - q3;
        IkSolution sol;
        sol.q << q1, q2, q3, q4, q5, q6;
        for (int j = 0; j < 6; ++j) sol.q[j] = wrapAngle(sol.q[j]);
        sol.wristSingular = singular;
        sol.shoulder = sh == 0 ? 1 : -1;
        sol.wrist = wr == 0 ? 1 : -1;
        sol.elbow = el == 0 ? 1 : -1;
        const bool duplicate = std::any_of(out.begin(), out.end(), [&](const IkSolution& other) {
          return sameConfiguration(other.q, sol.q);
        });
        if (!duplicate) out.push_back(sol);
      }
    }
  }
  return out;
}

Eigen::Isometry3d defaultToolTransform() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0.0, 0.0, 100.0);
  return t;
}

void validate(const Ur10eOptions& o) {
  if (!finitePose(o.base)) throw ParameterError("--base: the robot base pose is not finite");
  if (!finitePose(o.tool)) throw ParameterError("--tool-offset: the tool transform is not finite");
  for (const Eigen::Isometry3d* t : {&o.base, &o.tool}) {
    const Eigen::Matrix3d r = t->linear();
    if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || r.determinant() < 0.0)
      throw ParameterError(std::string(t == &o.base ? "--base" : "tool transform") +
                           ": rotation is not a rotation");
  }
  for (int j = 0; j < 6; ++j)
    if (!std::isfinite(o.lower[j]) || !std::isfinite(o.upper[j]) || !(o.lower[j] < o.upper[j]))
      throw ParameterError("joint limits: joint " + std::to_string(j + 1) + " needs finite lower < upper");
  if (o.rollSamples < 1) throw ParameterError("rollSamples must be >= 1");
}

Ur10e::Ur10e(const Ur10eOptions& options) : options_(options) {
  validate(options_);
  baseInverse_ = options_.base.inverse();
  toolInverse_ = options_.tool.inverse();
  const Eigen::Vector3d z = options_.tool.linear().col(2);
  axial_ =
      (z - Eigen::Vector3d::UnitZ()).norm() < 1e-12 && options_.tool.translation().head<2>().norm() < 1e-9;
}

Eigen::Isometry3d Ur10e::toolPose(const JointVector& q) const {
  return options_.base * ur10eForward(q) * options_.tool;
}

std::vector<JointVector> Ur10e::solve(const Eigen::Isometry3d& toolInWorld,
                                      const JointVector& reference) const {
  std::vector<JointVector> out;
  if (!finitePose(toolInWorld)) return out;
  const Eigen::Isometry3d flange = baseInverse_ * toolInWorld * toolInverse_;
  IkOptions ik;
  ik.referenceQ6 = wrapAngle(reference[5]);
  for (const IkSolution& s : ur10eInverse(flange, ik)) {
    JointVector q;
    bool fits = true;
    for (int j = 0; j < 6 && fits; ++j) {
      // The representative q + 2 pi k nearest the reference within [lower, upper]: |q + 2 pi k - ref| is
      // convex in k, so the clamped unconstrained optimum is the constrained one.
      const double turn = 2.0 * kPi;
      const double kmin = std::ceil((options_.lower[j] - s.q[j]) / turn - 1e-12);
      const double kmax = std::floor((options_.upper[j] - s.q[j]) / turn + 1e-12);
      if (kmin > kmax) {
        fits = false;
        break;
      }
      const double k = std::clamp(std::round((reference[j] - s.q[j]) / turn), kmin, kmax);
      q[j] = std::clamp(s.q[j] + k * turn, options_.lower[j], options_.upper[j]);
    }
    if (fits) out.push_back(q);
  }
  return out;
}

std::vector<JointVector> Ur10e::solveAxis(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis,
                                          const JointVector& reference) const {
  if (axial_) {
    // The roll about the tool axis is a rotation about the flange z axis = joint 6 axis: it adds to q6
    // and leaves q1..q5 unchanged, so q6 is set to the reference q6 (zero motion in joint 6).
    std::vector<JointVector> out = solve(toolFrame(origin, axis), reference);
    const double q6 = std::clamp(reference[5], options_.lower[5], options_.upper[5]);
    for (JointVector& q : out) q[5] = q6;
    return out;
  }
  std::vector<JointVector> out;
  const auto n = static_cast<double>(options_.rollSamples);
  for (std::size_t k = 0; k < options_.rollSamples; ++k) {
    const std::vector<JointVector> s =
        solve(toolFrame(origin, axis, 2.0 * kPi * static_cast<double>(k) / n), reference);
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

Eigen::Isometry3d toolFrame(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis, double roll) {
  const Eigen::Vector3d z = axis.normalized();
  const TangentFrame f = tangentFrame(z);
  Eigen::Matrix3d r;
  r.col(0) = f.x;
  r.col(1) = z.cross(f.x);
  r.col(2) = z;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = origin;
  return t;
}

}  // namespace csfa
