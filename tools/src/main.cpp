// mmca: the command-line driver. Subcommands live in cmd_*.cpp and register themselves.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <map>

#include "mmca/tools/command.hpp"

using mmca::tools::CommandAction;

int main(int argc, char** argv) {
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
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return mmca::tools::kExitUsage;
  }

  if (help->parsed()) {
    if (help_topic.empty()) {
      std::cout << app.help();
      return mmca::tools::kExitOk;
    }
    for (CLI::App* sub : app.get_subcommands({})) {
      if (sub->get_name() == help_topic) {
        std::cout << sub->help();
        return mmca::tools::kExitOk;
      }
    }
    std::cerr << "mmca: error: no command named '" << help_topic << "' (see 'mmca help')\n";
    return mmca::tools::kExitUsage;
  }

  for (auto& [sub, action] : actions) {
    if (sub->parsed()) {
      try {
        return action();
      } catch (const std::exception& e) {
        std::cerr << "mmca " << sub->get_name() << ": error: " << e.what() << "\n";
        return mmca::tools::kExitErrors;
      }
    }
  }
  std::cout << app.help();
  return mmca::tools::kExitUsage;
}
