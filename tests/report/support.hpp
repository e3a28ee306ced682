// Helpers of report_tests: running a command with a time limit, and headless Chromium (the
// temporary directory per test case is tests/common/temp_dir.hpp's TempDir).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "run_command.hpp"
#include "temp_dir.hpp"

namespace rt {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using Result = mmca::test::CommandResult;

/// Runs a shell command (stdout captured, stderr to `err` or discarded).
inline Result sh(const std::string& cmd, const std::string& err = "/dev/null") {
  return mmca::test::run_command(cmd + " 2>" + err);
}

inline std::string mmca(const std::string& args) {
  return std::string(MMCA_EXE) + " " + args;
}

inline bool have_chromium() {
  return ::access("/usr/bin/chromium", X_OK) == 0;
}

/// Chromium headless with the flags a root container needs; bounded by `timeout` seconds.
inline std::string chromium(const fs::path& profile, int timeout) {
  return "timeout -k 5 " + std::to_string(timeout) +
         " /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
         "--no-first-run --disable-background-networking --disable-component-update "
         "--disable-sync --user-data-dir=" +
         profile.string() + " ";
}

}  // namespace rt
