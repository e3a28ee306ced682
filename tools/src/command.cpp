#include "mmca/tools/command.hpp"

#include <algorithm>

namespace mmca::tools {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> commands;  // function-local: safe against init-order issues
  return commands;
}
}  // namespace

bool register_command(Command command) {
  auto& commands = registry();
  commands.push_back(std::move(command));
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  return true;
}

const std::vector<Command>& registered_commands() {
  return registry();
}

}  // namespace mmca::tools
