// Helpers shared by the compiler tests: reading files, a reference evaluator for IR expressions
// (random_expr.hpp's tree walk, independent of the compiler's folding and of ir::CompiledExpr),
// running the mmca binary.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "mmca/ir/ir.hpp"
#include "random_expr.hpp"

namespace test {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::filesystem::path source_dir() {
  return MMCA_SOURCE_DIR;
}
inline std::filesystem::path scratch(const std::string& name) {
  auto p = std::filesystem::path(MMCA_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// Reference evaluation by a tree walk (tests/ir/random_expr.hpp's, the one reference evaluator
/// of the tests): x = variables, u = inputs, node = current node.
inline double eval(const mmca::ir::Expr& e, const std::vector<double>& x,
                   const std::vector<double>& u = {}, int node = -1) {
  return mmca::ir::test::tree_eval(e, x, u, node);
}

/// Visits every expression node.
template <class F>
void walk(const mmca::ir::Expr& e, F&& f) {
  f(e);
  for (const auto& a : e.args) walk(a, f);
}

struct Run {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs `mmca ARGS` (ARGS is shell text) with stdout and stderr captured.
inline Run run_mmca(const std::string& args, const std::string& env = "") {
  const auto dir = std::filesystem::path(MMCA_BINARY_DIR) / "test_scratch";
  std::filesystem::create_directories(dir);
  static int counter = 0;
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out = dir / ("out_" + tag), err = dir / ("err_" + tag);
  const std::string cmd = "cd '" + source_dir().string() + "' && env -u MMCA_PATH " + env + " '" +
                          MMCA_EXE + "' " + args + " > '" + out.string() + "' 2> '" + err.string() +
                          "'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace test
