// Runs a shell command for the end-to-end tests: its stdout captured, its exit status decoded.
// stderr is whatever the command line redirects it to (each caller names its own file: ctest -j
// runs test cases as parallel processes, so a shared stderr file would race).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace mmca::test {

struct CommandResult {
  int code = -1;    // the exit status; -1 when the command could not run or died on a signal
  std::string out;  // everything it wrote to stdout
};

/// `cmd` through /bin/sh (popen(3)).
inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace mmca::test
