// Predicates to DNF (see predicate.hpp for the math).
#include "mmca/analysis/predicate.hpp"

#include <cmath>
#include <cstdlib>
#include <deque>
#include <iterator>
#include <stdexcept>
#include <string>

namespace mmca::analysis {

using ir::Expr;
using ir::Op;

bool Cell::linear() const {
  for (const Atom& a : atoms)
    if (!a.linear()) return false;
  return true;
}

std::vector<LinAtom> Cell::linear_atoms() const {
  std::vector<LinAtom> out;
  out.reserve(atoms.size());
  for (const Atom& a : atoms)
    if (a.lin) out.push_back({*a.lin, a.rel});
  return out;
}

bool Dnf::linear() const {
  if (!complete) return false;
  for (const Cell& c : cells)
    if (!c.linear()) return false;
  return true;
}

bool Dnf::is_true() const {
  if (!complete) return false;
  for (const Cell& c : cells)
    if (c.atoms.empty()) return true;
  return false;
}

namespace {

bool is_zero_const(const LinExpr& e) {
  return e.is_constant();
}

// Exact integer power of a rational (small exponents only).
std::optional<Rational> rational_pow(const Rational& base, double exponent) {
  if (exponent != std::floor(exponent) || std::fabs(exponent) > 64) return std::nullopt;
  const long n = static_cast<long>(exponent);
  if (n < 0 && base == 0) return std::nullopt;
  Rational r = 1;
  for (long i = 0; i < std::labs(n); ++i) r *= base;
  if (n < 0) r = 1 / r;
  return r;
}

using Pieces = std::vector<Piece>;

std::optional<Pieces> pieces_of(const Expr& e, const Space& space, std::size_t max_pieces,
                                bool affine_first);

// Combines every piece of a with every piece of b through `f`, conditions concatenated.
template <class F>
std::optional<Pieces> combine(const Pieces& a, const Pieces& b, std::size_t max_pieces, F&& f) {
  if (a.size() * b.size() > max_pieces) return std::nullopt;
  Pieces out;
  out.reserve(a.size() * b.size());
  for (const Piece& pa : a)
    for (const Piece& pb : b) {
      std::optional<Pieces> parts = f(pa.value, pb.value);
      if (!parts) return std::nullopt;
      for (Piece& part : *parts) {
        Piece p;
        p.conditions = pa.conditions;
        p.conditions.insert(p.conditions.end(), pb.conditions.begin(), pb.conditions.end());
        p.conditions.insert(p.conditions.end(), part.conditions.begin(), part.conditions.end());
        p.value = std::move(part.value);
        out.push_back(std::move(p));
      }
    }
  if (out.size() > max_pieces) return std::nullopt;
  return out;
}

Pieces single(LinExpr v) {
  return Pieces{Piece{{}, std::move(v)}};
}

// An n-ary (or binary) node as the left fold of combine() over its arguments.
template <class Arg, class F>
std::optional<Pieces> fold(const Expr& e, Arg&& arg, std::size_t max_pieces, F&& f) {
  std::optional<Pieces> acc = arg(0);
  for (std::size_t i = 1; acc && i < e.args.size(); ++i) {
    auto b = arg(i);
    if (!b) return std::nullopt;
    acc = combine(*acc, *b, max_pieces, f);
  }
  return acc;
}

// -a: every piece's value negated.
std::optional<Pieces> negated_pieces(std::optional<Pieces> a) {
  if (!a) return std::nullopt;
  for (Piece& p : *a) p.value *= Rational(-1);
  return a;
}

// x * y with a constant factor (a product of two non-constant factors is not affine).
std::optional<Pieces> product(const LinExpr& x, const LinExpr& y) {
  if (is_zero_const(x)) return single(y * x.constant);
  if (is_zero_const(y)) return single(x * y.constant);
  return std::nullopt;
}

// x / y with a nonzero constant divisor.
std::optional<Pieces> quotient(const LinExpr& x, const LinExpr& y) {
  if (!is_zero_const(y) || y.constant == 0) return std::nullopt;
  return single(x * Rational(1 / y.constant));
}

// a ^ n for a constant exponent: 1 for n = 0, a for n = 1, else a constant base only.
std::optional<Pieces> power(std::optional<Pieces> a, const Expr& exponent) {
  if (!a || exponent.op != Op::Const) return std::nullopt;
  const double n = exponent.value;
  if (n == 1.0) return a;
  Pieces out;
  for (Piece& p : *a) {
    if (n == 0.0) {
      p.value = lin_const(1);
    } else {
      if (!is_zero_const(p.value)) return std::nullopt;
      auto r = rational_pow(p.value.constant, n);
      if (!r) return std::nullopt;
      p.value = lin_const(*r);
    }
    out.push_back(std::move(p));
  }
  return out;
}

// |a|: a constant piece keeps its absolute value; another splits at its sign.
std::optional<Pieces> absolute(std::optional<Pieces> a, std::size_t max_pieces) {
  if (!a) return std::nullopt;
  Pieces out;
  for (Piece& p : *a) {
    if (is_zero_const(p.value)) {
      p.value.constant = abs(p.value.constant);
      out.push_back(std::move(p));
      continue;
    }
    Piece pos = p, neg = p;
    pos.conditions.push_back({-p.value, Rel::Le});  // value >= 0
    neg.conditions.push_back({p.value, Rel::Le});   // value <= 0
    neg.value *= Rational(-1);
    out.push_back(std::move(pos));
    out.push_back(std::move(neg));
  }
  if (out.size() > max_pieces) return std::nullopt;
  return out;
}

// min(x, y) or max(x, y): one piece when x - y is constant, else split where x - y changes sign.
std::optional<Pieces> extremum(const LinExpr& x, const LinExpr& y, bool is_min) {
  const LinExpr d = x - y;
  if (is_zero_const(d)) return single(is_min == (d.constant <= 0) ? x : y);
  // min: x where x <= y, y where y <= x; max the other way round
  Pieces two(2);
  two[0].conditions.push_back({is_min ? d : -d, Rel::Le});
  two[0].value = x;
  two[1].conditions.push_back({is_min ? -d : d, Rel::Le});
  two[1].value = y;
  return two;
}

// A leaf: a finite constant, a state variable or an input (after the state variables).
std::optional<Pieces> leaf(const Expr& e, const Space& space) {
  switch (e.op) {
    case Op::Const:
      if (e.boolean || !std::isfinite(e.value)) return std::nullopt;
      return single(lin_const(to_rational(e.value)));
    case Op::Var:
      if (e.index < 0 || e.index >= space.num_vars) return std::nullopt;
      return single(lin_var(static_cast<std::size_t>(e.index)));
    default:  // Op::Input
      if (e.index < 0 || e.index >= space.num_inputs) return std::nullopt;
      return single(
          lin_var(static_cast<std::size_t>(space.num_vars) + static_cast<std::size_t>(e.index)));
  }
}

std::optional<Pieces> pieces(const Expr& e, const Space& space, std::size_t max_pieces);

// `affine_first`: an operand without a case split is built by affine_of in one LinExpr (the same
// value, cheaper); pieces_walk leaves it off, to stay a second, independent walk.
std::optional<Pieces> pieces_of(const Expr& e, const Space& space, std::size_t max_pieces,
                                bool affine_first) {
  auto arg = [&](std::size_t i) {
    return affine_first ? pieces(e.args[i], space, max_pieces)
                        : pieces_of(e.args[i], space, max_pieces, false);
  };
  switch (e.op) {
    case Op::Const:
    case Op::Var:
    case Op::Input:
      return leaf(e, space);
    case Op::Neg:
      return negated_pieces(arg(0));
    case Op::Add:
    case Op::Sub: {
      const bool add = e.op == Op::Add;
      return fold(e, arg, max_pieces, [add](const LinExpr& x, const LinExpr& y) {
        return std::optional<Pieces>(single(add ? x + y : x - y));
      });
    }
    case Op::Mul:
      return fold(e, arg, max_pieces, product);
    case Op::Div: {
      auto a = arg(0), b = arg(1);
      if (!a || !b) return std::nullopt;
      return combine(*a, *b, max_pieces, quotient);
    }
    case Op::Pow:
      return power(arg(0), e.args[1]);
    case Op::Abs:
      return absolute(arg(0), max_pieces);
    case Op::Min:
    case Op::Max: {
      const bool is_min = e.op == Op::Min;
      return fold(e, arg, max_pieces,
                  [is_min](const LinExpr& x, const LinExpr& y) { return extremum(x, y, is_min); });
    }
    default:
      return std::nullopt;  // transcendental functions, predicates
  }
}

// The common case of pieces_of without its piece lists: an expression affine without a case
// split (no abs, min or max), built in one LinExpr. nullopt wherever pieces_of would split or
// fail; the callers then take pieces_of, and either way the value is the same exact LinExpr
// (every step is the same rational arithmetic on a normalized sparse form).
std::optional<LinExpr> affine_of(const Expr& e, const Space& space) {
  switch (e.op) {
    case Op::Const:
      if (e.boolean || !std::isfinite(e.value)) return std::nullopt;
      return lin_const(to_rational(e.value));
    case Op::Var:
      if (e.index < 0 || e.index >= space.num_vars) return std::nullopt;
      return lin_var(static_cast<std::size_t>(e.index));
    case Op::Input:
      if (e.index < 0 || e.index >= space.num_inputs) return std::nullopt;
      return lin_var(static_cast<std::size_t>(space.num_vars) + static_cast<std::size_t>(e.index));
    case Op::Neg: {
      auto a = affine_of(e.args[0], space);
      if (a) *a *= Rational(-1);
      return a;
    }
    case Op::Add:
    case Op::Sub:
    case Op::Mul: {
      auto acc = affine_of(e.args[0], space);
      for (std::size_t i = 1; acc && i < e.args.size(); ++i) {
        auto b = affine_of(e.args[i], space);
        if (!b) return std::nullopt;
        if (e.op == Op::Add) {
          *acc += *b;
        } else if (e.op == Op::Sub) {
          *acc -= *b;
        } else if (is_zero_const(*acc)) {
          const Rational k = acc->constant;
          acc = std::move(*b);
          *acc *= k;
        } else if (is_zero_const(*b)) {
          *acc *= b->constant;
        } else {
          return std::nullopt;  // product of two non-constant factors
        }
      }
      return acc;
    }
    case Op::Div: {
      auto a = affine_of(e.args[0], space), b = affine_of(e.args[1], space);
      if (!a || !b || !is_zero_const(*b) || b->constant == 0) return std::nullopt;
      *a *= Rational(1 / b->constant);
      return a;
    }
    case Op::Pow: {
      auto a = affine_of(e.args[0], space);
      if (!a || e.args[1].op != Op::Const) return std::nullopt;
      const double n = e.args[1].value;
      if (n == 1.0) return a;
      if (n == 0.0) return lin_const(1);
      if (!is_zero_const(*a)) return std::nullopt;
      auto r = rational_pow(a->constant, n);
      if (!r) return std::nullopt;
      return lin_const(*r);
    }
    default:
      return std::nullopt;  // abs, min, max (case splits), transcendental functions, predicates
  }
}

// pieces_of, through affine_of when the expression needs no case split.
std::optional<Pieces> pieces(const Expr& e, const Space& space, std::size_t max_pieces) {
  if (max_pieces >= 1)
    if (auto v = affine_of(e, space)) return single(std::move(*v));
  return pieces_of(e, space, max_pieces, true);
}

Dnf dnf_false() {
  return Dnf{};
}
Dnf dnf_true() {
  return Dnf{{Cell{}}, true};
}
Dnf dnf_incomplete() {
  Dnf d;
  d.complete = false;
  return d;
}

// The operands' pieces already built by the current to_dnf_pair call, by address (its predicate
// outlives the call; a deque keeps references to them valid as it grows). Null outside one.
using PieceMemo = std::deque<std::pair<const Expr*, std::optional<Pieces>>>;
thread_local PieceMemo* t_memo = nullptr;

// pieces(e), built once per to_dnf_pair call (into `local` outside one).
const std::optional<Pieces>& operand_pieces(const Expr& e, const Space& space,
                                            std::size_t max_cells, std::optional<Pieces>& local) {
  if (!t_memo) return local = pieces(e, space, max_cells);
  for (const auto& [at, p] : *t_memo)
    if (at == &e) return p;
  return t_memo->emplace_back(&e, pieces(e, space, max_cells)).second;
}

// lhs rel rhs as DNF (rel Le, Lt or Eq after normalizing >, >= by swapping).
Dnf comparison(const Expr& lhs, const Expr& rhs, Rel rel, const Space& space,
               std::size_t max_cells) {
  std::optional<Pieces> local_a, local_b;
  const auto& a = operand_pieces(lhs, space, max_cells, local_a);
  const auto& b = operand_pieces(rhs, space, max_cells, local_b);
  if (a && b && a->size() * b->size() <= max_cells) {
    Dnf d;
    for (const Piece& pa : *a)
      for (const Piece& pb : *b) {
        Cell c;
        for (const LinAtom& l : pa.conditions) c.atoms.push_back({l.rel, l.e, {}});
        for (const LinAtom& l : pb.conditions) c.atoms.push_back({l.rel, l.e, {}});
        c.atoms.push_back({rel, pa.value - pb.value, {}});
        d.cells.push_back(std::move(c));
      }
    return d;
  }
  Atom atom;
  atom.rel = rel;
  atom.f = ir::make_op(Op::Sub, {lhs, rhs}, lhs.loc);
  return Dnf{{Cell{{std::move(atom)}}}, true};
}

// acc = acc AND b; a one-cell b is appended to every cell of acc (no copy of acc).
void conjoin_into(Dnf& acc, Dnf b, std::size_t max_cells) {
  if (!acc.complete || !b.complete) {
    acc = dnf_incomplete();
  } else if (b.cells.size() == 1) {
    auto& atoms = b.cells[0].atoms;
    for (std::size_t k = 0; k < acc.cells.size(); ++k) {
      auto& dst = acc.cells[k].atoms;
      if (k + 1 == acc.cells.size())
        dst.insert(dst.end(), std::make_move_iterator(atoms.begin()),
                   std::make_move_iterator(atoms.end()));
      else
        dst.insert(dst.end(), atoms.begin(), atoms.end());
    }
  } else {
    acc = conjoin(acc, b, max_cells);
  }
}

// acc = acc OR b, in place.
void disjoin_into(Dnf& acc, Dnf b, std::size_t max_cells) {
  if (!acc.complete || !b.complete || acc.cells.size() + b.cells.size() > max_cells) {
    acc = dnf_incomplete();
    return;
  }
  acc.cells.insert(acc.cells.end(), std::make_move_iterator(b.cells.begin()),
                   std::make_move_iterator(b.cells.end()));
}

Dnf dnf_of(const Expr& e, const Space& space, bool negate, std::size_t max_cells) {
  switch (e.op) {
    case Op::Const:
      if (!e.boolean) break;
      return ((e.value != 0.0) != negate) ? dnf_true() : dnf_false();
    case Op::Not:
      return dnf_of(e.args[0], space, !negate, max_cells);
    case Op::And:
    case Op::Or: {
      // De Morgan: under negation AND becomes OR and vice versa. A left fold, in place: an
      // n-ary node costs its operands' atoms once, not once per step.
      const bool conj = (e.op == Op::And) != negate;
      Dnf acc = dnf_of(e.args[0], space, negate, max_cells);
      for (std::size_t i = 1; i < e.args.size(); ++i) {
        Dnf b = dnf_of(e.args[i], space, negate, max_cells);
        conj ? conjoin_into(acc, std::move(b), max_cells)
             : disjoin_into(acc, std::move(b), max_cells);
      }
      return acc;
    }
    case Op::Lt:
    case Op::Le:
    case Op::Gt:
    case Op::Ge:
    case Op::Eq:
    case Op::Ne: {
      Op op = e.op;
      if (negate) {
        switch (op) {
          case Op::Lt:
            op = Op::Ge;
            break;
          case Op::Le:
            op = Op::Gt;
            break;
          case Op::Gt:
            op = Op::Le;
            break;
          case Op::Ge:
            op = Op::Lt;
            break;
          case Op::Eq:
            op = Op::Ne;
            break;
          default:
            op = Op::Eq;
            break;
        }
      }
      const Expr& l = e.args[0];
      const Expr& r = e.args[1];
      switch (op) {
        case Op::Lt:
          return comparison(l, r, Rel::Lt, space, max_cells);
        case Op::Le:
          return comparison(l, r, Rel::Le, space, max_cells);
        case Op::Gt:
          return comparison(r, l, Rel::Lt, space, max_cells);
        case Op::Ge:
          return comparison(r, l, Rel::Le, space, max_cells);
        case Op::Eq:
          return comparison(l, r, Rel::Eq, space, max_cells);
        default:  // a != b  <=>  a < b OR b < a
          return disjoin(comparison(l, r, Rel::Lt, space, max_cells),
                         comparison(r, l, Rel::Lt, space, max_cells), max_cells);
      }
    }
    default:
      break;
  }
  throw std::invalid_argument(std::string("to_dnf: '") + ir::op_name(e.op) +
                              "' is not a predicate");
}

}  // namespace

Dnf conjoin(const Dnf& a, const Dnf& b, std::size_t max_cells) {
  if (!a.complete || !b.complete) return dnf_incomplete();
  if (a.cells.size() * b.cells.size() > max_cells) return dnf_incomplete();
  Dnf d;
  d.cells.reserve(a.cells.size() * b.cells.size());
  for (const Cell& ca : a.cells)
    for (const Cell& cb : b.cells) {
      Cell c = ca;
      c.atoms.insert(c.atoms.end(), cb.atoms.begin(), cb.atoms.end());
      d.cells.push_back(std::move(c));
    }
  return d;
}

Dnf disjoin(const Dnf& a, const Dnf& b, std::size_t max_cells) {
  if (!a.complete || !b.complete) return dnf_incomplete();
  if (a.cells.size() + b.cells.size() > max_cells) return dnf_incomplete();
  Dnf d = a;
  d.cells.insert(d.cells.end(), b.cells.begin(), b.cells.end());
  return d;
}

Dnf to_dnf(const Expr& predicate, const Space& space, bool negate, std::size_t max_cells) {
  return dnf_of(predicate, space, negate, max_cells);
}

std::pair<Dnf, Dnf> to_dnf_pair(const Expr& predicate, const Space& space, std::size_t max_cells) {
  PieceMemo memo;
  PieceMemo* const outer = t_memo;
  t_memo = &memo;
  struct Restore {
    PieceMemo* outer;
    ~Restore() { t_memo = outer; }
  } restore{outer};
  Dnf positive = dnf_of(predicate, space, false, max_cells);
  Dnf negative = dnf_of(predicate, space, true, max_cells);
  return {std::move(positive), std::move(negative)};
}

std::optional<LinExpr> affine_walk(const Expr& e, const Space& space) {
  return affine_of(e, space);
}

std::optional<LinExpr> pieces_walk(const Expr& e, const Space& space) {
  auto p = pieces_of(e, space, 1, false);
  if (!p || p->size() != 1 || !(*p)[0].conditions.empty()) return std::nullopt;
  return std::move((*p)[0].value);
}

std::optional<LinExpr> exact_affine(const Expr& e, const Space& space) {
  if (auto v = affine_of(e, space)) return v;
  return pieces_walk(e, space);
}

std::optional<std::vector<Piece>> affine_pieces(const Expr& e, const Space& space,
                                                std::size_t max_pieces) {
  return pieces(e, space, max_pieces);
}

bool atom_holds(const Atom& atom, std::span<const double> x, std::span<const double> u) {
  if (atom.lin) {
    std::vector<Rational> w;
    w.reserve(x.size() + u.size());
    for (double v : x) w.push_back(to_rational(v));
    for (double v : u) w.push_back(to_rational(v));
    return LinAtom{*atom.lin, atom.rel}.holds(w);
  }
  const double v = ir::CompiledExpr(atom.f).eval(ir::EvalPoint{x, u, -1});
  switch (atom.rel) {
    case Rel::Le:
      return v <= 0.0;
    case Rel::Lt:
      return v < 0.0;
    case Rel::Eq:
      return v == 0.0;
  }
  return false;
}

Expr bind_node(const Expr& e, int node) {
  if (e.op == Op::InNode) return ir::make_bool(e.index == node, e.loc);
  Expr r = e;
  for (Expr& a : r.args) a = bind_node(a, node);
  return r;
}

}  // namespace mmca::analysis
