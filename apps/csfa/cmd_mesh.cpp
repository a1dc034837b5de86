// csfa mesh: writes one of the paper's test pieces as binary STL (`csfa mesh NAME --out FILE`), or lists
// them (`csfa mesh --list`: name, faces, area, kappa_max and description, one piece per line on stdout).
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.h"
#include "csfa/error.h"
#include "csfa/io/staged_folder.h"
#include "csfa/mesh/load.h"
#include "csfa/meshes/test_pieces.h"

namespace csfa::cli {
namespace {

struct MeshArgs {
  std::string name;
  std::string out;
  bool list = false;
};

void printList() {
  std::cout << std::left << std::setw(24) << "name" << std::right << std::setw(8) << "faces" << std::setw(12)
            << "area_mm2" << std::setw(14) << "kappa_max_mm"
            << "  description\n";
  for (const auto& info : meshes::pieces()) {
    const TriangleMesh mesh = meshes::makePiece(info.name);
    std::ostringstream kappa;
    kappa << std::setprecision(6) << info.kappaMax;
    std::cout << std::left << std::setw(24) << info.name << std::right << std::setw(8) << mesh.faces.size()
              << std::setw(12) << std::fixed << std::setprecision(0) << surfaceArea(mesh) << std::defaultfloat
              << std::setw(14) << kappa.str() << "  " << info.description << "\n";
  }
}

const CommandRegistration kMesh{
    "mesh", "Write a built-in test piece of the paper as binary STL, or list them", [](CLI::App& sub) {
      auto a = std::make_shared<MeshArgs>();
      sub.add_option("name", a->name, "Test piece (see --list)");
      sub.add_option("--out,-o", a->out, "Output STL file");
      sub.add_flag("--list", a->list,
                   "List the test pieces: name, faces, area (mm^2), kappa_max (1/mm), description");
      return [a] {
        if (a->list) {
          if (!a->name.empty() || !a->out.empty())
            throw ParameterError("mesh --list takes no piece name and no --out");
          printList();
          return;
        }
        if (a->name.empty()) throw ParameterError("mesh: give a piece NAME and --out FILE, or --list");
        const meshes::PieceInfo& info = meshes::pieceInfo(a->name);  // throws listing the valid names
        if (a->out.empty()) throw ParameterError("mesh " + a->name + ": --out FILE is required");
        const TriangleMesh mesh = meshes::makePiece(info.name);
        // All or nothing: a failed or interrupted write leaves no partial file and an earlier FILE intact.
        StagedFile file(a->out);
        try {
          writeStl(mesh, file.path());
        } catch (const InputError& e) {  // named after the temporary file: name FILE instead
          std::string what = e.what();
          const std::string temp = file.path().string();
          if (what.rfind(temp, 0) == 0) what.replace(0, temp.size(), a->out);
          throw InputError(what + " (an earlier file of that name is unchanged)");
        }
        file.commit();
        progress("csfa mesh: wrote " + a->out + " (" + info.name + ", " + std::to_string(mesh.faces.size()) +
                 " faces)");
      };
    }};

}  // namespace
}  // namespace csfa::cli
