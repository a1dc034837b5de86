#pragma once
// Generators for the paper's test pieces (Poole et al. 2021, Figures 4-13), in mm. Every piece is
// welded, manifold, and oriented so that face normals point to the side the sensor scans from.
#include <string>
#include <vector>

#include "csfa/mesh/triangle_mesh.h"

namespace csfa::meshes {

struct PieceInfo {
  std::string name;         // CLI name, e.g. "bowl"
  std::string description;  // one line, with the paper figure
  double kappaMax = 0.0;    // largest principal curvature magnitude of the scanned surface, 1/mm
  double defaultStep = 3;   // step d the paper (or the toolkit) uses on it, mm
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

}  // namespace csfa::meshes
