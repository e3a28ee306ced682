// Constant folding of lowered expressions, and the instantiation of a primitive's templates
// with its parameters' values (which folds what became constant).
#include <cmath>

#include "internal.hpp"

namespace mmca::compiler::detail {

using ir::Op;

namespace {

bool is_placeholder(const ir::Expr& e) {
  return e.op == Op::Const && e.index >= 0;
}

// The value of `op` applied to constant arguments (the first two; `first`, if given, replaces
// the first argument's value: one step of an n-ary left fold).
double apply_op(Op op, const std::vector<ir::Expr>& a, std::optional<double> first = {}) {
  auto v = [&](std::size_t i) { return i == 0 && first ? *first : a[i].value; };
  switch (op) {
    case Op::Neg:
      return -v(0);
    case Op::Not:
      return v(0) != 0.0 ? 0.0 : 1.0;
    case Op::Add:
      return v(0) + v(1);
    case Op::Sub:
      return v(0) - v(1);
    case Op::Mul:
      return v(0) * v(1);
    case Op::Div:
      return v(0) / v(1);
    case Op::Pow:
      return std::pow(v(0), v(1));
    case Op::Lt:
      return v(0) < v(1);
    case Op::Le:
      return v(0) <= v(1);
    case Op::Gt:
      return v(0) > v(1);
    case Op::Ge:
      return v(0) >= v(1);
    case Op::Eq:
      return v(0) == v(1);
    case Op::Ne:
      return v(0) != v(1);
    case Op::And:
      return (v(0) != 0.0 && v(1) != 0.0) ? 1.0 : 0.0;
    case Op::Or:
      return (v(0) != 0.0 || v(1) != 0.0) ? 1.0 : 0.0;
    case Op::Sin:
      return std::sin(v(0));
    case Op::Cos:
      return std::cos(v(0));
    case Op::Tan:
      return std::tan(v(0));
    case Op::Asin:
      return std::asin(v(0));
    case Op::Acos:
      return std::acos(v(0));
    case Op::Atan:
      return std::atan(v(0));
    case Op::Atan2:
      return std::atan2(v(0), v(1));
    case Op::Exp:
      return std::exp(v(0));
    case Op::Log:
      return std::log(v(0));
    case Op::Sqrt:
      return std::sqrt(v(0));
    case Op::Abs:
      return std::abs(v(0));
    case Op::Min:
      return std::min(v(0), v(1));
    case Op::Max:
      return std::max(v(0), v(1));
    default:
      return std::nan("");
  }
}

// An n-ary node's leading run of constants is the first steps of its left fold: folded into
// one constant (1 + 2 + x is 3 + x; x + 1 + 2 stays, as (x + 1) + 2 always did).
void fold_leading(ir::Expr& e) {
  std::size_t lead = 0;
  while (lead < e.args.size() && is_plain_const(e.args[lead])) ++lead;
  if (lead < 2 || lead == e.args.size()) return;
  double value = e.args[0].value;
  for (std::size_t i = 1; i < lead; ++i) value = apply_op(e.op, {e.args[0], e.args[i]}, value);
  if (!std::isfinite(value)) return;
  ir::Dim dim = e.args[0].dim;
  for (std::size_t i = 1; i < lead && e.op == Op::Mul; ++i) dim = dim * e.args[i].dim;
  e.args.erase(e.args.begin() + 1, e.args.begin() + static_cast<std::ptrdiff_t>(lead));
  e.args[0].value = value;
  e.args[0].dim = dim;
}

}  // namespace

bool is_plain_const(const ir::Expr& e) {
  return e.op == Op::Const && e.index < 0;
}

// Folds one node whose arguments are already folded.
void fold_node(ir::Expr& e) {
  if (e.args.empty()) return;
  for (const auto& a : e.args)
    if (!is_plain_const(a)) return fold_leading(e);
  double value = apply_op(e.op, e.args);
  for (std::size_t i = 2; i < e.args.size(); ++i)  // the rest of an n-ary left fold
    value = apply_op(e.op, {e.args[0], e.args[i]}, value);
  if (!std::isfinite(value)) return;  // 1/0 stays as written: the analyses report it
  e.op = Op::Const;
  e.value = value;
  e.index = -1;
  e.args.clear();
}

void fold_constants(ir::Expr& e) {
  for (auto& a : e.args) fold_constants(a);
  fold_node(e);
}

ir::Expr instantiate(const ir::Expr& tmpl, const std::vector<double>& param_si,
                     const std::vector<int>& var_map, const std::vector<char>& slots) {
  ir::Expr e;
  e.op = tmpl.op;
  e.value = tmpl.value;
  e.index = tmpl.index;
  e.boolean = tmpl.boolean;
  e.dim = tmpl.dim;
  e.loc = tmpl.loc;
  if (is_placeholder(tmpl)) {
    const auto i = static_cast<std::size_t>(tmpl.index);
    e.value = param_si[i];
    if (i >= slots.size() || slots[i] == 0) e.index = -1;  // a slot keeps its index: not folded
    return e;
  }
  if (tmpl.op == Op::Var) e.index = var_map[static_cast<std::size_t>(tmpl.index)];
  if (!tmpl.args.empty()) {
    e.args.reserve(tmpl.args.size());
    for (const auto& a : tmpl.args) e.args.push_back(instantiate(a, param_si, var_map, slots));
    fold_node(e);
  }
  return e;
}

}  // namespace mmca::compiler::detail
