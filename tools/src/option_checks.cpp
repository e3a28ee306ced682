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

void add_tolerance_options(CLI::App& app, double& rtol, double& atol) {
  // the defaults shown are the variables' values: the commands start them at simulation::Options'
  app.add_option("--rtol", rtol, "relative tolerance")
      ->check(in_range({1e-15, 1.0}))
      ->capture_default_str();
  app.add_option("--atol", atol, "absolute tolerance")
      ->check(in_range({1e-300, 1e6}))
      ->capture_default_str();
}

}  // namespace mmca::tools
