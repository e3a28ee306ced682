// Helpers shared by the compiler tests: reading files, a reference evaluator for IR expressions
// (a plain tree walk, independent of the compiler's folding and of ir::CompiledExpr), running the
// mmca binary.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "mmca/ir/ir.hpp"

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

/// Reference evaluation by a tree walk: x = variables, u = inputs, node = current node.
inline double eval(const mmca::ir::Expr& e, const std::vector<double>& x,
                   const std::vector<double>& u = {}, int node = -1) {
  using mmca::ir::Op;
  auto a = [&](std::size_t i) { return eval(e.args.at(i), x, u, node); };
  // n-ary + * AND OR min max: the left fold over all arguments
  auto fold = [&](auto step) {
    double v = a(0);
    for (std::size_t i = 1; i < e.args.size(); ++i) v = step(v, a(i));
    return v;
  };
  switch (e.op) {
    case Op::Const:
      return e.value;
    case Op::Var:
      return x.at(static_cast<std::size_t>(e.index));
    case Op::Input:
      return u.at(static_cast<std::size_t>(e.index));
    case Op::InNode:
      return node == e.index ? 1.0 : 0.0;
    case Op::Neg:
      return -a(0);
    case Op::Not:
      return a(0) == 0.0;
    case Op::Add:
      return fold([](double p, double q) { return p + q; });
    case Op::Sub:
      return a(0) - a(1);
    case Op::Mul:
      return fold([](double p, double q) { return p * q; });
    case Op::Div:
      return a(0) / a(1);
    case Op::Pow:
      return std::pow(a(0), a(1));
    case Op::Lt:
      return a(0) < a(1);
    case Op::Le:
      return a(0) <= a(1);
    case Op::Gt:
      return a(0) > a(1);
    case Op::Ge:
      return a(0) >= a(1);
    case Op::Eq:
      return a(0) == a(1);
    case Op::Ne:
      return a(0) != a(1);
    case Op::And:
      return fold([](double p, double q) { return p != 0.0 && q != 0.0 ? 1.0 : 0.0; });
    case Op::Or:
      return fold([](double p, double q) { return p != 0.0 || q != 0.0 ? 1.0 : 0.0; });
    case Op::Sin:
      return std::sin(a(0));
    case Op::Cos:
      return std::cos(a(0));
    case Op::Tan:
      return std::tan(a(0));
    case Op::Asin:
      return std::asin(a(0));
    case Op::Acos:
      return std::acos(a(0));
    case Op::Atan:
      return std::atan(a(0));
    case Op::Atan2:
      return std::atan2(a(0), a(1));
    case Op::Exp:
      return std::exp(a(0));
    case Op::Log:
      return std::log(a(0));
    case Op::Sqrt:
      return std::sqrt(a(0));
    case Op::Abs:
      return std::abs(a(0));
    case Op::Min:
      return fold([](double p, double q) { return std::min(p, q); });
    case Op::Max:
      return fold([](double p, double q) { return std::max(p, q); });
  }
  throw std::logic_error("unknown op");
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
