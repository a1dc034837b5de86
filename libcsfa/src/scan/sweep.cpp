#include "csfa/scan/sweep.h"

#include <tbb/parallel_for.h>

#include "csfa/error.h"

namespace csfa {

std::vector<SimulatedScan> sweep(const std::vector<SweepCase>& cases, const SweepOptions& options) {
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (!cases[i].mesh) throw ParameterError("sweep: case " + std::to_string(i) + " has no mesh");
  std::vector<SimulatedScan> out(cases.size());
  auto run = [&](std::size_t i) { out[i] = simulateScan(*cases[i].mesh, cases[i].options); };
  if (options.parallel) {
    // Grain 1: cases differ in cost by orders of magnitude. Exceptions propagate out of parallel_for.
    tbb::parallel_for(std::size_t{0}, cases.size(), run);
  } else {
    for (std::size_t i = 0; i < cases.size(); ++i) run(i);
  }
  return out;
}

}  // namespace csfa
