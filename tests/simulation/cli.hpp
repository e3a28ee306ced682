// Running `mmca` from the simulation tests: each call in its own temporary directory.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace mmca::simulation::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh directory under the build tree, removed with the object.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    static int counter = 0;
    path = std::filesystem::path(MMCA_BINARY_DIR) / "test_scratch" /
           ("simulation_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

struct Run {
  int exit_code = -1;
  std::string out, err;
};

/// `mmca ARGS` (shell text) run from the source directory, with `prefix` before it (env, mpirun).
inline Run run_mmca(const TempDir& dir, const std::string& args, const std::string& prefix = "") {
  const std::string out = dir / "stdout", err = dir / "stderr";
  const std::string cmd = "cd '" + std::string(MMCA_SOURCE_DIR) + "' && env -u MMCA_PATH " +
                          prefix + " '" + MMCA_EXE + "' " + args + " > '" + out + "' 2> '" + err +
                          "'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace mmca::simulation::test
