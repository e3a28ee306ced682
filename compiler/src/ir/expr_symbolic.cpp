// simplify() and derivative(): symbolic manipulation of expression trees.
#include <cmath>
#include <stdexcept>

#include "mmca/ir/expr.hpp"

namespace mmca::ir {
namespace {

bool is_const(const Expr& e) {
  return e.op == Op::Const;
}
bool is_const(const Expr& e, double v) {
  return e.op == Op::Const && !e.boolean && e.value == v;
}

bool is_predicate_op(Op op) {
  return op == Op::Not || op == Op::And || op == Op::Or || (op >= Op::Lt && op <= Op::Ne);
}

// Evaluates an operator on constant arguments with the pointwise semantics of CompiledExpr.
double fold(const Expr& e) {
  const CompiledExpr c(e);
  return c.eval({});
}

Expr constant_like(const Expr& e, double v) {
  Expr c = make_const(v, e.dim, e.loc);
  c.boolean = e.boolean;
  return c;
}

// `r` replaces `e`: keep r, but if r is a bare copy of a subexpression with another dimension
// (e.g. x*1[s]) the identity does not hold dimensionally and is not applied.
bool same_dim(const Expr& a, const Expr& b) {
  return a.dim == b.dim;
}

Expr simplify_node(Expr e) {
  // children are simplified already
  bool all_const = e.op != Op::Var && e.op != Op::Input && e.op != Op::InNode;
  for (const auto& a : e.args) all_const = all_const && is_const(a);
  if (e.op != Op::Const && all_const) return constant_like(e, fold(e));

  auto& a = e.args;
  switch (e.op) {
    case Op::Neg:
      if (a[0].op == Op::Neg) return a[0].args[0];  // --x = x
      break;
    case Op::Not:
      if (a[0].op == Op::Not) return a[0].args[0];  // NOT NOT p = p
      break;
    case Op::Add:
      if (is_const(a[1], 0.0) && same_dim(a[0], e)) return a[0];
      if (is_const(a[0], 0.0) && same_dim(a[1], e)) return a[1];
      if (a[1].op == Op::Neg && same_dim(a[0], e))  // x + -y = x - y
        return make_op(Op::Sub, {a[0], a[1].args[0]}, e.loc);
      break;
    case Op::Sub:
      if (is_const(a[1], 0.0) && same_dim(a[0], e)) return a[0];
      if (is_const(a[0], 0.0)) {
        Expr n = make_op(Op::Neg, {a[1]}, e.loc);
        n.dim = e.dim;
        return simplify_node(std::move(n));
      }
      if (a[1].op == Op::Neg) {  // x - -y = x + y
        Expr n = make_op(Op::Add, {a[0], a[1].args[0]}, e.loc);
        n.dim = e.dim;
        return n;
      }
      break;
    case Op::Mul:
      // 0*x = 0 assumes x finite (the IR's quantities are)
      if (is_const(a[0], 0.0) || is_const(a[1], 0.0)) return constant_like(e, 0.0);
      if (is_const(a[0], 1.0) && same_dim(a[1], e)) return a[1];
      if (is_const(a[1], 1.0) && same_dim(a[0], e)) return a[0];
      if (is_const(a[0], -1.0) || is_const(a[1], -1.0)) {
        Expr n = make_op(Op::Neg, {is_const(a[0], -1.0) ? a[1] : a[0]}, e.loc);
        n.dim = e.dim;
        return simplify_node(std::move(n));
      }
      // c1 * (c2 * x) = (c1*c2) * x
      if (is_const(a[0]) && a[1].op == Op::Mul && is_const(a[1].args[0])) {
        Expr c = make_const(a[0].value * a[1].args[0].value, a[0].dim * a[1].args[0].dim, a[0].loc);
        Expr n = make_op(Op::Mul, {c, a[1].args[1]}, e.loc);
        n.dim = e.dim;
        return n;
      }
      break;
    case Op::Div:
      if (is_const(a[0], 0.0)) return constant_like(e, 0.0);  // 0/x = 0 for x != 0
      if (is_const(a[1], 1.0) && same_dim(a[0], e)) return a[0];
      break;
    case Op::Pow:
      if (is_const(a[1], 1.0) && same_dim(a[0], e)) return a[0];
      if (is_const(a[1], 0.0)) return constant_like(e, 1.0);  // pow(x, 0) = 1 for every x
      break;
    case Op::And:
      if (is_const(a[0])) return a[0].value != 0.0 ? a[1] : constant_like(e, 0.0);
      if (is_const(a[1])) return a[1].value != 0.0 ? a[0] : constant_like(e, 0.0);
      break;
    case Op::Or:
      if (is_const(a[0])) return a[0].value != 0.0 ? constant_like(e, 1.0) : a[1];
      if (is_const(a[1])) return a[1].value != 0.0 ? constant_like(e, 1.0) : a[0];
      break;
    default:
      break;
  }
  return e;
}

// ---- derivative -----------------------------------------------------------------------------

struct Diff {
  LeafKind kind;
  int index;
  Dim leaf_dim;

  bool is_leaf(const Expr& e) const {
    return e.index == index && ((kind == LeafKind::Var && e.op == Op::Var) ||
                                (kind == LeafKind::Input && e.op == Op::Input));
  }

  // Builders: node with the location of the expression being differentiated and an explicit dim.
  static Expr node(Op op, std::vector<Expr> args, const Expr& at, Dim dim) {
    Expr n = make_op(op, std::move(args), at.loc);
    n.dim = dim;
    n.boolean = false;
    return n;
  }
  static Expr num(double v, const Expr& at, Dim dim = {}) { return make_const(v, dim, at.loc); }

  // d e / d leaf, with dimension e.dim / leaf_dim throughout.
  Expr d(const Expr& e) const {
    const Dim dd = e.dim / leaf_dim;
    if (e.boolean || is_predicate_op(e.op)) return num(0.0, e, dd);  // piecewise constant (0/1)
    switch (e.op) {
      case Op::Const:
      case Op::InNode:
        return num(0.0, e, dd);
      case Op::Var:
      case Op::Input:
        return num(is_leaf(e) ? 1.0 : 0.0, e, dd);
      default:
        break;
    }
    const auto& a = e.args;
    auto D = [&](std::size_t i) { return simplify(d(a[i])); };
    auto mul = [&](Expr x, Expr y) {
      const Dim dim = x.dim * y.dim;
      return node(Op::Mul, {std::move(x), std::move(y)}, e, dim);
    };
    auto div = [&](Expr x, Expr y) {
      const Dim dim = x.dim / y.dim;
      return node(Op::Div, {std::move(x), std::move(y)}, e, dim);
    };
    auto add = [&](Expr x, Expr y) { return node(Op::Add, {std::move(x), std::move(y)}, e, dd); };
    auto sub = [&](Expr x, Expr y) { return node(Op::Sub, {std::move(x), std::move(y)}, e, dd); };
    auto neg = [&](Expr x) {
      const Dim dim = x.dim;
      return node(Op::Neg, {std::move(x)}, e, dim);
    };
    auto fn = [&](Op op, Expr x) { return node(op, {std::move(x)}, e, Dim::none()); };
    auto sq = [&](Expr x) {
      const Dim dim = x.dim.pow(2);
      return node(Op::Pow, {std::move(x), num(2.0, e)}, e, dim);
    };
    auto pred = [&](Op op, Expr x, Expr y) {
      Expr p = make_op(op, {std::move(x), std::move(y)}, e.loc);  // boolean, used as 0/1
      return p;
    };
    Expr r;
    switch (e.op) {
      case Op::Neg:
        r = neg(D(0));
        break;
      case Op::Add:
        r = add(D(0), D(1));
        break;
      case Op::Sub:
        r = sub(D(0), D(1));
        break;
      case Op::Mul:  // (ab)' = a'b + ab'
        r = add(mul(D(0), a[1]), mul(a[0], D(1)));
        break;
      case Op::Div:  // (a/b)' = (a'b - ab') / b^2
        r = div(sub(mul(D(0), a[1]), mul(a[0], D(1))), sq(a[1]));
        break;
      case Op::Pow: {
        Expr db = D(1);
        if (is_const(db, 0.0)) {
          // constant exponent: (a^b)' = b a^(b-1) a'   (valid for negative a with integer b)
          Expr bm1 = simplify(node(Op::Sub, {a[1], num(1.0, e)}, e, Dim::none()));
          Expr p = node(Op::Pow, {a[0], bm1}, e, e.dim / a[0].dim);
          r = mul(mul(a[1], p), D(0));
        } else if (Expr da = D(0); is_const(da, 0.0)) {
          // constant base: (a^b)' = a^b log(a) b'; 0^b is 0 wherever it is defined (b > 0)
          if (is_const(a[0], 0.0)) {
            r = num(0.0, e, dd);
          } else {
            r = mul(mul(e, fn(Op::Log, a[0])), std::move(db));
          }
        } else {
          // (a^b)' = a^b (b' log a + b a'/a)
          Expr t1 = mul(std::move(db), fn(Op::Log, a[0]));
          Expr t2 = div(mul(a[1], std::move(da)), a[0]);
          Expr sum = node(Op::Add, {std::move(t1), std::move(t2)}, e, Dim::none() / leaf_dim);
          r = mul(e, std::move(sum));
        }
        break;
      }
      case Op::Sin:
        r = mul(fn(Op::Cos, a[0]), D(0));
        break;
      case Op::Cos:
        r = neg(mul(fn(Op::Sin, a[0]), D(0)));
        break;
      case Op::Tan:  // a' / cos(a)^2
        r = div(D(0), sq(fn(Op::Cos, a[0])));
        break;
      case Op::Asin:  // a' / sqrt(1 - a^2)
        r = div(D(0), fn(Op::Sqrt, node(Op::Sub, {num(1.0, e), sq(a[0])}, e, Dim::none())));
        break;
      case Op::Acos:
        r = neg(div(D(0), fn(Op::Sqrt, node(Op::Sub, {num(1.0, e), sq(a[0])}, e, Dim::none()))));
        break;
      case Op::Atan:  // a' / (1 + a^2)
        r = div(D(0), node(Op::Add, {num(1.0, e), sq(a[0])}, e, Dim::none()));
        break;
      case Op::Atan2: {  // atan2(y, x)' = (x y' - y x') / (x^2 + y^2)
        const Dim d2 = a[0].dim.pow(2);
        Expr num_ = node(Op::Sub, {mul(a[1], D(0)), mul(a[0], D(1))}, e, d2 / leaf_dim);
        r = div(std::move(num_), node(Op::Add, {sq(a[1]), sq(a[0])}, e, d2));
        break;
      }
      case Op::Exp:
        r = mul(e, D(0));
        break;
      case Op::Log:
        r = div(D(0), a[0]);
        break;
      case Op::Sqrt:  // a' / (2 sqrt(a))
        r = div(D(0), mul(num(2.0, e), e));
        break;
      case Op::Abs: {
        // sign(a) a', with sign(0) = +1 (the a >= 0 branch): ((a >= 0) - (a < 0)) a'
        Expr zero = num(0.0, e, a[0].dim);
        Expr sign =
            node(Op::Sub, {pred(Op::Ge, a[0], zero), pred(Op::Lt, a[0], zero)}, e, Dim::none());
        r = mul(std::move(sign), D(0));
        break;
      }
      case Op::Min:  // ties take the first operand, as min() itself does
        r = add(mul(pred(Op::Le, a[0], a[1]), D(0)), mul(pred(Op::Gt, a[0], a[1]), D(1)));
        break;
      case Op::Max:
        r = add(mul(pred(Op::Ge, a[0], a[1]), D(0)), mul(pred(Op::Lt, a[0], a[1]), D(1)));
        break;
      default:
        throw std::logic_error(std::string("derivative: unhandled operator ") + op_name(e.op));
    }
    r.dim = dd;
    return simplify(r);
  }
};

bool find_leaf_dim(const Expr& e, LeafKind kind, int index, Dim& out) {
  if (e.index == index && ((kind == LeafKind::Var && e.op == Op::Var) ||
                           (kind == LeafKind::Input && e.op == Op::Input))) {
    out = e.dim;
    return true;
  }
  for (const auto& a : e.args)
    if (find_leaf_dim(a, kind, index, out)) return true;
  return false;
}

}  // namespace

Expr simplify(const Expr& e) {
  if (static_cast<int>(e.args.size()) != op_arity(e.op))
    throw std::invalid_argument(std::string("simplify: operator '") + op_name(e.op) + "' has " +
                                std::to_string(e.args.size()) + " arguments");
  Expr r = e;
  for (auto& a : r.args) a = simplify(a);
  return simplify_node(std::move(r));
}

Expr derivative(const Expr& e, LeafKind kind, int index) {
  if (e.boolean || is_predicate_op(e.op))
    throw std::invalid_argument("derivative: a predicate has no derivative");
  Dim leaf;
  find_leaf_dim(e, kind, index, leaf);  // absent leaf: derivative 0, dimension e.dim
  // on the simplified tree, so that constant subexpressions (a constant base of a power) are seen
  return Diff{kind, index, leaf}.d(simplify(e));
}

}  // namespace mmca::ir
