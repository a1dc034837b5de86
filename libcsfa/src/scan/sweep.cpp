#include "csfa/scan/sweep.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include "csfa/error.h"

namespace csfa {

namespace {
// A case's relative cost: its probes, about area / side^2 with side the smaller of the step and the
// memory cell when a leaf is given (simulated_scan.cpp's size guard); evaluation scales the same way.
double estimatedCost(const SweepCase& c) {
  double side = c.options.step;
  if (c.options.leafWidth && *c.options.leafWidth > 0.0) side = std::min(side, *c.options.leafWidth);
  if (c.options.online) side = std::min(side, c.options.step / std::sqrt(2.0));
  return surfaceArea(*c.mesh) / (side * side);
}
}  // namespace

std::vector<SimulatedScan> sweep(const std::vector<SweepCase>& cases, const SweepOptions& options) {
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (!cases[i].mesh) throw ParameterError("sweep: case " + std::to_string(i) + " has no mesh");
  std::vector<SimulatedScan> out(cases.size());
  auto run = [&](std::size_t i) { out[i] = simulateScan(*cases[i].mesh, cases[i].options); };
  if (!options.parallel) {
    for (std::size_t i = 0; i < cases.size(); ++i) run(i);
    return out;
  }
  // Longest first (LPT): cases differ in cost by orders of magnitude, and a long case started last
  // leaves the other cores idle at the end. Every thread takes the next case of that order until none
  // is left; results still go to their case's slot. Ties keep the spec order. Exceptions propagate out
  // of parallel_for.
  std::vector<double> cost(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) cost[i] = estimatedCost(cases[i]);
  std::vector<std::size_t> order(cases.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  std::atomic<std::size_t> next{0};
  const auto workers = static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()));
  tbb::parallel_for(
      std::size_t{0}, std::min(workers, cases.size()),
      [&](std::size_t) {
        for (std::size_t k = next++; k < order.size(); k = next++) {
          try {
            run(order[k]);
          } catch (...) {
            next = order.size();  // the other threads take no new case
            throw;
          }
        }
      },
      tbb::simple_partitioner());
  return out;
}

}  // namespace csfa
