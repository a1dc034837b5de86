// csfa: the command-line face of the toolkit. Errors in user input end as one line on stderr and
// exit code 2; stdout carries only machine-readable output.
#include <cmath>
#include <exception>
#include <iostream>
#include <sstream>

#include "arguments.h"
#include "command.h"
#include "csfa/error.h"
#include "csfa/io/interrupt.h"
#include "csfa/io/versions.h"
#include "option_binding.h"

namespace csfa::cli {

std::vector<RegisteredCommand>& commandRegistry() {
  static std::vector<RegisteredCommand> registry;
  return registry;
}

CommandRegistration::CommandRegistration(std::string name, std::string description, CommandSetup setup) {
  commandRegistry().push_back({std::move(name), std::move(description), std::move(setup)});
}

std::string errorLine(const InputError& e) {
  // A library error names the options-struct key at fault; on the command line that is a flag.
  const auto* p = dynamic_cast<const ParameterError*>(&e);
  if (p && !p->option().empty() && isBoundKey(p->option())) return flagFor(p->option()) + ": " + p->detail();
  return e.what();
}

namespace {
std::vector<std::string> gCommandLine;
bool gQuiet = false;
}  // namespace

const std::vector<std::string>& commandLine() { return gCommandLine; }
void setQuiet(bool q) { gQuiet = q; }
bool quiet() { return gQuiet; }
void progress(const std::string& line) {
  if (!gQuiet) std::cerr << line << std::endl;
}

}  // namespace csfa::cli

int main(int argc, char** argv) {
  using namespace csfa::cli;
  for (int i = 0; i < argc; ++i) gCommandLine.emplace_back(argv[i]);
  csfa::installInterruptHandlers();
  if (const auto bad = invalidUtf8Argument(gCommandLine)) {
    std::cerr << "csfa: error: " << *bad << "\n";
    return 2;
  }

  CLI::App app{"csfa: Complete-Surface-Finding Algorithm toolkit (Poole et al., Sensors 2021)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    // "csfa 0.1.0 (CGAL 5.5.1, PCL 1.13.0, ...)": the toolkit's version and the libraries it was built with.
    const auto versions = csfa::libraryVersions();
    std::string line = versions.front().first + " " + versions.front().second + " (";
    for (std::size_t i = 1; i < versions.size(); ++i)
      line += (i > 1 ? ", " : "") + versions[i].first + " " + versions[i].second;
    return line + ")";
  });
  std::function<void()> action;
  std::string names;
  bool known = argc < 2 || argv[1][0] == '-';
  for (auto& cmd : commandRegistry()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    auto run = cmd.setup(*sub);
    sub->callback([&action, run] { action = run; });
    names += (names.empty() ? "" : ", ") + cmd.name;
    known = known || cmd.name == argv[1];
  }
  if (!known) {
    std::cerr << "csfa: error: unknown subcommand '" << argv[1] << "' (expected one of " << names << ")\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "csfa: error: " << e.what() << "\n";
    return 2;
  }
  try {
    if (action) action();
  } catch (const csfa::Interrupted& e) {
    csfa::exitInterrupted(e);  // one line, even if the watchdog's grace period ends now
  } catch (const csfa::InputError& e) {
    std::cerr << "csfa: error: " << errorLine(e) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "csfa: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
