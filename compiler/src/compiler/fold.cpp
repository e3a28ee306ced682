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

// The value of a node whose arguments are constants, computed by CompiledExpr: the one
// evaluator of the runtime and the analyses (its arithmetic is compiler/src/ir/expr_ops.hpp; an
// n-ary node is its left fold; min/max ignore a NaN operand, docs/language.md 5.3), so a folded
// constant is the value the unfolded expression has at run time, bit for bit.
double constant_value(const ir::Expr& e) {
  return ir::CompiledExpr(e).eval({});
}

// An n-ary node's leading run of constants is the first steps of its left fold: folded into
// one constant (1 + 2 + x is 3 + x; x + 1 + 2 stays, as (x + 1) + 2 always did).
void fold_leading(ir::Expr& e) {
  std::size_t lead = 0;
  while (lead < e.args.size() && is_plain_const(e.args[lead])) ++lead;
  if (lead < 2 || lead == e.args.size()) return;
  ir::Expr head;  // the first `lead` steps of the left fold
  head.op = e.op;
  head.args.assign(e.args.begin(), e.args.begin() + static_cast<std::ptrdiff_t>(lead));
  const double value = constant_value(head);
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
  if (!ir::arity_fits(e.op, e.args.size())) return;  // not an operator node (reported elsewhere)
  for (const auto& a : e.args)
    if (!is_plain_const(a)) return fold_leading(e);
  const double value = constant_value(e);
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
