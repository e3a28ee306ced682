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

// The identities of an n-ary node with more than two arguments: a leading run of constants
// folded (the left fold's first steps), neutral elements dropped, an absorbing one returned.
Expr simplify_nary(Expr e) {
  auto& a = e.args;
  std::size_t lead = 0;
  while (lead < a.size() && is_const(a[lead])) ++lead;
  if (lead >= 2) {
    Expr head = e;
    head.args.assign(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(lead));
    Expr c = constant_like(a[0], fold(head));
    c.dim = a[0].dim;
    for (std::size_t i = 1; i < lead; ++i)
      if (e.op == Op::Mul) c.dim = c.dim * a[i].dim;
    a.erase(a.begin() + 1, a.begin() + static_cast<std::ptrdiff_t>(lead));
    a[0] = std::move(c);
  }
  bool absorbed = false;
  std::erase_if(a, [&](const Expr& x) {
    if (!is_const(x)) return false;
    switch (e.op) {
      case Op::Add:
        return is_const(x, 0.0);
      case Op::Mul:
        absorbed = absorbed || is_const(x, 0.0);  // 0*x = 0 for finite x (the IR's are)
        return is_const(x, 1.0) && x.dim.dimensionless();
      case Op::And:
        absorbed = absorbed || x.value == 0.0;
        return x.value != 0.0;
      case Op::Or:
        absorbed = absorbed || x.value != 0.0;
        return x.value == 0.0;
      default:
        return false;
    }
  });
  if (absorbed) return constant_like(e, e.op == Op::Or ? 1.0 : 0.0);
  if (a.empty()) return constant_like(e, e.op == Op::Mul || e.op == Op::And ? 1.0 : 0.0);
  if (a.size() == 1 && same_dim(a[0], e)) return std::move(a[0]);
  if (a.size() == 1) {  // keep the dimension: x * 1[s] stays a product
    Expr neutral = constant_like(a[0], e.op == Op::Add ? 0.0 : 1.0);
    if (e.op == Op::Mul) neutral.dim = e.dim / a[0].dim;
    a.push_back(std::move(neutral));
  }
  return e;
}

Expr simplify_node(Expr e) {
  // children are simplified already
  bool all_const = e.op != Op::Var && e.op != Op::Input && e.op != Op::InNode;
  for (const auto& a : e.args) all_const = all_const && is_const(a);
  if (e.op != Op::Const && all_const) return constant_like(e, fold(e));
  if (e.args.size() > 2) return simplify_nary(std::move(e));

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
      // c1 * (c2 * x * ...) = (c1*c2) * x * ...
      if (is_const(a[0]) && a[1].op == Op::Mul && is_const(a[1].args[0])) {
        std::vector<Expr> rest = a[1].args;
        rest[0] =
            make_const(a[0].value * a[1].args[0].value, a[0].dim * a[1].args[0].dim, a[0].loc);
        Expr n = make_op(Op::Mul, std::move(rest), e.loc);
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

  // An n-ary node. (a0 + ... + an)' is the sum of the ai'. A product, min or max is split in
  // halves, L op R, and differentiated by the binary rule: (LR)' = L'R + LR', min(L, R)' =
  // [L <= R] L' + [L > R] R' (ties take the first, as min() does). The result has O(n log n)
  // nodes and O(log n) more levels, where the rule applied factor by factor would be O(n^2).
  Expr d_nary(const Expr& e, Dim dd) const {
    if (e.op != Op::Add) return d_range(e, 0, e.args.size());
    std::vector<Expr> terms;
    for (const auto& a : e.args) {
      Expr di = simplify(d(a));
      if (!is_const(di, 0.0)) terms.push_back(std::move(di));
    }
    if (terms.empty()) return num(0.0, e, dd);
    if (terms.size() == 1) return std::move(terms[0]);
    return node(Op::Add, std::move(terms), e, dd);
  }
  // The node `e.op` over e.args[lo, hi) (the argument itself when hi = lo + 1).
  static Expr part(const Expr& e, std::size_t lo, std::size_t hi) {
    if (hi - lo == 1) return e.args[lo];
    std::vector<Expr> args(e.args.begin() + static_cast<std::ptrdiff_t>(lo),
                           e.args.begin() + static_cast<std::ptrdiff_t>(hi));
    Dim dim = args[0].dim;
    for (std::size_t i = 1; i < args.size() && e.op == Op::Mul; ++i) dim = dim * args[i].dim;
    return node(e.op, std::move(args), e, dim);
  }
  Expr d_range(const Expr& e, std::size_t lo, std::size_t hi) const {
    if (hi - lo == 1) return simplify(d(e.args[lo]));
    const std::size_t mid = lo + (hi - lo) / 2;
    Expr dl = d_range(e, lo, mid);
    Expr dr = d_range(e, mid, hi);
    const Expr whole = part(e, lo, hi);
    const Dim dd = whole.dim / leaf_dim;
    const bool zl = is_const(dl, 0.0), zr = is_const(dr, 0.0);
    if (zl && zr) return num(0.0, e, dd);
    std::vector<Expr> terms;
    auto times = [&](Expr x, Expr y) {
      const Dim dim = x.dim * y.dim;
      terms.push_back(node(Op::Mul, {std::move(x), std::move(y)}, e, dim));
    };
    if (e.op == Op::Mul) {
      if (!zl) times(std::move(dl), part(e, mid, hi));
      if (!zr) times(part(e, lo, mid), std::move(dr));
    } else {  // Min, Max
      const bool is_min = e.op == Op::Min;
      Expr l = part(e, lo, mid), r = part(e, mid, hi);
      if (!zl) times(make_op(is_min ? Op::Le : Op::Ge, {l, r}, e.loc), std::move(dl));
      if (!zr) times(make_op(is_min ? Op::Gt : Op::Lt, {l, r}, e.loc), std::move(dr));
    }
    Expr r = terms.size() == 1 ? std::move(terms[0]) : node(Op::Add, std::move(terms), e, dd);
    r.dim = dd;
    return simplify(r);
  }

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
    if (a.size() > 2) {
      r = d_nary(e, dd);
      r.dim = dd;
      return simplify(r);
    }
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
  if (!arity_fits(e.op, e.args.size()))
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
