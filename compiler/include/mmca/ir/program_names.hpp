// The printable names of a whole program, gathered once, for passes that print expressions of
// many nodes. Program::names(node) re-reads every variable and node name on each call, so that a
// rename made since the last call is seen; a pass that called it once per node was O(nodes^2) on
// a long chain. A ProgramNames is a snapshot instead: one walk over the program, then any node's
// names in O(1).
#pragma once

#include <string>
#include <vector>

#include "mmca/ir/expr.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::ir {

class ProgramNames {
 public:
  explicit ProgramNames(const Program& program);

  // The spans point into this object: they stay valid while it lives (a move keeps them), so
  // a temporary's are refused.

  /// The variable and node names (no inputs: expressions outside any node).
  ExprNames all() const&;
  ExprNames all() const&& = delete;
  /// The names for expressions of node `node`: all() with that node's inputs; -1 (no node),
  /// all(), as Program::names(-1). Throws std::out_of_range for another index outside the
  /// program.
  ExprNames of(int node) const&;
  ExprNames of(int node) const&& = delete;

 private:
  std::vector<std::string> variables_;
  std::vector<std::string> nodes_;
  std::vector<std::vector<std::string>> inputs_;  // per node
};

}  // namespace mmca::ir
