#include "mmca/simulation/witness.hpp"

#include <algorithm>
#include <ranges>
#include <stdexcept>

namespace mmca::simulation {

using ir::Expr;
using ir::Op;

namespace {
Expr sign_const(bool positive, const Expr& at) {
  return ir::make_const(positive ? 1.0 : -1.0, {}, at.loc);
}

Expr difference(const Expr& a, const Expr& b, const Expr& at) {
  return ir::make_op(Op::Sub, {a, b}, at.loc);
}
}  // namespace

Expr witness(const Expr& p) {
  const auto& a = p.args;
  switch (p.op) {
    case Op::Const:
      return sign_const(p.value != 0.0, p);
    case Op::InNode:
      // 2·[in node] − 1: +1 inside, −1 outside.
      return ir::make_op(Op::Sub,
                         {ir::make_op(Op::Mul, {ir::make_const(2.0, {}, p.loc), p}, p.loc),
                          ir::make_const(1.0, {}, p.loc)},
                         p.loc);
    case Op::Lt:
    case Op::Le:
      return difference(a[1], a[0], p);
    case Op::Gt:
    case Op::Ge:
      return difference(a[0], a[1], p);
    case Op::Ne:
      return ir::make_op(Op::Abs, {difference(a[0], a[1], p)}, p.loc);
    case Op::Eq:
      return ir::make_op(Op::Neg, {ir::make_op(Op::Abs, {difference(a[0], a[1], p)}, p.loc)},
                         p.loc);
    case Op::And:  // an n-ary AND is one n-ary min (one level, however many conjuncts)
    case Op::Or: {
      std::vector<Expr> w;
      w.reserve(a.size());
      for (const auto& x : a) w.push_back(witness(x));
      return ir::make_op(p.op == Op::And ? Op::Min : Op::Max, std::move(w), p.loc);
    }
    case Op::Not:
      return ir::make_op(Op::Neg, {witness(a[0])}, p.loc);
    default:
      throw std::invalid_argument(std::string("witness: not a predicate (operator '") +
                                  ir::op_name(p.op) + "')");
  }
}

std::vector<const Expr*> conjuncts(const Expr& p) {
  std::vector<const Expr*> out;
  std::vector<const Expr*> stack{&p};
  while (!stack.empty()) {
    const Expr* e = stack.back();
    stack.pop_back();
    if (e->op == Op::And) {
      // An index, not std::ranges::reverse_view: clang 14 (clang-tidy) cannot check libstdc++
      // 12's reverse_view (a clang-diagnostic-error), and modernize-loop-convert turns reverse
      // iterators back into one.
      for (std::size_t k = e->args.size(); k-- > 0;)
        stack.push_back(&e->args[k]);  // popped first to last: declaration order
    } else {
      out.push_back(e);
    }
  }
  return out;
}

Expr lie_derivative(const Expr& w, const std::vector<ir::Flow>& flows) {
  Expr sum = ir::make_const(0.0, {}, w.loc);
  for (const auto& f : flows) {
    Expr d = ir::derivative(w, ir::LeafKind::Var, f.var);
    if (d.op == Op::Const && d.value == 0.0) continue;
    sum = ir::make_op(Op::Add, {sum, ir::make_op(Op::Mul, {d, f.rhs}, w.loc)}, w.loc);
  }
  return ir::simplify(sum);
}

std::vector<int> variables_of(const Expr& e) {
  std::vector<int> out;
  std::vector<const Expr*> stack{&e};
  while (!stack.empty()) {
    const Expr* x = stack.back();
    stack.pop_back();
    if (x->op == Op::Var) out.push_back(x->index);
    for (const auto& a : x->args) stack.push_back(&a);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace mmca::simulation
