#pragma once
// Generators for the paper's test pieces (Poole et al. 2021, Figures 4-13), in mm. Every piece is
// welded, manifold, and oriented so that face normals point to the side the sensor scans from.
#include <array>
#include <string>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::meshes {

struct PieceInfo {
  std::string name;         // CLI name, e.g. "bowl"
  std::string description;  // one line, with the paper figure
  double kappaMax = 0.0;    // largest principal curvature magnitude of the scanned surface, 1/mm
  double defaultStep = 3;   // step d the paper (or the toolkit) uses on it, mm
  bool creased = false;     // has sharp creases (kappaMax then covers the faces and fillets only): the
                            // Eq. (3) leaf stops at the first one; scan with --online --crease-retry on
};

// Every built-in piece, in a fixed order.
const std::vector<PieceInfo>& pieces();
// Throws ParameterError listing the valid names when `name` is unknown.
const PieceInfo& pieceInfo(const std::string& name);
TriangleMesh makePiece(const std::string& name);

TriangleMesh flatPlate(double width = 200, double height = 200, double spacing = 5);

// A circular void of a plate, in the plate's z = 0 plane, mm.
struct CircularVoid {
  double centreX = 0;
  double centreY = 0;
  double radius = 10;
};

struct PlateWithVoidsOptions {
  double width = 300;   // extent along x, mm; the plate is centred at the origin, normals +z
  double height = 200;  // extent along y, mm
  // Voids of several sizes (Fig. 6), each >= 25 mm from the others and from the rim.
  std::vector<CircularVoid> voids = {
      {-85, 25, 30}, {0, -40, 18}, {-95, -60, 14}, {60, 45, 10}, {100, -50, 6}};
  double spacing = 1;  // background grid spacing, mm; default 1; > 0 and dividing width and height
};
// Throws ParameterError when a void leaves the plate or comes within a few cells of another.
TriangleMesh plateWithVoids(const PlateWithVoidsOptions& options);

struct PipeWithHoleOptions {
  double radius = 60;      // cylinder radius, mm; the axis is the x axis, normals point outwards
  double length = 300;     // along x, centred at the origin, mm
  double holeRadius = 25;  // radius of the hole, mm: the wall is removed where z > 0 and x^2 + y^2 < r^2
  double spacing = 1.5;    // target grid spacing on the wall, mm; > 0
};
TriangleMesh pipeWithHole(const PipeWithHoleOptions& options);

// Upper surface of a symmetric NACA 4-digit profile over part of the chord, extruded along y (or bent
// spanwise about the line z = -bendRadius, y = 0 when bendRadius > 0). Leading edge at x = 0, chord
// along +x, thickness along +z, span centred on y = 0; normals point up (+z).
struct AerofoilOptions {
  double chord = 400;       // mm; > 0
  double thickness = 0.12;  // maximum thickness / chord (0.12 = NACA 0012); in (0, 0.4]
  double fromChord = 0.1;   // first chord fraction kept (avoids the leading-edge extreme); in (0, 1)
  double toChord = 0.9;     // last chord fraction kept; in (fromChord, 1)
  double span = 300;        // mm, measured along the rim at z = 0 when bent; > 0
  double bendRadius = 0;    // spanwise bend radius, mm; 0 = straight (singly curved); else > 0
  double spacing = 2;       // target grid spacing, mm; > 0
};
TriangleMesh aerofoilSegment(const AerofoilOptions& options);
// Largest principal-curvature magnitude of that surface, 1/mm (evaluated on a fine chordwise sampling).
double aerofoilKappaMax(const AerofoilOptions& options);
// Half thickness of the profile at chordwise position x (mm from the leading edge), mm.
double nacaHalfThickness(const AerofoilOptions& options, double x);
// The options behind aerofoilSegment() and doublyCurvedAerofoil().
AerofoilOptions aerofoilSegmentOptions();
AerofoilOptions doublyCurvedAerofoilOptions();
TriangleMesh plateWithVoids();             // Fig. 6
TriangleMesh plateWithCutout();            // Fig. 12
TriangleMesh aerofoilSegment();            // Fig. 4
TriangleMesh pipeWithHole();               // Fig. 5
TriangleMesh sphere(double radius = 150);  // Fig. 7b, scanned from outside
TriangleMesh bowl(double radius = 150);    // Fig. 7a / 8 / 10, hemisphere scanned from inside
TriangleMesh doublyCurvedAerofoil();       // Fig. 13
TriangleMesh saddle(double radius = 150, double halfWidth = 100);  // z = (x^2 - y^2) / (2R)
TriangleMesh torus(double majorRadius = 150, double minorRadius = 60);

// --- creased pieces ------------------------------------------------------------------------------------
// Pieces with creases and fillets (no curvature bound: Eq. (3) has no answer at a sharp crease, so their
// kappaMax is that of the faces and fillets alone). A bend angle is the angle the surface normal turns
// through across the crease, signed: positive = concave (the surface turns towards the scanned side),
// negative = convex.

// A straight run followed by a bend. `length` runs between the virtual corners (where the tangent
// lines of neighbouring runs meet), so a fillet of radius r trims r tan(|bend| / 2) off both runs.
struct ProfileSegment {
  double length = 10;  // mm; > the trims of the fillets at its ends
  double bendDeg = 0;  // bend at its end, degrees; (-180, 180); ignored on the last run
  double radius = 0;   // fillet radius of that bend, mm; 0 = sharp crease; >= 0
};

// A profile in the x-z plane (starting at the origin along +x, scanned from +z), extruded along y.
struct ExtrudedProfileOptions {
  std::vector<ProfileSegment> segments;  // at least one
  double span = 100;                     // extrusion length along y, centred on y = 0, mm; > 0
  double spacing = 2;                    // target grid spacing, mm; > 0
};
TriangleMesh extrudedProfile(const ExtrudedProfileOptions& options);
// Length of the profile (straight runs and fillet arcs), mm: the piece's area is this times the span.
double profileLength(const std::vector<ProfileSegment>& segments);
ExtrudedProfileOptions lBracketOptions();        // one concave and one convex sharp 90 degree crease
ExtrudedProfileOptions stiffenedPanelOptions();  // skin with three hat stringers (sharp 90 degree)
ExtrudedProfileOptions creasesOptions();         // convex 30-150 and concave 30-90 degree creases

// A box open at the bottom (z = 0), scanned from outside: a rounded-rectangle wall extruded along z
// with a flat top at z = height, whose edge onto the walls is a sharp convex 90 degree crease.
struct FilletedBoxOptions {
  double length = 120;  // along x, centred, mm; > 0
  double width = 80;    // along y, centred, mm; > 0
  double height = 50;   // mm; > 0
  // Fillet radii of the vertical edges at (+x,-y), (+x,+y), (-x,+y), (-x,-y), mm; 0 = sharp; each
  // < half of the smaller side.
  std::array<double, 4> radii = {0, 2.5, 5, 15};
  double spacing = 2;  // target grid spacing, mm; > 0
};
TriangleMesh filletedBox(const FilletedBoxOptions& options);

}  // namespace csfa::meshes
