// Several expressions evaluated in one pass (the flows of a node, the entries of its Jacobian).
//
// ExprBlock compiles a list of trees into one straight-line program over registers by value
// numbering: an operation whose operator, operands and immediate were seen before reuses that
// register, so a subexpression shared by several outputs (K2·y2·y3 in two of Robertson's flows,
// a product that appears in a flow and in its derivatives) is computed once. The variables and
// inputs are the first registers (copied in at entry, no load instructions); every other
// instruction writes the next register.
//
// Each output is bit for bit CompiledExpr(output).eval(at): the same operations in the same order
// (n-ary operators as their left fold, expr_ops.hpp's arithmetic). The only rewriting is that of
// a + b as b + a and a·b as b·a, which IEEE 754 defines to be the same value.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "mmca/ir/expr.hpp"

namespace mmca::ir {

class ExprBlock {
 public:
  ExprBlock() = default;
  /// Throws std::invalid_argument on a malformed tree (as CompiledExpr does).
  explicit ExprBlock(std::span<const Expr> outputs);

  /// out[i] = outputs[i] at `at`. `scratch` holds scratch_size() doubles of the caller's, so eval
  /// neither allocates nor shares state (thread-safe). Throws std::invalid_argument when `at` has
  /// fewer variables or inputs than the expressions use, or out / scratch are too short.
  void eval(const EvalPoint& at, std::span<double> out, std::span<double> scratch) const;

  std::size_t outputs() const { return out_.size(); }
  /// Number of instructions (the distinct operations of all outputs together).
  std::size_t size() const { return code_.empty() ? 0 : code_.size() - 1; }
  std::size_t scratch_size() const { return nregs_; }
  int num_vars() const { return num_vars_; }
  int num_inputs() const { return num_inputs_; }

 private:
  [[noreturn]] void throw_sizes(const EvalPoint& at, std::size_t out, std::size_t scratch) const;
  struct Instr {      // 16 bytes
    std::uint8_t op;  // eval()'s handler (expr_block.cpp: Handler)
    std::uint32_t a;  // the first operand's register (InNode: the node)
    union {
      std::uint32_t b;  // the second operand's register
      double value;     // Const, the immediate
    };
  };
  std::vector<Instr> code_;         // instruction i writes register first_ + i; then End
  std::vector<std::uint32_t> out_;  // the register of each output
  std::uint32_t first_ = 0;         // num_vars_ + num_inputs_
  std::size_t nregs_ = 0;           // first_ + code_.size()
  int num_vars_ = 0;
  int num_inputs_ = 0;
};

}  // namespace mmca::ir
