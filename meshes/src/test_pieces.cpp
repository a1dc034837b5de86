// Generators of the paper's test pieces (Poole et al. 2021, Figures 4-13).
//
// Every piece is built from three pieces of machinery:
// - a structured lattice over a 2D parameter domain (optionally periodic in either direction), mapped to
//   3D by the piece's parametrisation;
// - for circular holes, a "hole block": a rectangle of lattice cells is replaced by rings blending the
//   rectangle's lattice nodes into a finely sampled hole border, so hole borders are round without a
//   general-purpose triangulator;
// - for spheres, a subdivided icosahedron (closed) or latitude rings with a varying vertex count (bowl).
// Quads are split along their shorter 3D diagonal. Sampling is chosen so that the chord sag of every
// edge is well under 0.02 mm, which is negligible for a 3 mm step and a 5 mm beam radius.
#include "csfa/meshes/test_pieces.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "csfa/error.h"

namespace csfa::meshes {
namespace {

constexpr double kPi = std::numbers::pi;

using Index = std::uint32_t;

// Accumulates vertices and faces; every face can be oriented so that its normal agrees with a reference
// direction, which is how the generators guarantee "normal towards the scanned side".
struct MeshBuilder {
  TriangleMesh mesh;

  Index addVertex(const Eigen::Vector3d& p) {
    mesh.vertices.push_back(p);
    return static_cast<Index>(mesh.vertices.size() - 1);
  }
  void addFace(Index a, Index b, Index c, bool flip) {
    if (flip)
      mesh.faces.push_back({a, c, b});
    else
      mesh.faces.push_back({a, b, c});
  }
  // Face whose right-hand normal has a positive component along `towards`.
  void addFaceTowards(Index a, Index b, Index c, const Eigen::Vector3d& towards) {
    const auto& v = mesh.vertices;
    const Eigen::Vector3d n = (v[b] - v[a]).cross(v[c] - v[a]);
    addFace(a, b, c, n.dot(towards) < 0);
  }
  // Quad a-b-c-d, counter-clockwise in the parameter domain, split along its shorter 3D diagonal.
  void addQuad(Index a, Index b, Index c, Index d, bool flip) {
    const auto& v = mesh.vertices;
    if ((v[a] - v[c]).squaredNorm() <= (v[b] - v[d]).squaredNorm()) {
      addFace(a, b, c, flip);
      addFace(a, c, d, flip);
    } else {
      addFace(a, b, d, flip);
      addFace(b, c, d, flip);
    }
  }
  // Drops vertices no face uses (lattice nodes inside hole blocks or cut-outs) and renumbers.
  TriangleMesh finish() && {
    std::vector<Index> remap(mesh.vertices.size(), UINT32_MAX);
    for (const auto& f : mesh.faces)
      for (Index i : f) remap[i] = 0;
    TriangleMesh out;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      if (remap[i] == 0) {
        remap[i] = static_cast<Index>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[i]);
      }
    out.faces.reserve(mesh.faces.size());
    for (const auto& f : mesh.faces) out.faces.push_back({remap[f[0]], remap[f[1]], remap[f[2]]});
    return out;
  }
};

// (nu x nv) cells over parameter indices i in [0, nu], j in [0, nv]; a periodic direction identifies
// index n with index 0, so the seam is welded by construction.
struct Lattice {
  int nu = 1;
  int nv = 1;
  bool wrapU = false;
  bool wrapV = false;
  Index first = 0;  // builder index of node (0, 0)

  int columns() const { return wrapU ? nu : nu + 1; }
  int rows() const { return wrapV ? nv : nv + 1; }
  Index id(int i, int j) const {
    if (wrapU) i = ((i % nu) + nu) % nu;
    if (wrapV) j = ((j % nv) + nv) % nv;
    return first + static_cast<Index>(j * columns() + i);
  }
};

using NodeMap = std::function<Eigen::Vector3d(int i, int j)>;
using CellFilter = std::function<bool(int i, int j)>;

// Adds the lattice's nodes and the faces of every cell `keep` accepts (all when empty). `flip` reverses
// the faces when the parametrisation's du x dv points away from the scanned side.
Lattice addLattice(MeshBuilder& b, int nu, int nv, bool wrapU, bool wrapV, const NodeMap& node, bool flip,
                   const CellFilter& keep = {}) {
  Lattice lat{nu, nv, wrapU, wrapV, static_cast<Index>(b.mesh.vertices.size())};
  for (int j = 0; j < lat.rows(); ++j)
    for (int i = 0; i < lat.columns(); ++i) b.addVertex(node(i, j));
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      if (!keep || keep(i, j))
        b.addQuad(lat.id(i, j), lat.id(i + 1, j), lat.id(i + 1, j + 1), lat.id(i, j + 1), flip);
  return lat;
}

// A hole block: the lattice cells in [ic-ku, ic+ku] x [jc-kv, jc+kv] are left out of the lattice and
// filled with `layers` rings from the hole border (layer 0) to the block's lattice nodes (last layer).
// `border(t)` gives the border point of parameter angle t in domain coordinates (mm), `domainNode(i, j)`
// a lattice node's domain coordinates, `toSurface` maps domain coordinates to 3D.
struct HoleBlock {
  int ic = 0, jc = 0, ku = 1, kv = 1;
  bool containsCell(int i, int j) const { return i >= ic - ku && i < ic + ku && j >= jc - kv && j < jc + kv; }
};

void addHoleBlock(MeshBuilder& b, const Lattice& lat, const HoleBlock& block, int layers,
                  const std::function<Eigen::Vector2d(int, int)>& domainNode,
                  const std::function<Eigen::Vector2d(double)>& border,
                  const std::function<Eigen::Vector3d(const Eigen::Vector2d&)>& toSurface, bool flip) {
  // The block's lattice nodes, counter-clockwise in the domain.
  std::vector<std::array<int, 2>> ring;
  for (int i = block.ic - block.ku; i < block.ic + block.ku; ++i) ring.push_back({i, block.jc - block.kv});
  for (int j = block.jc - block.kv; j < block.jc + block.kv; ++j) ring.push_back({block.ic + block.ku, j});
  for (int i = block.ic + block.ku; i > block.ic - block.ku; --i) ring.push_back({i, block.jc + block.kv});
  for (int j = block.jc + block.kv; j > block.jc - block.kv; --j) ring.push_back({block.ic - block.ku, j});
  const std::size_t n = ring.size();
  const Eigen::Vector2d centre = domainNode(block.ic, block.jc);

  // ids[k][m]: vertex of layer k on the ray through ring node m.
  std::vector<std::vector<Index>> ids(layers + 1, std::vector<Index>(n));
  for (std::size_t m = 0; m < n; ++m) {
    const Eigen::Vector2d outer = domainNode(ring[m][0], ring[m][1]);
    const Eigen::Vector2d rel = outer - centre;
    const Eigen::Vector2d inner = border(std::atan2(rel.y(), rel.x()));
    for (int k = 0; k < layers; ++k) {
      const double s = static_cast<double>(k) / layers;
      ids[k][m] = b.addVertex(toSurface(inner + s * (outer - inner)));
    }
    ids[layers][m] = lat.id(ring[m][0], ring[m][1]);
  }
  // Layer k+1 lies outside layer k and m runs counter-clockwise, so (k,m), (k+1,m), (k+1,m+1), (k,m+1)
  // is counter-clockwise in the domain.
  for (int k = 0; k < layers; ++k)
    for (std::size_t m = 0; m < n; ++m) {
      const std::size_t m1 = (m + 1) % n;
      b.addQuad(ids[k][m], ids[k + 1][m], ids[k + 1][m1], ids[k][m1], flip);
    }
}

int cellsFor(double length, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
}

void requirePositive(double value, const char* name) {
  if (!(value > 0) || !std::isfinite(value))
    throw ParameterError(std::string(name) + " must be a finite number > 0 (got " + std::to_string(value) +
                         ")");
}

// --- aerofoil profile (NACA 4-digit symmetric thickness distribution, x and result in mm) ---------------

struct Profile {
  double chord, t;
  // z(x), dz/dx, d2z/dx2 of the upper surface.
  double z(double x) const {
    const double u = x / chord;
    return 5 * t * chord *
           (0.2969 * std::sqrt(u) - 0.1260 * u - 0.3516 * u * u + 0.2843 * u * u * u -
            0.1015 * u * u * u * u);
  }
  double dz(double x) const {
    const double u = x / chord;
    return 5 * t * (0.14845 / std::sqrt(u) - 0.1260 - 0.7032 * u + 0.8529 * u * u - 0.4060 * u * u * u);
  }
  double ddz(double x) const {
    const double u = x / chord;
    return 5 * t * (-0.074225 / (u * std::sqrt(u)) - 0.7032 + 1.7058 * u - 1.2180 * u * u) / chord;
  }
};

void checkAerofoil(const AerofoilOptions& o) {
  requirePositive(o.chord, "aerofoil chord");
  requirePositive(o.span, "aerofoil span");
  requirePositive(o.spacing, "aerofoil spacing");
  if (!(o.thickness > 0 && o.thickness <= 0.4))
    throw ParameterError("aerofoil thickness must be in (0, 0.4] (got " + std::to_string(o.thickness) + ")");
  if (!(o.fromChord > 0 && o.fromChord < o.toChord && o.toChord < 1))
    throw ParameterError("aerofoil chord range must satisfy 0 < fromChord < toChord < 1");
  if (!(o.bendRadius >= 0) || !std::isfinite(o.bendRadius))
    throw ParameterError("aerofoil bendRadius must be 0 (straight) or > 0");
  if (o.bendRadius > 0 && o.span / o.bendRadius > kPi)
    throw ParameterError("aerofoil span must not exceed pi * bendRadius");
}

// Chordwise stations at (nearly) uniform arc length along the profile, mm.
std::vector<double> profileStations(const Profile& p, double x0, double x1, double spacing) {
  constexpr int kDense = 20000;
  std::vector<double> xs(kDense + 1), arc(kDense + 1, 0.0);
  for (int k = 0; k <= kDense; ++k) xs[k] = x0 + (x1 - x0) * k / kDense;
  for (int k = 1; k <= kDense; ++k)
    arc[k] = arc[k - 1] + std::hypot(xs[k] - xs[k - 1], p.z(xs[k]) - p.z(xs[k - 1]));
  const int n = cellsFor(arc.back(), spacing);
  std::vector<double> stations(n + 1);
  std::size_t k = 1;
  for (int s = 0; s <= n; ++s) {
    const double target = arc.back() * s / n;
    while (k < static_cast<std::size_t>(kDense) && arc[k] < target) ++k;
    const double f = (target - arc[k - 1]) / (arc[k] - arc[k - 1]);
    stations[s] = xs[k - 1] + f * (xs[k] - xs[k - 1]);
  }
  stations.front() = x0;
  stations.back() = x1;
  return stations;
}

// --- sphere helpers ------------------------------------------------------------------------------------

TriangleMesh icosphere(double radius, int levels) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::array<Index, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p = p.normalized() * radius;
  for (int level = 0; level < levels; ++level) {
    std::unordered_map<std::uint64_t, Index> midpoint;
    auto mid = [&](Index a, Index b) {
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto [it, inserted] = midpoint.try_emplace(key, static_cast<Index>(v.size()));
      if (inserted) v.push_back((v[a] + v[b]).normalized() * radius);
      return it->second;
    };
    std::vector<std::array<Index, 3>> next;
    next.reserve(f.size() * 4);
    for (const auto& t : f) {
      const Index ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  return {std::move(v), std::move(f)};
}

}  // namespace

// --- plates --------------------------------------------------------------------------------------------

TriangleMesh flatPlate(double width, double height, double spacing) {
  requirePositive(width, "flat plate width");
  requirePositive(height, "flat plate height");
  requirePositive(spacing, "flat plate spacing");
  const int nx = cellsFor(width, spacing), ny = cellsFor(height, spacing);
  MeshBuilder b;
  addLattice(
      b, nx, ny, false, false,
      [&](int i, int j) {
        return Eigen::Vector3d(-width / 2 + width * i / nx, -height / 2 + height * j / ny, 0);
      },
      false);
  return std::move(b).finish();
}

TriangleMesh plateWithVoids() { return plateWithVoids(PlateWithVoidsOptions{}); }

TriangleMesh plateWithVoids(const PlateWithVoidsOptions& o) {
  requirePositive(o.width, "plate width");
  requirePositive(o.height, "plate height");
  requirePositive(o.spacing, "plate spacing");
  const double h = o.spacing;
  const int nx = static_cast<int>(std::lround(o.width / h)), ny = static_cast<int>(std::lround(o.height / h));
  if (std::abs(nx * h - o.width) > 1e-9 * o.width || std::abs(ny * h - o.height) > 1e-9 * o.height)
    throw ParameterError("plate spacing must divide the plate's width and height");
  auto domainNode = [&](int i, int j) {
    return Eigen::Vector2d(-o.width / 2 + i * h, -o.height / 2 + j * h);
  };

  // One block per void: centred on the lattice node nearest the void's centre, reaching at least
  // max(6 mm, 0.4 r) and two cells beyond the border.
  std::vector<HoleBlock> blocks;
  for (const auto& v : o.voids) {
    requirePositive(v.radius, "void radius");
    HoleBlock blk;
    blk.ic = static_cast<int>(std::lround((v.centreX + o.width / 2) / h));
    blk.jc = static_cast<int>(std::lround((v.centreY + o.height / 2) / h));
    const double offset = (domainNode(blk.ic, blk.jc) - Eigen::Vector2d(v.centreX, v.centreY)).norm();
    blk.ku = blk.kv =
        static_cast<int>(std::ceil((v.radius + offset + std::max(6.0, 0.4 * v.radius)) / h)) + 1;
    if (blk.ic - blk.ku < 1 || blk.ic + blk.ku > nx - 1 || blk.jc - blk.kv < 1 || blk.jc + blk.kv > ny - 1) {
      std::ostringstream msg;
      msg << "void at (" << v.centreX << ", " << v.centreY << ") radius " << v.radius
          << " mm is too close to the plate's rim";
      throw ParameterError(msg.str());
    }
    for (const auto& other : blocks)
      if (std::abs(other.ic - blk.ic) <= other.ku + blk.ku &&
          std::abs(other.jc - blk.jc) <= other.kv + blk.kv) {
        std::ostringstream msg;
        msg << "void at (" << v.centreX << ", " << v.centreY << ") radius " << v.radius
            << " mm is too close to another void";
        throw ParameterError(msg.str());
      }
    blocks.push_back(blk);
  }

  MeshBuilder b;
  const Lattice lat = addLattice(
      b, nx, ny, false, false,
      [&](int i, int j) { return Eigen::Vector3d(domainNode(i, j).x(), domainNode(i, j).y(), 0); }, false,
      [&](int i, int j) {
        return std::none_of(blocks.begin(), blocks.end(),
                            [&](const HoleBlock& k) { return k.containsCell(i, j); });
      });
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const CircularVoid v = o.voids[k];
    const Eigen::Vector2d c(v.centreX, v.centreY);
    const double reach = blocks[k].ku * h - v.radius;  // smallest distance from border to block edge
    const int layers = std::max(2, static_cast<int>(std::lround(reach / h)));
    addHoleBlock(
        b, lat, blocks[k], layers, domainNode,
        [&](double t) { return Eigen::Vector2d(c + v.radius * Eigen::Vector2d(std::cos(t), std::sin(t))); },
        [](const Eigen::Vector2d& p) { return Eigen::Vector3d(p.x(), p.y(), 0); }, false);
  }
  return std::move(b).finish();
}

// U shape: 300 x 300 mm plate with a 100 mm wide, 180 mm deep notch from the edge y = +150, so the tips
// of the two arms see each other only across the notch (no straight path along the surface).
TriangleMesh plateWithCutout() {
  constexpr double kSide = 300, kNotchWidth = 100, kNotchDepth = 180, kSpacing = 2;
  const int n = cellsFor(kSide, kSpacing);
  auto coord = [&](int i) { return -kSide / 2 + kSide * i / n; };
  MeshBuilder b;
  addLattice(
      b, n, n, false, false, [&](int i, int j) { return Eigen::Vector3d(coord(i), coord(j), 0); }, false,
      [&](int i, int j) {
        const double cx = 0.5 * (coord(i) + coord(i + 1)), cy = 0.5 * (coord(j) + coord(j + 1));
        return !(std::abs(cx) < kNotchWidth / 2 && cy > kSide / 2 - kNotchDepth);
      });
  return std::move(b).finish();
}

// --- aerofoils -----------------------------------------------------------------------------------------

AerofoilOptions aerofoilSegmentOptions() { return {}; }

AerofoilOptions doublyCurvedAerofoilOptions() {
  AerofoilOptions o;
  o.chord = 300;
  o.span = 300;
  o.bendRadius = 300;
  return o;
}

double nacaHalfThickness(const AerofoilOptions& options, double x) {
  return Profile{options.chord, options.thickness}.z(x);
}

TriangleMesh aerofoilSegment() { return aerofoilSegment(aerofoilSegmentOptions()); }
TriangleMesh doublyCurvedAerofoil() { return aerofoilSegment(doublyCurvedAerofoilOptions()); }

TriangleMesh aerofoilSegment(const AerofoilOptions& o) {
  checkAerofoil(o);
  const Profile p{o.chord, o.thickness};
  const std::vector<double> xs = profileStations(p, o.fromChord * o.chord, o.toChord * o.chord, o.spacing);
  const int nu = static_cast<int>(xs.size()) - 1;
  const int nv = cellsFor(o.span, o.spacing);
  MeshBuilder b;
  // u runs along +x, v along +y; d/du x d/dv = (-z', 0, 1) points up (for the bent piece too), so no flip.
  addLattice(
      b, nu, nv, false, false,
      [&](int i, int j) {
        const double x = xs[i], z = p.z(x);
        const double s = -o.span / 2 + o.span * j / nv;  // spanwise arc length on z = 0
        if (o.bendRadius <= 0) return Eigen::Vector3d(x, s, z);
        const double psi = s / o.bendRadius, rho = o.bendRadius + z;
        return Eigen::Vector3d(x, rho * std::sin(psi), rho * std::cos(psi) - o.bendRadius);
      },
      false);
  return std::move(b).finish();
}

double aerofoilKappaMax(const AerofoilOptions& o) {
  checkAerofoil(o);
  const Profile p{o.chord, o.thickness};
  constexpr int kSamples = 20000;
  double kappa = 0;
  for (int k = 0; k <= kSamples; ++k) {
    const double x = o.chord * (o.fromChord + (o.toChord - o.fromChord) * k / kSamples);
    const double slope = std::sqrt(1 + p.dz(x) * p.dz(x));
    // Meridian (chordwise) curvature of the profile.
    kappa = std::max(kappa, std::abs(p.ddz(x)) / (slope * slope * slope));
    // Parallel (spanwise) curvature of the surface of revolution, radius rho = bendRadius + z.
    if (o.bendRadius > 0) kappa = std::max(kappa, 1.0 / ((o.bendRadius + p.z(x)) * slope));
  }
  return kappa;
}

// --- pipe ----------------------------------------------------------------------------------------------

TriangleMesh pipeWithHole() { return pipeWithHole(PipeWithHoleOptions{}); }

TriangleMesh pipeWithHole(const PipeWithHoleOptions& o) {
  requirePositive(o.radius, "pipe radius");
  requirePositive(o.length, "pipe length");
  requirePositive(o.holeRadius, "pipe hole radius");
  requirePositive(o.spacing, "pipe spacing");
  if (o.holeRadius > 0.7 * o.radius)
    throw ParameterError("pipe hole radius must be at most 0.7 * pipe radius");
  // Domain: u = arc length R*phi around the axis (phi = 0 on +z, the hole's side), v = x along the axis.
  // Both counts even so that the hole centre (u, v) = (0, 0) is a lattice node; the seam is at phi = pi.
  const double R = o.radius, a = o.holeRadius;
  const int nu = 2 * cellsFor(kPi * R, o.spacing), nv = 2 * cellsFor(o.length / 2, o.spacing);
  const double hu = 2 * kPi * R / nu, hv = o.length / nv;
  auto domainNode = [&](int i, int j) { return Eigen::Vector2d(-kPi * R + i * hu, -o.length / 2 + j * hv); };
  auto toSurface = [&](const Eigen::Vector2d& p) {
    const double phi = p.x() / R;
    return Eigen::Vector3d(p.y(), R * std::sin(phi), R * std::cos(phi));
  };
  // Border of the hole: the points of the wall whose (x, y) lie on the circle of radius a, i.e. in the
  // domain u = R asin(a cos t / R), v = a sin t.
  auto border = [&](double t) {
    return Eigen::Vector2d(R * std::asin(a * std::cos(t) / R), a * std::sin(t));
  };
  const double halfU = R * std::asin(a / R);  // hole half-width along u, >= a
  HoleBlock blk;
  blk.ic = nu / 2;
  blk.jc = nv / 2;
  blk.ku = static_cast<int>(std::ceil((halfU + std::max(6.0, 0.4 * a)) / hu)) + 1;
  blk.kv = static_cast<int>(std::ceil((a + std::max(6.0, 0.4 * a)) / hv)) + 1;
  if (blk.kv >= nv / 2 - 1) throw ParameterError("pipe length is too short for the hole radius");
  MeshBuilder b;
  // d/du x d/dv points into the pipe: flip so normals point outwards, to the sensor.
  const Lattice lat = addLattice(
      b, nu, nv, true, false, [&](int i, int j) { return toSurface(domainNode(i, j)); }, true,
      [&](int i, int j) { return !blk.containsCell(i, j); });
  const int layers = std::max(2, static_cast<int>(std::lround((blk.kv * hv - a) / o.spacing)));
  addHoleBlock(b, lat, blk, layers, domainNode, border, toSurface, true);
  return std::move(b).finish();
}

// --- spheres -------------------------------------------------------------------------------------------

TriangleMesh sphere(double radius) {
  requirePositive(radius, "sphere radius");
  // Level 6: 81920 faces, edges ~2.5 mm at R = 150 (sag ~0.005 mm); the level scales with the radius.
  const int levels = std::clamp(static_cast<int>(std::ceil(std::log2(1.05 * radius / 2.5))), 1, 7);
  return icosphere(radius, levels);
}

// Latitude rings from the pole (0, 0, -R) to the rim at z = 0, each ring with a vertex count proportional
// to its circumference (no slivers at the pole), consecutive rings zipped together by angle.
TriangleMesh bowl(double radius) {
  requirePositive(radius, "bowl radius");
  constexpr double kEdge = 1.8;  // ring spacing and tangential edge, mm (longest edges ~3 mm, sag < 0.01 mm)
  const int rings = cellsFor(kPi / 2 * radius, kEdge);
  MeshBuilder b;
  std::vector<std::vector<Index>> ring(rings + 1);
  ring[0].push_back(b.addVertex(Eigen::Vector3d(0, 0, -radius)));
  for (int k = 1; k <= rings; ++k) {
    const double theta = kPi / 2 * k / rings;  // polar angle from the pole
    const double r = radius * std::sin(theta), z = k == rings ? 0.0 : -radius * std::cos(theta);
    const int n = std::max(6, static_cast<int>(std::lround(2 * kPi * r / kEdge)));
    for (int m = 0; m < n; ++m) {
      const double phi = 2 * kPi * m / n;
      ring[k].push_back(b.addVertex(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z)));
    }
  }
  auto towardsCentre = [&](Index a, Index c, Index d) {
    const auto& v = b.mesh.vertices;
    b.addFaceTowards(a, c, d, -(v[a] + v[c] + v[d]));
  };
  for (std::size_t m = 0; m < ring[1].size(); ++m)
    towardsCentre(ring[0][0], ring[1][m], ring[1][(m + 1) % ring[1].size()]);
  for (int k = 1; k < rings; ++k) {
    const auto& lo = ring[k];
    const auto& hi = ring[k + 1];
    const std::size_t na = lo.size(), nb = hi.size();
    std::size_t i = 0, j = 0;
    while (i < na || j < nb) {
      // Advance on the ring whose next vertex comes first in angle.
      const bool advanceLo =
          j == nb || (i < na && static_cast<double>(i + 1) / na < static_cast<double>(j + 1) / nb);
      if (advanceLo) {
        towardsCentre(lo[i], lo[(i + 1) % na], hi[j % nb]);
        ++i;
      } else {
        towardsCentre(lo[i % na], hi[j], hi[(j + 1) % nb]);
        ++j;
      }
    }
  }
  return std::move(b).finish();
}

// --- saddle and torus ----------------------------------------------------------------------------------

TriangleMesh saddle(double radius, double halfWidth) {
  requirePositive(radius, "saddle radius");
  requirePositive(halfWidth, "saddle half width");
  constexpr double kSpacing = 2;
  const int n = cellsFor(2 * halfWidth, kSpacing);
  MeshBuilder b;
  addLattice(
      b, n, n, false, false,
      [&](int i, int j) {
        const double x = -halfWidth + 2 * halfWidth * i / n, y = -halfWidth + 2 * halfWidth * j / n;
        return Eigen::Vector3d(x, y, (x * x - y * y) / (2 * radius));
      },
      false);
  return std::move(b).finish();
}

TriangleMesh torus(double majorRadius, double minorRadius) {
  requirePositive(majorRadius, "torus major radius");
  requirePositive(minorRadius, "torus minor radius");
  if (minorRadius >= majorRadius)
    throw ParameterError("torus minor radius must be smaller than the major radius");
  // Edges of ~3 mm on the outer equator and ~2.1 mm around the tube: sag <= 0.01 mm at (150, 60).
  const int nu = std::max(12, cellsFor(2 * kPi * (majorRadius + minorRadius), 3.0));
  const int nv = std::max(8, cellsFor(2 * kPi * minorRadius, 2.1));
  MeshBuilder b;
  // u around the z axis, v around the tube; d/du x d/dv points away from the tube's core circle.
  addLattice(
      b, nu, nv, true, true,
      [&](int i, int j) {
        const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
        const double rho = majorRadius + minorRadius * std::cos(v);
        return Eigen::Vector3d(rho * std::cos(u), rho * std::sin(u), minorRadius * std::sin(v));
      },
      false);
  return std::move(b).finish();
}

// --- creased pieces ------------------------------------------------------------------------------------

namespace {

// The runs' trims and the profile's points in its plane, from the start to the end of the last run,
// with a vertex exactly at every sharp crease and fillet arcs sampled to a chord sag under 0.01 mm.
std::vector<double> profileTrims(const std::vector<ProfileSegment>& segments) {
  if (segments.empty()) throw ParameterError("a profile needs at least one segment");
  std::vector<double> trim(segments.size(), 0.0);
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    const ProfileSegment& s = segments[i];
    if (!(std::abs(s.bendDeg) < 180) || !(s.radius >= 0) || !std::isfinite(s.radius))
      throw ParameterError("profile bend must be in (-180, 180) degrees with a fillet radius >= 0");
    trim[i] = s.radius * std::tan(std::abs(s.bendDeg) * kPi / 360);
  }
  for (std::size_t i = 0; i < segments.size(); ++i) {
    requirePositive(segments[i].length, "profile segment length");
    const double before = i == 0 ? 0.0 : trim[i - 1];
    if (!(segments[i].length > before + trim[i]))
      throw ParameterError("profile segment " + std::to_string(i) + " is shorter than its fillets' trims");
  }
  return trim;
}

std::vector<Eigen::Vector2d> profilePoints(const std::vector<ProfileSegment>& segments, double spacing) {
  requirePositive(spacing, "profile spacing");
  const std::vector<double> trim = profileTrims(segments);
  std::vector<Eigen::Vector2d> points{Eigen::Vector2d::Zero()};
  Eigen::Vector2d corner = Eigen::Vector2d::Zero();
  double theta = 0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const ProfileSegment& s = segments[i];
    const Eigen::Vector2d h(std::cos(theta), std::sin(theta));
    const Eigen::Vector2d start = corner + (i == 0 ? 0.0 : trim[i - 1]) * h;
    corner += s.length * h;
    const Eigen::Vector2d end = corner - trim[i] * h;
    const int n = cellsFor((end - start).norm(), spacing);
    for (int k = 1; k <= n; ++k) points.push_back(start + (end - start) * (static_cast<double>(k) / n));
    if (i + 1 == segments.size()) break;
    const double bend = s.bendDeg * kPi / 180;
    if (s.radius > 0) {
      // Arc about the centre on the side the profile turns to; +bend turns counter-clockwise.
      const double side = bend > 0 ? 1.0 : -1.0;
      const Eigen::Vector2d left(-h.y(), h.x());
      const Eigen::Vector2d centre = end + side * s.radius * left;
      const double sagStep = 2 * std::acos(std::max(-1.0, 1 - 0.01 / s.radius));
      const int m = std::max(cellsFor(s.radius * std::abs(bend), spacing),
                             static_cast<int>(std::ceil(std::abs(bend) / sagStep)));
      for (int k = 1; k <= m; ++k) {
        const double phi = theta + bend * k / m;
        points.push_back(centre - side * s.radius * Eigen::Vector2d(-std::sin(phi), std::cos(phi)));
      }
    }
    theta += bend;
  }
  return points;
}

}  // namespace

double profileLength(const std::vector<ProfileSegment>& segments) {
  const std::vector<double> trim = profileTrims(segments);
  double length = 0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    length += segments[i].length - trim[i] - (i == 0 ? 0.0 : trim[i - 1]);
    if (i + 1 < segments.size()) length += segments[i].radius * std::abs(segments[i].bendDeg) * kPi / 180;
  }
  return length;
}

TriangleMesh extrudedProfile(const ExtrudedProfileOptions& o) {
  requirePositive(o.span, "profile span");
  const std::vector<Eigen::Vector2d> xz = profilePoints(o.segments, o.spacing);
  const int nv = cellsFor(o.span, o.spacing);
  MeshBuilder b;
  // u along the profile, v along +y: d/du x d/dv is the profile's left normal, +z at the start, which
  // is the scanned side, so no flip.
  addLattice(
      b, static_cast<int>(xz.size()) - 1, nv, false, false,
      [&](int i, int j) { return Eigen::Vector3d(xz[i].x(), -o.span / 2 + o.span * j / nv, xz[i].y()); },
      false);
  return std::move(b).finish();
}

// Base 120 mm, a concave 90 degree crease up a web of 80 mm, a convex one onto a 60 mm flange: the
// L-bracket seen from its inside, with a return flange (a Z section).
ExtrudedProfileOptions lBracketOptions() { return {{{120, 90, 0}, {80, -90, 0}, {60, 0, 0}}, 150, 2}; }

// 300 mm skin with three hat stringers 20 mm high and 25 mm across the top, 80 mm apart, span 200 mm.
ExtrudedProfileOptions stiffenedPanelOptions() {
  ExtrudedProfileOptions o;
  o.span = 200;
  const double gaps[] = {45, 55, 55, 45};
  for (int k = 0; k < 3; ++k) {
    o.segments.push_back({gaps[k], 90, 0});
    o.segments.push_back({20, -90, 0});
    o.segments.push_back({25, -90, 0});
    o.segments.push_back({20, 90, 0});
  }
  o.segments.push_back({gaps[3], 0, 0});
  return o;
}

// A ramp up (concave 30, convex 30), a step down (convex 60, concave 60), a wall (concave 90, convex
// 90), and two ridges (concave 60, convex 120, concave 60; concave 75, convex 150, concave 75). A
// concave bend beyond 90 degrees would put one face over the other, hidden from every sensor pose
// along its normal near the crease, so none is included.
ExtrudedProfileOptions creasesOptions() {
  // Runs of 25-76 mm leave the sensor room in front of every face at its stand-off; the plateau after
  // the wall holds the box centre, so the default start lies 25 mm from any crease.
  return {{{30, 30, 0},
           {30, -30, 0},
           {40, -60, 0},
           {30, 60, 0},
           {45, 90, 0},
           {25, -90, 0},
           {50, 60, 0},
           {25, -120, 0},
           {25, 60, 0},
           {45, 75, 0},
           {20, -150, 0},
           {20, 75, 0},
           {76, 0, 0}},
          100,
          2};
}

TriangleMesh filletedBox(const FilletedBoxOptions& o) {
  requirePositive(o.length, "box length");
  requirePositive(o.width, "box width");
  requirePositive(o.height, "box height");
  for (double r : o.radii)
    if (!(r >= 0) || !(r < 0.5 * std::min(o.length, o.width)))
      throw ParameterError("box fillet radius must be in [0, half the smaller side)");
  // The wall's cross-section counter-clockwise from the middle of the -y side.
  const std::vector<ProfileSegment> loop = {{o.length / 2, 90, o.radii[0]},
                                            {o.width, 90, o.radii[1]},
                                            {o.length, 90, o.radii[2]},
                                            {o.width, 90, o.radii[3]},
                                            {o.length / 2, 0, 0}};
  std::vector<Eigen::Vector2d> xy = profilePoints(loop, o.spacing);
  xy.pop_back();  // the end is the start
  for (auto& p : xy) p.y() -= o.width / 2;
  const int nu = static_cast<int>(xy.size()), nv = cellsFor(o.height, o.spacing);
  MeshBuilder b;
  // u counter-clockwise about +z, v up: d/du x d/dv points outwards, to the sensor.
  const Lattice wall = addLattice(
      b, nu, nv, true, false,
      [&](int i, int j) { return Eigen::Vector3d(xy[i].x(), xy[i].y(), o.height * j / nv); }, false);
  // The top: rings shrinking from the wall's top row to the centre, then a fan.
  const int rings = cellsFor(0.5 * std::min(o.length, o.width), o.spacing);
  std::vector<std::vector<Index>> ring(rings);
  for (int m = 0; m < nu; ++m) ring[0].push_back(wall.id(m, nv));
  for (int k = 1; k < rings; ++k)
    for (int m = 0; m < nu; ++m) {
      const double s = 1.0 - static_cast<double>(k) / rings;
      ring[k].push_back(b.addVertex(Eigen::Vector3d(s * xy[m].x(), s * xy[m].y(), o.height)));
    }
  const Index centre = b.addVertex(Eigen::Vector3d(0, 0, o.height));
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (int k = 0; k + 1 < rings; ++k)
    for (int m = 0; m < nu; ++m) {
      const int m1 = (m + 1) % nu;
      const Index a = ring[k][m], c = ring[k][m1], d = ring[k + 1][m1], e = ring[k + 1][m];
      const auto& v = b.mesh.vertices;
      if ((v[a] - v[d]).squaredNorm() <= (v[c] - v[e]).squaredNorm()) {
        b.addFaceTowards(a, c, d, up);
        b.addFaceTowards(a, d, e, up);
      } else {
        b.addFaceTowards(a, c, e, up);
        b.addFaceTowards(c, d, e, up);
      }
    }
  for (int m = 0; m < nu; ++m)
    b.addFaceTowards(ring[rings - 1][m], ring[rings - 1][(m + 1) % nu], centre, up);
  return std::move(b).finish();
}

// --- registry ------------------------------------------------------------------------------------------

namespace {

struct Piece {
  PieceInfo info;
  TriangleMesh (*make)();
};

const std::vector<Piece>& registry() {
  static const std::vector<Piece> all = [] {
    std::vector<Piece> p;
    p.push_back({{"flat_plate", "200 x 200 mm flat plate, z = 0, normals +z (reference case)", 0.0, 3, false},
                 [] { return flatPlate(200, 200, 2); }});
    p.push_back({{"plate_with_voids",
                  "300 x 200 mm plate with five circular voids of radius 6-30 mm (Fig. 6)", 0.0, 3, false},
                 [] { return plateWithVoids(); }});
    p.push_back(
        {{"plate_with_cutout", "300 x 300 mm U-shaped plate, 100 x 180 mm notch (Fig. 12)", 0.0, 3, false},
         [] { return plateWithCutout(); }});
    p.push_back({{"aerofoil", "NACA 0012 upper surface, chord 400 mm (0.1c-0.9c), span 300 mm (Fig. 4)",
                  aerofoilKappaMax(aerofoilSegmentOptions()), 3, false},
                 [] { return aerofoilSegment(); }});
    p.push_back(
        {{"pipe_with_hole", "pipe R 60 mm, length 300 mm, scanned outside, 25 mm radius hole (Fig. 5)",
          1.0 / 60, 3, false},
         [] { return pipeWithHole(); }});
    p.push_back({{"sphere", "sphere R 150 mm scanned from outside (Fig. 7b)", 1.0 / 150, 3, false},
                 [] { return sphere(); }});
    p.push_back(
        {{"bowl", "hemispherical bowl R 150 mm scanned from inside (Figs. 7a, 8, 10)", 1.0 / 150, 3, false},
         [] { return bowl(); }});
    p.push_back({{"doubly_curved_aerofoil",
                  "NACA 0012 upper surface, chord 300 mm, span 300 mm bent to R 300 mm (Fig. 13)",
                  aerofoilKappaMax(doublyCurvedAerofoilOptions()), 3, false},
                 [] { return doublyCurvedAerofoil(); }});
    p.push_back({{"saddle", "saddle z = (x^2 - y^2) / 300 over 200 x 200 mm (doubly curved, negative K)",
                  1.0 / 150, 3, false},
                 [] { return saddle(); }});
    p.push_back({{"torus", "closed torus R 150 mm, r 60 mm scanned from outside (mixed curvature)", 1.0 / 60,
                  3, false},
                 [] { return torus(); }});
    p.push_back(
        {{"l_bracket",
          "L-bracket 120 mm base, 80 mm web, 60 mm flange, span 150 mm: sharp concave and convex 90 deg", 0.0,
          3, true},
         [] { return extrudedProfile(lBracketOptions()); }});
    p.push_back(
        {{"filleted_box",
          "box 120 x 80 x 50 mm open below, vertical edges filleted r 0, 2.5, 5, 15 mm, sharp top edge",
          1.0 / 2.5, 3, true},
         [] { return filletedBox(FilletedBoxOptions{}); }});
    p.push_back({{"stiffened_panel", "300 x 200 mm skin with three hat stringers 20 mm high (sharp 90 deg)",
                  0.0, 3, true},
                 [] { return extrudedProfile(stiffenedPanelOptions()); }});
    p.push_back({{"creases", "profile with convex 30-150 and concave 30-90 deg sharp creases, span 100 mm",
                  0.0, 3, true},
                 [] { return extrudedProfile(creasesOptions()); }});
    return p;
  }();
  return all;
}

const Piece& findPiece(const std::string& name) {
  for (const auto& p : registry())
    if (p.info.name == name) return p;
  std::string valid;
  for (const auto& p : registry()) valid += (valid.empty() ? "" : ", ") + p.info.name;
  throw ParameterError("unknown test piece '" + name + "' (valid: " + valid + ")");
}

}  // namespace

const std::vector<PieceInfo>& pieces() {
  static const std::vector<PieceInfo> infos = [] {
    std::vector<PieceInfo> out;
    for (const auto& p : registry()) out.push_back(p.info);
    return out;
  }();
  return infos;
}

const PieceInfo& pieceInfo(const std::string& name) { return findPiece(name).info; }

TriangleMesh makePiece(const std::string& name) { return findPiece(name).make(); }

}  // namespace csfa::meshes
