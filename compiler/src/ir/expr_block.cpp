// ExprBlock (expr_block.hpp): several trees as one straight-line register program with value
// numbering. The instruction selection follows CompiledExpr's emit() (expr.cpp): an n-ary node
// is its left fold, a constant operand rides along as an immediate; the few rewritings (fold())
// are identities of IEEE 754, so every output is the value CompiledExpr computes, bit for bit.
#include "mmca/ir/expr_block.hpp"

#include <algorithm>
#include <bit>
#include <iterator>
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

// ExprBlock's own opcodes: the handlers of eval() numbered densely (Const, InNode, the unary
// operators, each binary operator with two registers, an immediate right and an immediate left,
// and End, the sentinel after the last instruction), the index into eval()'s table of handlers.
enum Handler : std::uint8_t {
  kHConst,
  kHInNode,
#define MMCA_UNARY(OP, EXPR) kH##OP,
#define MMCA_BINARY(OP, EXPR) kH##OP, kH##OP##ImmRight, kH##OP##ImmLeft,
  MMCA_IR_UNARY_OPS(MMCA_UNARY) MMCA_IR_BINARY_OPS(MMCA_BINARY)
#undef MMCA_BINARY
#undef MMCA_UNARY
      kHEnd,
  kHandlers
};

// The handler of a builder opcode (an Op, or an Op + kImmRight / kImmLeft).
std::uint8_t handler_of(unsigned op) {
  switch (op) {
    case static_cast<unsigned>(Op::Const):
      return kHConst;
    case static_cast<unsigned>(Op::InNode):
      return kHInNode;
#define MMCA_UNARY(OP, EXPR)          \
  case static_cast<unsigned>(Op::OP): \
    return kH##OP;
#define MMCA_BINARY(OP, EXPR)                     \
  case static_cast<unsigned>(Op::OP):             \
    return kH##OP;                                \
  case kImmRight + static_cast<unsigned>(Op::OP): \
    return kH##OP##ImmRight;                      \
  case kImmLeft + static_cast<unsigned>(Op::OP):  \
    return kH##OP##ImmLeft;
      MMCA_IR_UNARY_OPS(MMCA_UNARY)
      MMCA_IR_BINARY_OPS(MMCA_BINARY)
#undef MMCA_BINARY
#undef MMCA_UNARY
    default:
      throw std::logic_error("ExprBlock: no handler for opcode " + std::to_string(op));
  }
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
  for (auto& in : code_) in.op = handler_of(in.op);
  code_.push_back({kHEnd, 0, {}});  // eval() stops there: no bound check per instruction
}

void ExprBlock::throw_sizes(const EvalPoint& at, std::size_t out, std::size_t scratch) const {
  throw std::invalid_argument(
      "ExprBlock::eval: the block uses " + std::to_string(num_vars_) + " variables, " +
      std::to_string(num_inputs_) + " inputs, " + std::to_string(out_.size()) + " outputs and " +
      std::to_string(scratch_size()) + " registers; given " + std::to_string(at.x.size()) + ", " +
      std::to_string(at.u.size()) + ", " + std::to_string(out) + " and " + std::to_string(scratch));
}

// GCC would merge the handlers' identical tails back into one dispatch (cross-jumping).
#if defined(__GNUC__) && !defined(__clang__)
#define MMCA_THREADED __attribute__((optimize("no-crossjumping")))
#else
#define MMCA_THREADED
#endif
MMCA_THREADED void ExprBlock::eval(const EvalPoint& at, std::span<double> out,
                                   std::span<double> scratch) const {
  if (at.x.size() < static_cast<std::size_t>(num_vars_) ||
      at.u.size() < static_cast<std::size_t>(num_inputs_) || out.size() < out_.size() ||
      scratch.size() < nregs_)
    throw_sizes(at, out.size(), scratch.size());
  double* const r = scratch.data();
  // the leaves into the first registers (a loop: a call of memcpy costs more for a few doubles)
  const double *x = at.x.data(), *u = at.u.data();
  for (int i = 0; i < num_vars_; ++i) r[i] = x[i];
  for (int i = 0; i < num_inputs_; ++i) r[num_vars_ + i] = u[i];
  if (code_.empty()) return;  // a default-constructed block: no outputs
  double* dst = r + first_;
  // Threaded dispatch (labels as values, a GNU extension that GCC and Clang have): every handler
  // ends in its own jump to the next, five instructions, and the sentinel End leaves the loop.
  // Through a switch in a loop an operation cost 13 instructions, 4 of them its own.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
  static const void* const kLabels[] = {
      &&h_const,
      &&h_in_node,
#define MMCA_UNARY(OP, EXPR) &&h_##OP,
#define MMCA_BINARY(OP, EXPR) &&h_##OP, &&h_##OP##_imm_right, &&h_##OP##_imm_left,
      MMCA_IR_UNARY_OPS(MMCA_UNARY) MMCA_IR_BINARY_OPS(MMCA_BINARY)
#undef MMCA_BINARY
#undef MMCA_UNARY
          && h_end,
  };
  static_assert(std::size(kLabels) == kHandlers);
  const Instr* in = code_.data();
#define MMCA_NEXT \
  ++dst;          \
  ++in;           \
  goto* kLabels[in->op]
  goto* kLabels[in->op];
h_const:
  *dst = in->value;
  MMCA_NEXT;
h_in_node:
  *dst = at.node == static_cast<int>(in->a) ? 1.0 : 0.0;
  MMCA_NEXT;
#define MMCA_UNARY(OP, EXPR)   \
  h_##OP : {                   \
    const double v = r[in->a]; \
    *dst = (EXPR);             \
  }                            \
  MMCA_NEXT;
#define MMCA_BINARY(OP, EXPR)   \
  h_##OP : {                    \
    const double a = r[in->a];  \
    const double b = r[in->b];  \
    *dst = (EXPR);              \
  }                             \
  MMCA_NEXT;                    \
  h_##OP##_imm_right : {        \
    const double a = r[in->a];  \
    const double b = in->value; \
    *dst = (EXPR);              \
  }                             \
  MMCA_NEXT;                    \
  h_##OP##_imm_left : {         \
    const double a = in->value; \
    const double b = r[in->a];  \
    *dst = (EXPR);              \
  }                             \
  MMCA_NEXT;
  MMCA_IR_UNARY_OPS(MMCA_UNARY)
  MMCA_IR_BINARY_OPS(MMCA_BINARY)
#undef MMCA_BINARY
#undef MMCA_UNARY
#undef MMCA_NEXT
#pragma GCC diagnostic pop
h_end:
  for (std::size_t i = 0; i < out_.size(); ++i) out[i] = r[out_[i]];
}

}  // namespace mmca::ir
