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

  /// The variable and node names (no inputs: expressions outside any node).
  ExprNames all() const;
  /// The names for expressions of node `node`: all() with that node's inputs. Throws
  /// std::out_of_range for an index outside the program.
  ExprNames of(int node) const;

  // The spans point into this object: they stay valid while it lives (a move keeps them).

 private:
  std::vector<std::string> variables_;
  std::vector<std::string> nodes_;
  std::vector<std::vector<std::string>> inputs_;  // per node
};

}  // namespace mmca::ir
