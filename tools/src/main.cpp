// mmca: the command-line driver. Subcommands live in cmd_*.cpp and register themselves.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <map>

#include "mmca/ir/output_file.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/signals.hpp"

using mmca::tools::CommandAction;

namespace {

// What a command printed must have reached stdout: a full disk or a closed pipe is an I/O
// error (exit 2), never a silent success.
int checked_exit(int code, const std::string& command) {
  std::cout.flush();
  errno = 0;
  const bool failed = !std::cout.good() || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (!failed) return code;
  const int err = errno;
  std::cerr << "mmca" << (command.empty() ? "" : " " + command)
            << ": error: cannot write to standard output"
            << (err != 0 ? std::string(": ") + std::strerror(err) : std::string()) << "\n";
  return mmca::tools::kExitUsage;
}

int run(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  mmca::tools::install_signal_handlers();
  return run(argc, argv);
}

namespace {

int run(int argc, char** argv) {
  CLI::App app{"mmca: hybrid-automaton control of mobile manipulators, verified before it moves"};
  app.set_version_flag("--version", std::string("mmca ") + MMCA_VERSION);
  app.require_subcommand(0, 1);

  std::map<CLI::App*, CommandAction> actions;
  for (const auto& command : mmca::tools::registered_commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.summary);
    actions[sub] = command.setup(*sub);
  }

  // `mmca help [CMD]` prints the help of the driver or of one subcommand.
  std::string help_topic;
  CLI::App* help = app.add_subcommand("help", "Show help for mmca or for one command");
  help->add_option("command", help_topic, "the command to explain");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return checked_exit(app.exit(e), "");
  } catch (const CLI::CallForAllHelp& e) {
    return checked_exit(app.exit(e), "");
  } catch (const CLI::CallForVersion& e) {
    return checked_exit(app.exit(e), "");
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return mmca::tools::kExitUsage;
  }

  if (help->parsed()) {
    if (help_topic.empty()) {
      std::cout << app.help();
      return checked_exit(mmca::tools::kExitOk, "help");
    }
    for (CLI::App* sub : app.get_subcommands({})) {
      if (sub->get_name() == help_topic) {
        std::cout << sub->help();
        return checked_exit(mmca::tools::kExitOk, "help");
      }
    }
    std::cerr << "mmca: error: no command named '" << help_topic << "' (see 'mmca help')\n";
    return mmca::tools::kExitUsage;
  }

  for (auto& [sub, action] : actions) {
    if (sub->parsed()) {
      const std::string name = sub->get_name();
      try {
        return checked_exit(action(), name);
      } catch (const mmca::ir::OutputError& e) {  // an output that cannot be written: I/O
        std::cerr << "mmca " << name << ": error: " << e.what() << "\n";
        return checked_exit(mmca::tools::kExitUsage, name);
      } catch (const std::exception& e) {
        std::cerr << "mmca " << name << ": error: " << e.what() << "\n";
        return checked_exit(mmca::tools::kExitErrors, name);
      }
    }
  }
  std::cout << app.help();
  return checked_exit(mmca::tools::kExitUsage, "");
}

}  // namespace
