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

namespace csfa::cli {

std::vector<RegisteredCommand>& commandRegistry() {
  static std::vector<RegisteredCommand> registry;
  return registry;
}

CommandRegistration::CommandRegistration(std::string name, std::string description, CommandSetup setup) {
  commandRegistry().push_back({std::move(name), std::move(description), std::move(setup)});
}

Eigen::Vector3d parseVec3(const std::string& text, const std::string& option) {
  const std::vector<double> v = parseNumbers(text, option, 3);
  return {v[0], v[1], v[2]};
}

std::vector<double> parseNumbers(const std::string& text, const std::string& option, std::size_t count) {
  const std::string expected = option + ": '" + text + "' is not " + std::to_string(count) + " comma-separated numbers";
  std::vector<double> v;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string part = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw ParameterError(expected);
    }
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (v.size() != count) throw ParameterError(expected);
  for (double x : v)
    if (!std::isfinite(x)) throw ParameterError(option + ": '" + text + "' has a non-finite number");
  return v;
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
  } catch (const CLI::ParseError& e) {
    std::cerr << "csfa: error: " << e.what() << "\n";
    return 2;
  }
  try {
    if (action) action();
  } catch (const csfa::Interrupted& e) {
    std::cerr << "csfa: " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const csfa::InputError& e) {
    std::cerr << "csfa: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "csfa: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
