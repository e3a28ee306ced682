// ExprBlock (expr_block.hpp): several trees as one straight-line register program with value
// numbering. The instruction selection follows CompiledExpr's emit() (expr.cpp): an n-ary node
// is its left fold, a constant operand rides along as an immediate; the few rewritings (fold())
// are identities of IEEE 754, so every output is the value CompiledExpr computes, bit for bit.
#include "mmca/ir/expr_block.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

#include "expr_ops.hpp"

namespace mmca::ir {

namespace {
using detail::kImmLeft;
using detail::kImmRight;

// The largest variable and input index used by e, plus one (the leading registers).
void leaf_counts(const Expr& e, int& nv, int& nu) {
  if (e.op == Op::Var || e.op == Op::Input) {
    if (e.index < 0)
      throw std::invalid_argument(std::string("ExprBlock: ") + op_name(e.op) +
                                  " leaf with negative index " + std::to_string(e.index));
    int& n = e.op == Op::Var ? nv : nu;
    n = std::max(n, e.index + 1);
  }
  for (const auto& a : e.args) leaf_counts(a, nv, nu);
}

bool commutes(Op op) {  // a + b and a·b are b + a and b·a exactly (IEEE 754)
  return op == Op::Add || op == Op::Mul;
}

// Instr: ExprBlock's {op, a, b, value}.
template <class Instr>
class Builder {
 public:
  Builder(std::uint32_t nv, std::uint32_t first, std::vector<Instr>& code)
      : code_(code), nv_(nv), first_(first) {}

  std::uint32_t emit(const Expr& e) {
    check(e);
    if (e.args.empty()) return leaf(e);
    if (e.op == Op::Neg) {
      const Expr& x = e.args[0];
      check(x);
      if (x.op == Op::Const) return constant(-x.value);
      if (x.op == Op::Mul && has_const(x)) return fold(x, true);
    }
    if (e.args.size() == 1) return add(static_cast<unsigned>(e.op), emit(e.args[0]), 0, 0.0);
    return fold(e, false);
  }

 private:
  static void check(const Expr& e) {
    if (!arity_fits(e.op, e.args.size()))
      throw std::invalid_argument(std::string("ExprBlock: operator '") + op_name(e.op) + "' has " +
                                  std::to_string(e.args.size()) + " arguments");
  }
  static bool has_const(const Expr& e) {
    return std::any_of(e.args.begin(), e.args.end(),
                       [](const Expr& a) { return a.op == Op::Const; });
  }
  // −x with x not a constant (a + (−x) is then a − x)
  static bool negated(const Expr& e) {
    return e.op == Op::Neg && e.args.size() == 1 && e.args[0].op != Op::Const;
  }

  // An operator node as its left fold. Exact identities of IEEE 754 (round to nearest is
  // symmetric, x − y is x + (−y)) save instructions without changing a bit:
  //  - c op x with + or · is x op c (one entry of the table for both);
  //  - a + (−x) is a − x, and (−x) + b is b − x;
  //  - negate (a Mul under a Neg): the first constant enters with its sign flipped,
  //    −(p·c·q) = p·(−c)·q.
  std::uint32_t fold(const Expr& e, bool negate) {
    const auto op = static_cast<unsigned>(e.op);
    const auto sub = static_cast<unsigned>(Op::Sub);
    const auto value = [&](const Expr& c) {
      const double v = negate ? -c.value : c.value;
      negate = false;
      return v;
    };
    std::size_t next = 2;
    std::uint32_t acc = 0;
    const Expr &a0 = e.args[0], &a1 = e.args[1];
    if (e.op == Op::Add && negated(a0) && a1.op != Op::Const && !negated(a1)) {
      check(a0);
      acc = add(sub, emit(a1), emit(a0.args[0]), 0.0);
    } else if (a0.op == Op::Const && a1.op != Op::Const) {
      acc = add((commutes(e.op) ? kImmRight : kImmLeft) + op, emit(a1), 0, value(a0));
    } else {
      acc = a0.op == Op::Const ? constant(value(a0)) : emit(a0);
      next = 1;
    }
    for (std::size_t i = next; i < e.args.size(); ++i) {
      const Expr& ai = e.args[i];
      if (ai.op == Op::Const) {
        acc = add(kImmRight + op, acc, 0, value(ai));
      } else if (e.op == Op::Add && negated(ai)) {
        check(ai);
        acc = add(sub, acc, emit(ai.args[0]), 0.0);
      } else {
        std::uint32_t b = emit(ai);
        if (commutes(e.op) && b < acc) std::swap(acc, b);
        acc = add(op, acc, b, 0.0);
      }
    }
    return acc;
  }

  std::uint32_t constant(double v) { return add(static_cast<unsigned>(Op::Const), 0, 0, v); }

  std::uint32_t leaf(const Expr& e) {
    switch (e.op) {
      case Op::Var:
        return static_cast<std::uint32_t>(e.index);
      case Op::Input:
        return nv_ + static_cast<std::uint32_t>(e.index);
      case Op::InNode:
        return add(static_cast<unsigned>(Op::InNode), static_cast<std::uint32_t>(e.index), 0, 0.0);
      default:
        return constant(e.value);
    }
  }

  // The register of (op, a, b, value): an earlier one with the same key, or a new instruction.
  // The immediate is compared by its bits (0 and −0 are different constants).
  std::uint32_t add(unsigned op, std::uint32_t a, std::uint32_t b, double value) {
    const auto key = std::tuple{op, a, b, std::bit_cast<std::uint64_t>(value)};
    const auto [it, fresh] = seen_.try_emplace(key, first_ + code_.size());
    if (fresh) {
      Instr in{static_cast<std::uint8_t>(op), a, {}};
      if (op >= kImmRight || op == static_cast<unsigned>(Op::Const))
        in.value = value;
      else
        in.b = b;  // a register (unary operators and InNode: unused)
      code_.push_back(in);
    }
    return static_cast<std::uint32_t>(it->second);
  }

  std::vector<Instr>& code_;
  std::uint32_t nv_, first_;
  std::map<std::tuple<unsigned, std::uint32_t, std::uint32_t, std::uint64_t>, std::size_t> seen_;
};
}  // namespace

ExprBlock::ExprBlock(std::span<const Expr> outputs) {
  for (const auto& e : outputs) leaf_counts(e, num_vars_, num_inputs_);
  first_ = static_cast<std::uint32_t>(num_vars_ + num_inputs_);
  Builder<Instr> b(static_cast<std::uint32_t>(num_vars_), first_, code_);
  for (const auto& e : outputs) out_.push_back(b.emit(e));
  nregs_ = first_ + code_.size();
}

void ExprBlock::throw_sizes(const EvalPoint& at, std::size_t out, std::size_t scratch) const {
  throw std::invalid_argument(
      "ExprBlock::eval: the block uses " + std::to_string(num_vars_) + " variables, " +
      std::to_string(num_inputs_) + " inputs, " + std::to_string(out_.size()) + " outputs and " +
      std::to_string(scratch_size()) + " registers; given " + std::to_string(at.x.size()) + ", " +
      std::to_string(at.u.size()) + ", " + std::to_string(out) + " and " + std::to_string(scratch));
}

void ExprBlock::eval(const EvalPoint& at, std::span<double> out, std::span<double> scratch) const {
  if (at.x.size() < static_cast<std::size_t>(num_vars_) ||
      at.u.size() < static_cast<std::size_t>(num_inputs_) || out.size() < out_.size() ||
      scratch.size() < nregs_)
    throw_sizes(at, out.size(), scratch.size());
  double* const r = scratch.data();
  // the leaves into the first registers (a loop: a call of memcpy costs more for a few doubles)
  const double *x = at.x.data(), *u = at.u.data();
  for (int i = 0; i < num_vars_; ++i) r[i] = x[i];
  for (int i = 0; i < num_inputs_; ++i) r[num_vars_ + i] = u[i];
  double* dst = r + first_;
  for (const Instr& in : code_) {
    switch (in.op) {  // every opcode the builder emits has its case
      case static_cast<unsigned>(Op::Const):
        *dst = in.value;
        break;
      case static_cast<unsigned>(Op::InNode):
        *dst = at.node == static_cast<int>(in.a) ? 1.0 : 0.0;
        break;
#define MMCA_UNARY(OP, EXPR)            \
  case static_cast<unsigned>(Op::OP): { \
    const double v = r[in.a];           \
    *dst = (EXPR);                      \
    break;                              \
  }
#define MMCA_BINARY(OP, EXPR)                       \
  case static_cast<unsigned>(Op::OP): {             \
    const double a = r[in.a];                       \
    const double b = r[in.b];                       \
    *dst = (EXPR);                                  \
    break;                                          \
  }                                                 \
  case kImmRight + static_cast<unsigned>(Op::OP): { \
    const double a = r[in.a];                       \
    const double b = in.value;                      \
    *dst = (EXPR);                                  \
    break;                                          \
  }                                                 \
  case kImmLeft + static_cast<unsigned>(Op::OP): {  \
    const double a = in.value;                      \
    const double b = r[in.a];                       \
    *dst = (EXPR);                                  \
    break;                                          \
  }
        MMCA_IR_UNARY_OPS(MMCA_UNARY)
        MMCA_IR_BINARY_OPS(MMCA_BINARY)
#undef MMCA_BINARY
#undef MMCA_UNARY
      default:
        __builtin_unreachable();
    }
    ++dst;
  }
  for (std::size_t i = 0; i < out_.size(); ++i) out[i] = r[out_[i]];
}

}  // namespace mmca::ir
