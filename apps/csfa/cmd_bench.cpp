// csfa bench: runs the benchmark report (bench/report.cpp, installed beside this binary as
// csfa-bench-report) and passes its single JSON object through to stdout.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "command.h"
#include "csfa/error.h"

namespace csfa::cli {
namespace {

struct BenchArgs {
  bool json = false;
  bool quick = false;
  bool scale = false;
};

void run(const BenchArgs& a) {
  if (!a.json) throw ParameterError("csfa bench: only --json output exists; pass --json");
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  const std::filesystem::path report = self.parent_path() / "csfa-bench-report";
  if (!std::filesystem::exists(report))
    throw InputError("csfa bench: " + report.string() + " not found (configure with -DCSFA_BUILD_BENCH=ON)");
  progress("bench: running " + report.string() + (a.quick ? " --quick" : "") + " (about a minute)");
  std::cout.flush();
  const std::string path = report.string();
  std::vector<char*> argv{const_cast<char*>(path.c_str())};
  std::string quickFlag = "--quick";
  std::string scaleFlag = "--scale";
  if (a.quick) argv.push_back(quickFlag.data());
  if (a.scale) argv.push_back(scaleFlag.data());
  argv.push_back(nullptr);
  ::execv(path.c_str(), argv.data());
  throw InputError("csfa bench: cannot run " + path);
}

const CommandRegistration kBench{
    "bench", "Measure scan, ray-cast, visited-memory and ground-truth speed (one JSON object on stdout)",
    [](CLI::App& sub) {
      auto a = std::make_shared<BenchArgs>();
      sub.add_flag("--json", a->json, "Print the measurements as one JSON object");
      sub.add_flag("--quick", a->quick, "Small sizes only (a smoke run of a few seconds)");
      sub.add_flag("--scale", a->scale,
                   "Also the scale run: a 10^7-point scan by csfa scan, files included (a minute or more)");
      return [a] { run(*a); };
    }};

}  // namespace
}  // namespace csfa::cli
