// The `mmca` command line as a library call: main() is run_driver, and the command-line fuzz
// target (tests/fuzz/fuzz_cli_target.cpp) parses fuzzed argv with the same registered commands.
#pragma once

namespace mmca::tools {

enum class DriverMode {
  Run,        // parse, then run the chosen command
  ParseOnly,  // parse and validate every option (exit 2 on a refusal), run nothing
};

/// Parses argv ("mmca CMD [options]") and runs the chosen command; the exit status
/// (docs/commands.md). Help and version go to stdout, usage errors to stderr.
int run_driver(int argc, char** argv, DriverMode mode = DriverMode::Run);

}  // namespace mmca::tools
