// Operator table, construction helpers, printing and the flat (postfix) evaluator.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

#include "expr_ops.hpp"
#include "mmca/ir/expr.hpp"

namespace mmca::ir {
namespace {

struct OpInfo {
  Op op;
  const char* name;
  int arity;
};

// One row per Op, in enum order (checked below). Leaves and `neg` have word spellings so that
// every name is unique: "-" is subtraction, "neg" is negation.
constexpr OpInfo kOps[] = {
    {Op::Const, "const", 0},    {Op::Var, "var", 0},     {Op::Input, "input", 0},
    {Op::InNode, "in_node", 0}, {Op::Neg, "neg", 1},     {Op::Not, "NOT", 1},
    {Op::Add, "+", 2},          {Op::Sub, "-", 2},       {Op::Mul, "*", 2},
    {Op::Div, "/", 2},          {Op::Pow, "^", 2},       {Op::Lt, "<", 2},
    {Op::Le, "<=", 2},          {Op::Gt, ">", 2},        {Op::Ge, ">=", 2},
    {Op::Eq, "==", 2},          {Op::Ne, "!=", 2},       {Op::And, "AND", 2},
    {Op::Or, "OR", 2},          {Op::Sin, "sin", 1},     {Op::Cos, "cos", 1},
    {Op::Tan, "tan", 1},        {Op::Asin, "asin", 1},   {Op::Acos, "acos", 1},
    {Op::Atan, "atan", 1},      {Op::Atan2, "atan2", 2}, {Op::Exp, "exp", 1},
    {Op::Log, "log", 1},        {Op::Sqrt, "sqrt", 1},   {Op::Abs, "abs", 1},
    {Op::Min, "min", 2},        {Op::Max, "max", 2},
};
constexpr bool table_in_enum_order() {
  for (std::size_t i = 0; i < std::size(kOps); ++i)
    if (static_cast<std::size_t>(kOps[i].op) != i) return false;
  return true;
}
static_assert(table_in_enum_order(), "kOps must list every Op in declaration order");
static_assert(std::size(kOps) == static_cast<std::size_t>(Op::Max) + 1);

const OpInfo& info(Op op) {
  const auto i = static_cast<std::size_t>(op);
  if (i >= std::size(kOps)) throw std::invalid_argument("invalid Op value " + std::to_string(i));
  return kOps[i];
}

bool is_comparison(Op op) {
  return op >= Op::Lt && op <= Op::Ne;
}
bool is_function(Op op) {
  return op >= Op::Sin;
}

}  // namespace

const char* op_name(Op op) {
  return info(op).name;
}

std::optional<Op> op_from_name(const std::string& name) {
  for (const auto& row : kOps)
    if (name == row.name) return row.op;
  return std::nullopt;
}

int op_arity(Op op) {
  return info(op).arity;
}

bool op_is_nary(Op op) {
  return op == Op::Add || op == Op::Mul || op == Op::And || op == Op::Or || op == Op::Min ||
         op == Op::Max;
}

bool arity_fits(Op op, std::size_t n) {
  const auto arity = static_cast<std::size_t>(op_arity(op));
  return op_is_nary(op) ? n >= arity : n == arity;
}

int expr_depth(const Expr& e) {
  int deepest = 0;
  for (const auto& a : e.args) deepest = std::max(deepest, expr_depth(a));
  return deepest + 1;
}

// ---- construction ---------------------------------------------------------------------------

Expr make_const(double value, Dim dim, SourceLoc loc) {
  Expr e;
  e.op = Op::Const;
  e.value = value;
  e.dim = dim;
  e.loc = loc;
  return e;
}

Expr make_bool(bool value, SourceLoc loc) {
  Expr e = make_const(value ? 1.0 : 0.0, Dim::none(), loc);
  e.boolean = true;
  return e;
}

Expr make_var(int index, Dim dim, SourceLoc loc) {
  Expr e;
  e.op = Op::Var;
  e.index = index;
  e.dim = dim;
  e.loc = loc;
  return e;
}

Expr make_input(int index, Dim dim, SourceLoc loc) {
  Expr e = make_var(index, dim, loc);
  e.op = Op::Input;
  return e;
}

// The result's dimension follows from the arguments where it can (the caller may overwrite it):
// products (of all arguments) and quotients combine, Pow with a constant integer exponent
// multiplies, sums and min/max take the first argument's, predicates and transcendental functions
// are dimensionless (sqrt halves even exponents).
Expr make_op(Op op, std::vector<Expr> args, SourceLoc loc) {
  if (!arity_fits(op, args.size()))
    throw std::invalid_argument(std::string("operator '") + op_name(op) + "' takes " +
                                (op_is_nary(op) ? "at least " : "") + std::to_string(op_arity(op)) +
                                " arguments, got " + std::to_string(args.size()));
  if (op_is_nary(op) && args[0].op == op) {  // (a op b) op c = op(a, b, c): a left fold
    std::vector<Expr> flat = std::move(args[0].args);
    flat.insert(flat.end(), std::make_move_iterator(args.begin() + 1),
                std::make_move_iterator(args.end()));
    args = std::move(flat);
  }
  Expr e;
  e.op = op;
  e.loc = loc;
  switch (op) {
    case Op::Neg:
    case Op::Add:
    case Op::Sub:
    case Op::Abs:
    case Op::Min:
    case Op::Max:
      e.dim = args[0].dim;
      break;
    case Op::Mul:
      for (const auto& a : args) e.dim = e.dim * a.dim;
      break;
    case Op::Div:
      e.dim = args[0].dim / args[1].dim;
      break;
    case Op::Pow:
      if (args[1].op == Op::Const && std::nearbyint(args[1].value) == args[1].value &&
          std::abs(args[1].value) <= 64)
        e.dim = args[0].dim.pow(static_cast<int>(args[1].value));
      break;
    case Op::Sqrt: {
      Dim d = args[0].dim;
      bool even = true;
      for (auto x : d.exp) even = even && (x % 2 == 0);
      if (even) {
        for (auto& x : d.exp) x = static_cast<std::int8_t>(x / 2);
        e.dim = d;
      }
      break;
    }
    default:
      break;
  }
  e.boolean = op == Op::Not || op == Op::And || op == Op::Or || is_comparison(op);
  e.args = std::move(args);
  return e;
}

// ---- printing -------------------------------------------------------------------------------

namespace {

// Binding strength in the grammar of the language (higher binds tighter):
//   1 OR, 2 AND, 3 NOT, 4 comparison (non-associative), 5 + -, 6 * /, 7 unary minus,
//   8 ^ (base must be an atom, exponent a unary), 9 atoms (leaves, calls, parentheses).
int precedence(const Expr& e) {
  switch (e.op) {
    case Op::Or:
      return 1;
    case Op::And:
      return 2;
    case Op::Not:
      return 3;
    case Op::Add:
    case Op::Sub:
      return 5;
    case Op::Mul:
    case Op::Div:
      return 6;
    case Op::Neg:
      return 7;
    case Op::Pow:
      return 8;
    case Op::Const:
      // A negative number reads as a unary minus: "(-2)^x", "x - -2" is fine.
      return (!e.boolean && std::signbit(e.value)) ? 7 : 9;
    default:
      return is_comparison(e.op) ? 4 : 9;
  }
}

void append_number(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  std::array<char, 32> buf{};
  // Shortest representation that reads back to the same double.
  auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  (void)ec;
  out.append(buf.data(), ptr);
}

void append_name(std::string& out, std::span<const std::string> names, int index,
                 const char* fallback) {
  if (index >= 0 && static_cast<std::size_t>(index) < names.size()) {
    out += names[static_cast<std::size_t>(index)];
  } else {
    out += fallback;
    out += std::to_string(index);
  }
}

void print(std::string& out, const Expr& e, const ExprNames& names, int min_prec);

void print_child(std::string& out, const Expr& e, const ExprNames& names, int min_prec) {
  print(out, e, names, min_prec);
}

// A later argument of a sum that reads as a subtraction: a negation (the parser's `a - b` is
// +(a, neg(b))) or a negative number.
bool subtracted(const Expr& arg) {
  return (arg.op == Op::Neg && arg.args.size() == 1) ||
         (arg.op == Op::Const && !arg.boolean && std::signbit(arg.value) && !std::isnan(arg.value));
}

void print_subtracted(std::string& out, const Expr& arg, const ExprNames& names, int min_prec) {
  out += " - ";
  if (arg.op == Op::Neg)
    print_child(out, arg.args[0], names, min_prec);
  else
    append_number(out, -arg.value);
}

void print(std::string& out, const Expr& e, const ExprNames& names, int min_prec) {
  const int prec = precedence(e);
  const bool parens = prec < min_prec;
  if (parens) out += '(';
  switch (e.op) {
    case Op::Const:
      if (e.boolean)
        out += e.value != 0.0 ? "TRUE" : "FALSE";
      else
        append_number(out, e.value);
      break;
    case Op::Var:
      append_name(out, names.variables, e.index, "x#");
      break;
    case Op::Input:
      append_name(out, names.inputs, e.index, "u#");
      break;
    case Op::InNode:
      if (e.index == -1)
        out += "End";
      else
        append_name(out, names.nodes, e.index, "node#");
      break;
    case Op::Neg: {
      // "-2^x" could read as (-2)^x (a negative quantity is an atom): write "-(2^x)".
      const Expr& arg = e.args.at(0);
      const bool number_base = arg.op == Op::Pow && arg.args.size() == 2 &&
                               arg.args[0].op == Op::Const && !arg.args[0].boolean;
      out += '-';
      print_child(out, arg, names, number_base ? 10 : 8);
      break;
    }
    case Op::Not:
      out += "NOT ";
      print_child(out, e.args.at(0), names, 4);
      break;
    default: {
      if (is_function(e.op)) {
        out += op_name(e.op);
        out += '(';
        for (std::size_t i = 0; i < e.args.size(); ++i) {
          if (i) out += ", ";
          print_child(out, e.args[i], names, 0);
        }
        out += ')';
        break;
      }
      // binary infix: left-associative except ^ (right-associative, atom base) and the
      // comparisons (non-associative: both sides are sums).
      int left = prec;
      int right = prec + 1;
      if (e.op == Op::Pow) {
        left = 9;
        right = 7;
      } else if (is_comparison(e.op)) {
        left = 5;
        right = 5;
      } else if (e.op == Op::Mul || e.op == Op::Div) {
        right = 7;
      } else if (e.op == Op::Add || e.op == Op::Sub) {
        right = 6;
      }
      print_child(out, e.args.at(0), names, left);
      for (std::size_t i = 1; i < std::max<std::size_t>(2, e.args.size()); ++i) {
        const Expr& arg = e.args.at(i);
        if (e.op == Op::Pow) {
          out += '^';
        } else if (e.op == Op::Add && subtracted(arg)) {
          print_subtracted(out, arg, names, right);
          continue;
        } else {
          out += ' ';
          out += op_name(e.op);
          out += ' ';
        }
        print_child(out, arg, names, right);
      }
      break;
    }
  }
  if (parens) out += ')';
}

}  // namespace

std::string to_string(const Expr& e, const ExprNames& names) {
  std::string out;
  print(out, e, names, 0);
  return out;
}

// ---- compiled (postfix) evaluation --------------------------------------------------------

namespace {

// A binary operator whose right (or left) operand is a constant carries it as an immediate
// (expr_ops.hpp: "abs(ex) <= 0.005" is var, abs, <=imm instead of var, abs, const, <=).
using detail::kImmLeft;
using detail::kImmRight;
static_assert(static_cast<unsigned>(Op::Max) < kImmRight);

// Emits the postfix code of `e`; `depth` is the stack height before `e` is evaluated. Only the
// leaves push, so the deepest stack is the deepest leaf's height + 1. An n-ary node is its left
// fold: a0, a1, op, a2, op, ... (two stack slots whatever its length; recursion over depth only).
template <class Instr>
void emit(const Expr& e, std::vector<Instr>& code, std::size_t depth, std::size_t& max_depth,
          int& num_vars, int& num_inputs) {
  if (!arity_fits(e.op, e.args.size()))
    throw std::invalid_argument(std::string("CompiledExpr: operator '") + op_name(e.op) + "' has " +
                                std::to_string(e.args.size()) + " arguments, expected " +
                                (op_is_nary(e.op) ? "at least " : "") +
                                std::to_string(op_arity(e.op)));
  if (e.op == Op::Var || e.op == Op::Input) {
    if (e.index < 0)
      throw std::invalid_argument(std::string("CompiledExpr: ") + op_name(e.op) +
                                  " leaf with negative index " + std::to_string(e.index));
    int& n = e.op == Op::Var ? num_vars : num_inputs;
    n = std::max(n, e.index + 1);
  }
  const auto imm = [&](unsigned base, double value) {
    code.push_back(Instr{static_cast<Op>(base + static_cast<unsigned>(e.op)), e.index, value});
  };
  switch (e.args.size()) {
    case 0:
      code.push_back(Instr{e.op, e.index, e.value});
      max_depth = std::max(max_depth, depth + 1);
      return;
    case 1:
      emit(e.args[0], code, depth, max_depth, num_vars, num_inputs);
      code.push_back(Instr{e.op, e.index, e.value});
      return;
    default:
      break;
  }
  // A constant operand rides along as an immediate, saving a push and a dispatch.
  std::size_t next = 1;
  if (e.args[0].op == Op::Const && e.args[1].op != Op::Const) {
    emit(e.args[1], code, depth, max_depth, num_vars, num_inputs);
    imm(kImmLeft, e.args[0].value);
    next = 2;
  } else {
    emit(e.args[0], code, depth, max_depth, num_vars, num_inputs);
  }
  for (std::size_t i = next; i < e.args.size(); ++i) {
    if (e.args[i].op == Op::Const) {
      imm(kImmRight, e.args[i].value);
    } else {
      emit(e.args[i], code, depth + 1, max_depth, num_vars, num_inputs);
      code.push_back(Instr{e.op, e.index, e.value});
    }
  }
}

}  // namespace

CompiledExpr::CompiledExpr(const Expr& e) {
  emit(e, code_, 0, max_depth_, num_vars_, num_inputs_);
  if (max_depth_ > kLocalStack) stack_.assign(max_depth_, 0.0);
}

double CompiledExpr::eval(const EvalPoint& at) const {
  if (code_.empty()) throw std::logic_error("CompiledExpr::eval on an empty program");
  if (at.x.size() < static_cast<std::size_t>(num_vars_) ||
      at.u.size() < static_cast<std::size_t>(num_inputs_))
    throw std::invalid_argument("CompiledExpr::eval: expression uses " + std::to_string(num_vars_) +
                                " variables and " + std::to_string(num_inputs_) +
                                " inputs, point has " + std::to_string(at.x.size()) + " and " +
                                std::to_string(at.u.size()));
  std::array<double, kLocalStack> local;
  double* const base = max_depth_ <= kLocalStack ? local.data() : stack_.data();
  double* sp = base;  // one past the top of the stack
  const double* x = at.x.data();
  const double* u = at.u.data();
  // The operators' arithmetic: expr_ops.hpp (shared with ExprBlock, bit for bit).
  for (const Instr& in : code_) {
    switch (static_cast<unsigned>(in.op)) {
      case static_cast<unsigned>(Op::Const):
        *sp++ = in.value;
        break;
      case static_cast<unsigned>(Op::Var):
        *sp++ = x[in.index];
        break;
      case static_cast<unsigned>(Op::Input):
        *sp++ = u[in.index];
        break;
      case static_cast<unsigned>(Op::InNode):
        *sp++ = at.node == in.index ? 1.0 : 0.0;
        break;
#define MMCA_UNARY(OP, EXPR)            \
  case static_cast<unsigned>(Op::OP): { \
    const double v = sp[-1];            \
    sp[-1] = (EXPR);                    \
    break;                              \
  }
#define MMCA_BINARY(OP, EXPR)                       \
  case static_cast<unsigned>(Op::OP): {             \
    const double b = *--sp;                         \
    const double a = sp[-1];                        \
    sp[-1] = (EXPR);                                \
    break;                                          \
  }                                                 \
  case kImmRight + static_cast<unsigned>(Op::OP): { \
    const double a = sp[-1];                        \
    const double b = in.value;                      \
    sp[-1] = (EXPR);                                \
    break;                                          \
  }                                                 \
  case kImmLeft + static_cast<unsigned>(Op::OP): {  \
    const double a = in.value;                      \
    const double b = sp[-1];                        \
    sp[-1] = (EXPR);                                \
    break;                                          \
  }
        MMCA_IR_UNARY_OPS(MMCA_UNARY)
        MMCA_IR_BINARY_OPS(MMCA_BINARY)
#undef MMCA_BINARY
#undef MMCA_UNARY
      default:  // not produced by emit()
        break;
    }
  }
  return base[0];
}

}  // namespace mmca::ir
