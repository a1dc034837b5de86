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
TriangleMesh plateWithVoids();    // Fig. 6
TriangleMesh plateWithCutout();   // Fig. 12
TriangleMesh aerofoilSegment();   // Fig. 4
TriangleMesh pipeWithHole();      // Fig. 5
TriangleMesh sphere(double radius = 150);  // Fig. 7b, scanned from outside
TriangleMesh bowl(double radius = 150);    // Fig. 7a / 8 / 10, hemisphere scanned from inside
TriangleMesh doublyCurvedAerofoil();       // Fig. 13
TriangleMesh saddle(double radius = 150, double halfWidth = 100);  // z = (x^2 - y^2) / (2R)
TriangleMesh torus(double majorRadius = 150, double minorRadius = 60);

}  // namespace csfa::meshes
