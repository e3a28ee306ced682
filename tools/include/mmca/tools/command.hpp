// Subcommand registry of the `mmca` driver.
//
// Each tools/src/cmd_<name>.cpp defines a setup function that adds its CLI11 subcommand and
// registers it with a static initializer:
//
//   static const bool registered = mmca::tools::register_command({"check", "summary", setup});
//
// The driver creates the subcommand `name` and hands it to `setup`, which adds the options and
// returns the action to run when that subcommand was chosen; the driver exits with the code the
// action returns (0 success, 1 errors in the input, 2 usage or I/O errors).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace mmca::tools {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kExitOk = 0, kExitErrors = 1, kExitUsage = 2 };

using CommandAction = std::function<int()>;

struct Command {
  std::string name;
  std::string summary;
  /// Adds options to the subcommand; returns the action to run when it was chosen.
  std::function<CommandAction(CLI::App& subcommand)> setup;
};

bool register_command(Command command);
const std::vector<Command>& registered_commands();

}  // namespace mmca::tools
