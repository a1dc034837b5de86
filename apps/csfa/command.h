#pragma once
// Subcommand registry of the csfa tool: each cmd_<name>.cpp registers itself with a static
// CommandRegistration, so adding a subcommand is adding a file.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "csfa/error.h"

namespace csfa::cli {

// Adds the subcommand's options to `sub` and returns the action to run once parsing succeeded.
using CommandSetup = std::function<std::function<void()>(CLI::App& sub)>;

struct CommandRegistration {
  CommandRegistration(std::string name, std::string description, CommandSetup setup);
};

struct RegisteredCommand {
  std::string name;
  std::string description;
  CommandSetup setup;
};
std::vector<RegisteredCommand>& commandRegistry();

// One line for an input error: a ParameterError about a bound option is shown with its flag.
std::string errorLine(const InputError& e);

// The command line as typed, for run.json.
const std::vector<std::string>& commandLine();

// Progress and warnings go to stderr unless --quiet.
void setQuiet(bool quiet);
bool quiet();
void progress(const std::string& line);

}  // namespace csfa::cli
