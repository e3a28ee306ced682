#include "mmca/tools/option_checks.hpp"

#include <string>

namespace mmca::tools {

CLI::Validator in_range(ir::Bounds b) {
  return CLI::Validator([b](std::string& text) { return ir::bounds_error(text, b); },
                        ir::bounds_text(b));
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& text) { return text.empty() ? std::string("an empty path") : std::string(); },
      "");
}

}  // namespace mmca::tools
