// Type checking and lowering of expressions: names resolved in a Scope, every node given its
// dimension (exponents of m, kg, s, rad), units converted to SI, constant subtrees folded.
#include <cmath>
#include <numbers>

#include "internal.hpp"
#include "mmca/dsl/lexer.hpp"
#include "mmca/ir/limits.hpp"

namespace mmca::compiler::detail {

namespace {

using ir::Dim;
using ir::Op;

struct FunctionInfo {
  std::string_view name;
  Op op;
  int arity;
};
constexpr FunctionInfo kFunctions[] = {
    {"sin", Op::Sin, 1},   {"cos", Op::Cos, 1},   {"tan", Op::Tan, 1},     {"asin", Op::Asin, 1},
    {"acos", Op::Acos, 1}, {"atan", Op::Atan, 1}, {"atan2", Op::Atan2, 2}, {"exp", Op::Exp, 1},
    {"log", Op::Log, 1},   {"sqrt", Op::Sqrt, 1}, {"abs", Op::Abs, 1},     {"min", Op::Min, 2},
    {"max", Op::Max, 2},
};

const FunctionInfo* find_function(std::string_view name) {
  for (const auto& f : kFunctions)
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<std::string> function_names() {
  std::vector<std::string> names;
  for (const auto& f : kFunctions) names.emplace_back(f.name);
  return names;
}

ir::Expr node(Op op, std::vector<ir::Expr> args, Dim dim, bool boolean, ir::SourceLoc loc) {
  ir::Expr e;
  e.op = op;
  e.dim = dim;
  e.boolean = boolean;
  e.loc = loc;
  e.args = std::move(args);
  fold_node(e);
  return e;
}

class Lowerer {
 public:
  Lowerer(const Scope& scope, ExprContext& ctx) : scope_(scope), ctx_(ctx) {}

  Typed lower(const ast::Expr& e) {
    const ir::SourceLoc loc = ctx_.loc(e.range);
    switch (e.kind) {
      case ast::Expr::Kind::Error:
        return fail();
      case ast::Expr::Kind::Bool: {
        Typed t;
        t.e = ir::make_bool(e.boolean, loc);
        return t;
      }
      case ast::Expr::Kind::Number:
        return number(e, loc);
      case ast::Expr::Kind::Name:
        return name(e, loc);
      case ast::Expr::Kind::Call:
        return call(e, loc);
      case ast::Expr::Kind::Unary:
        return unary(e, loc);
      case ast::Expr::Kind::Binary:
        return is_chain(e.binary) ? chain(e, loc) : binary(e, loc);
    }
    return fail();
  }

 private:
  static Typed fail() {
    Typed t;
    t.ok = false;
    return t;
  }

  Typed number(const ast::Expr& e, const ir::SourceLoc& loc) {
    Typed t;
    double value = e.number.value;
    Dim dim;
    if (e.number.unit) {
      auto u = resolve_unit(*e.number.unit, ctx_.diagnostics);
      if (!u) return fail();  // unknown unit: reported by the parser
      value *= u->to_si;
      dim = u->dim;
      if (!std::isfinite(value)) {
        ctx_.diagnostics.report(DiagKind::ValueOutOfRange, e.range,
                                "this number is not representable: in SI it overflows a double");
        return fail();
      }
    } else {
      t.unitless_literal = true;
    }
    t.e = ir::make_const(value, dim, loc);
    return t;
  }

  Typed name(const ast::Expr& e, const ir::SourceLoc& loc) {
    const Symbol* s = scope_.find(e.name.text);
    if (!s) {
      if (find_function(e.name.text)) {
        ctx_.diagnostics.report(
            DiagKind::WrongArity, e.range,
            "'" + std::string(e.name.text) + "' is a function: call it with its arguments");
        return fail();
      }
      const auto candidates = scope_.names();
      ctx_.diagnostics.report(DiagKind::UnknownName, e.range,
                              "unknown name '" + std::string(e.name.text) + "' in " +
                                  scope_.what() + dsl::did_you_mean(e.name.text, candidates));
      return fail();
    }
    Typed t;
    switch (s->kind) {
      case Symbol::Kind::Param:
        if (s->symbol_param) {
          ctx_.diagnostics
              .report(DiagKind::IllTypedParameter, e.range,
                      "parameter '" + std::string(e.name.text) +
                          "' is a SYMBOL: it has no value to compute with")
              .note("declared here", s->declared);
          return fail();
        }
        t.e = ir::make_const(0.0, s->dim, loc);
        t.e.index = s->index;  // placeholder, see instantiate()
        break;
      case Symbol::Kind::Bool:
        t.e = ir::make_bool(false, loc);
        t.e.index = s->index;  // a BOOL parameter: placeholder with a boolean value
        break;
      case Symbol::Kind::Var:
        t.e = ir::make_var(s->index, s->dim, loc);
        break;
      case Symbol::Kind::Input:
        t.e = ir::make_input(s->index, s->dim, loc);
        break;
      case Symbol::Kind::Constant:
        t.e = ir::make_const(s->value, s->dim, loc);
        break;
      case Symbol::Kind::Node: {
        ir::Expr n;
        n.op = Op::InNode;
        n.index = s->index;
        n.boolean = true;
        n.loc = loc;
        t.e = std::move(n);
        break;
      }
    }
    return t;
  }

  Typed call(const ast::Expr& e, const ir::SourceLoc& loc) {
    const FunctionInfo* f = find_function(e.name.text);
    if (!f) return unknown_function(e);
    if (!arity_ok(*f, e)) {
      for (const auto& a : e.args) lower(a);  // report errors inside the arguments too
      return fail();
    }
    std::vector<Typed> args;
    bool ok = true;
    for (const auto& a : e.args) {
      args.push_back(lower(a));
      ok = ok && args.back().ok;
    }
    if (!ok) return fail();
    for (std::size_t i = 0; i < args.size(); ++i)
      if (!numeric(args[i], e.args[i], "argument of '" + std::string(f->name) + "'")) return fail();
    Dim result;
    if (!call_dim(*f, args, e, result)) return fail();
    bool literal = true;
    for (const auto& a : args) literal = literal && a.unitless_literal;
    std::vector<ir::Expr> irargs;
    irargs.reserve(args.size());
    for (auto& a : args) irargs.push_back(std::move(a.e));
    Typed t;
    t.e = node(f->op, std::move(irargs), result, false, loc);
    t.unitless_literal = literal && is_plain_const(t.e) && f->op != Op::Asin && f->op != Op::Acos &&
                         f->op != Op::Atan && f->op != Op::Atan2;
    return t;
  }

  // A call of a name that is no function: reported, and the arguments lowered for their errors.
  Typed unknown_function(const ast::Expr& e) {
    std::string message = "unknown function '" + std::string(e.name.text) + "'";
    if (scope_.find(e.name.text)) message = "'" + std::string(e.name.text) + "' is not a function";
    const auto names = function_names();
    ctx_.diagnostics.report(DiagKind::UnknownFunction, e.name.range,
                            message + dsl::did_you_mean(e.name.text, names) +
                                " (functions: sin cos tan asin acos atan atan2 exp log sqrt "
                                "abs min max)");
    for (const auto& a : e.args) lower(a);  // report errors inside the arguments too
    return fail();
  }

  // The number of arguments; min and max are variadic (at least two).
  bool arity_ok(const FunctionInfo& f, const ast::Expr& e) {
    const bool variadic = ir::op_is_nary(f.op);  // min(a, b, c, ...), max(...)
    if (variadic ? static_cast<int>(e.args.size()) >= f.arity
                 : static_cast<int>(e.args.size()) == f.arity)
      return true;
    ctx_.diagnostics.report(DiagKind::WrongArity, e.range,
                            "'" + std::string(f.name) + "' takes " + (variadic ? "at least " : "") +
                                std::to_string(f.arity) +
                                (f.arity == 1 ? " argument" : " arguments") + ", found " +
                                std::to_string(e.args.size()));
    return false;
  }

  // The unit each function accepts and the unit of its result (`result`, dimensionless unless
  // set); false when an argument's unit does not fit (reported).
  bool call_dim(const FunctionInfo& f, std::vector<Typed>& args, const ast::Expr& e, Dim& result) {
    const std::string fname(f.name);
    switch (f.op) {
      case Op::Sin:
      case Op::Cos:
      case Op::Tan:
        // An angle (rad) or a pure number; a bare literal is taken as rad.
        if (args[0].unitless_literal) args[0].e.dim = Dim::angle();
        if (args[0].e.dim != Dim::angle() && !args[0].e.dim.dimensionless())
          return mismatch(e.args[0], "the argument of '" + fname + "'", args[0].e.dim, "rad or 1")
              .ok;
        break;
      case Op::Asin:
      case Op::Acos:
      case Op::Atan:
        if (!args[0].e.dim.dimensionless())
          return mismatch(e.args[0], "the argument of '" + fname + "'", args[0].e.dim, "1").ok;
        result = Dim::angle();
        break;
      case Op::Atan2:
        if (!unify(args[0], args[1], e, "the arguments of 'atan2'")) return false;
        result = Dim::angle();
        break;
      case Op::Exp:
      case Op::Log:
        if (!args[0].e.dim.dimensionless())
          return mismatch(e.args[0], "the argument of '" + fname + "'", args[0].e.dim, "1").ok;
        break;
      case Op::Sqrt: {
        for (auto x : args[0].e.dim.exp)
          if (x % 2 != 0)
            return mismatch(e.args[0], "the argument of 'sqrt'", args[0].e.dim,
                            "a unit with even powers")
                .ok;
        for (int i = 0; i < 4; ++i)
          result.exp[i] = static_cast<std::int8_t>(args[0].e.dim.exp[i] / 2);
        break;
      }
      case Op::Abs:
        result = args[0].e.dim;
        break;
      case Op::Min:
      case Op::Max:
        if (const std::size_t bad = unify_all(args, result); bad < args.size()) {
          ctx_.diagnostics.report(DiagKind::UnitMismatch, e.range,
                                  "the arguments of '" + fname + "' have different units: " +
                                      dim_text(result) + " and " + dim_text(args[bad].e.dim));
          return false;
        }
        break;
      default:
        break;
    }
    return true;
  }

  Typed unary(const ast::Expr& e, const ir::SourceLoc& loc) {
    Typed a = lower(e.args[0]);
    if (!a.ok) return a;
    Typed t;
    if (e.unary == ast::UnaryOp::Not) {
      if (!require_predicate(a, e.args[0], "the operand of 'NOT'", ctx_)) return fail();
      std::vector<ir::Expr> args;
      args.push_back(std::move(a.e));
      t.e = node(Op::Not, std::move(args), Dim::none(), true, loc);
      return t;
    }
    if (!numeric(a, e.args[0], "the operand of '-'")) return fail();
    const Dim d = a.e.dim;
    t.unitless_literal = a.unitless_literal;
    std::vector<ir::Expr> args;
    args.push_back(std::move(a.e));
    t.e = node(Op::Neg, std::move(args), d, false, loc);
    t.unitless_literal = t.unitless_literal && is_plain_const(t.e);
    return t;
  }

  static bool is_chain(ast::BinaryOp op) {
    using B = ast::BinaryOp;
    return op == B::Add || op == B::Sub || op == B::Mul || op == B::Div || op == B::And ||
           op == B::Or;
  }

  // A chain of one precedence level (ops[i - 1] stands before args[i]) becomes one n-ary node:
  // a sum +(a, neg(b), ...), a product *(...) in which each `/` divides the product so far, a
  // conjunction, a disjunction. Units and messages are those of the left fold of binary steps;
  // the first failing step is reported, over the range from the chain's start to its operand.
  Typed chain(const ast::Expr& e, const ir::SourceLoc& loc) {
    std::vector<Typed> v;
    v.reserve(e.args.size());
    bool ok = true;
    for (const auto& a : e.args) {
      v.push_back(lower(a));
      ok = ok && v.back().ok;
    }
    if (!ok) return fail();
    auto opname = [&](std::size_t i) {
      return std::string("'") + ast::op_spelling(op_before(e, i == 0 ? 1 : i)) + "'";
    };
    auto side = [&](std::size_t i) {
      return (i == 0 ? "the left operand of " : "the right operand of ") + opname(i);
    };
    const ast::BinaryOp kind = op_before(e, 1);
    if (kind == ast::BinaryOp::And || kind == ast::BinaryOp::Or) {
      std::vector<ir::Expr> args;
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!require_predicate(v[i], e.args[i], side(i), ctx_)) return fail();
        args.push_back(std::move(v[i].e));
      }
      Typed t;
      t.e = node(kind == ast::BinaryOp::And ? Op::And : Op::Or, std::move(args), Dim::none(), true,
                 loc);
      return t;
    }
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!numeric(v[i], e.args[i], side(i))) return fail();
    bool literal = true;
    for (const auto& t : v) literal = literal && t.unitless_literal;
    auto r = kind == ast::BinaryOp::Add || kind == ast::BinaryOp::Sub ? sum(e, v, loc)
                                                                      : product(e, v, loc);
    if (!r) return fail();  // reported
    Typed t;
    t.e = std::move(*r);
    t.unitless_literal = literal && is_plain_const(t.e);
    return t;
  }

  // The operator before operand i >= 1 (an AST built without `ops` is binary: e.binary).
  static ast::BinaryOp op_before(const ast::Expr& e, std::size_t i) {
    return i - 1 < e.ops.size() ? e.ops[i - 1] : e.binary;
  }
  dsl::SourceRange step_range(const ast::Expr& e, std::size_t i) const {
    return e.args.front().range.to(e.args[i].range);
  }

  std::optional<ir::Expr> sum(const ast::Expr& e, std::vector<Typed>& v, const ir::SourceLoc& loc) {
    Dim dim;
    if (const std::size_t bad = unify_all(v, dim); bad < v.size()) {
      ctx_.diagnostics.report(
          DiagKind::UnitMismatch, step_range(e, bad),
          "the operands of '" + std::string(ast::op_spelling(op_before(e, bad))) +
              "' have different units: " + dim_text(dim) + " and " + dim_text(v[bad].e.dim));
      return std::nullopt;
    }
    std::vector<ir::Expr> args;
    args.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i > 0 && op_before(e, i) == ast::BinaryOp::Sub) {
        std::vector<ir::Expr> one;
        one.push_back(std::move(v[i].e));
        args.push_back(node(Op::Neg, std::move(one), dim, false, ctx_.loc(e.args[i].range)));
      } else {
        args.push_back(std::move(v[i].e));
      }
    }
    return node(Op::Add, std::move(args), dim, false, loc);
  }

  std::optional<ir::Expr> product(const ast::Expr& e, std::vector<Typed>& v,
                                  const ir::SourceLoc& loc) {
    Dim dim = v[0].e.dim;
    std::vector<ir::Expr> factors;
    factors.push_back(std::move(v[0].e));
    for (std::size_t i = 1; i < v.size(); ++i) {
      const bool divide = op_before(e, i) == ast::BinaryOp::Div;
      const auto d = checked_product(dim, v[i].e.dim, divide);
      if (!d) {
        ctx_.diagnostics.report(DiagKind::InvalidExponent, step_range(e, i),
                                "the unit of this product has powers beyond 32");
        return std::nullopt;
      }
      if (!divide) {
        factors.push_back(std::move(v[i].e));
      } else {
        ir::Expr left = factors.size() == 1 ? std::move(factors[0])
                                            : node(Op::Mul, std::move(factors), dim, false,
                                                   ctx_.loc(step_range(e, i - 1)));
        std::vector<ir::Expr> two;
        two.push_back(std::move(left));
        two.push_back(std::move(v[i].e));
        factors.clear();
        factors.push_back(node(Op::Div, std::move(two), *d, false, ctx_.loc(step_range(e, i))));
      }
      dim = *d;
    }
    if (factors.size() == 1) return std::move(factors[0]);
    return node(Op::Mul, std::move(factors), dim, false, loc);
  }

  Typed binary(const ast::Expr& e, const ir::SourceLoc& loc) {
    Typed a = lower(e.args[0]);
    Typed b = lower(e.args[1]);
    if (!a.ok || !b.ok) return fail();
    const std::string opname = std::string("'") + ast::op_spelling(e.binary) + "'";
    Typed t;
    Op op = Op::Add;
    Dim dim;
    bool boolean = false;
    switch (e.binary) {
      case ast::BinaryOp::Lt:
      case ast::BinaryOp::Le:
      case ast::BinaryOp::Gt:
      case ast::BinaryOp::Ge:
      case ast::BinaryOp::Eq:
      case ast::BinaryOp::Ne:
        if (!numeric(a, e.args[0], "the left operand of " + opname) ||
            !numeric(b, e.args[1], "the right operand of " + opname) ||
            !unify(a, b, e, "the operands of " + opname))
          return fail();
        op = e.binary == ast::BinaryOp::Lt   ? Op::Lt
             : e.binary == ast::BinaryOp::Le ? Op::Le
             : e.binary == ast::BinaryOp::Gt ? Op::Gt
             : e.binary == ast::BinaryOp::Ge ? Op::Ge
             : e.binary == ast::BinaryOp::Eq ? Op::Eq
                                             : Op::Ne;
        boolean = true;
        break;
      case ast::BinaryOp::Pow: {
        if (!numeric(a, e.args[0], "the base of '^'") ||
            !numeric(b, e.args[1], "the exponent of '^'"))
          return fail();
        if (b.unitless_literal) b.e.dim = Dim::none();
        if (!b.e.dim.dimensionless())
          return mismatch(e.args[1], "the exponent of '^'", b.e.dim, "1");
        op = Op::Pow;
        if (!a.e.dim.dimensionless()) {
          const double n = b.e.value;
          if (!b.unitless_literal || n != std::round(n) || std::abs(n) > kMaxDimPower) {
            const std::string found = !b.unitless_literal  ? "a computed value"
                                      : n != std::round(n) ? "a non-integer number"
                                                           : "an integer beyond 32";
            ctx_.diagnostics.report(DiagKind::InvalidExponent, e.args[1].range,
                                    "the exponent of a base with unit " + dim_text(a.e.dim) +
                                        " must be an integer literal (found " + found +
                                        "), within [-32, 32]");
            return fail();
          }
          auto powered = checked_power(a.e.dim, static_cast<int>(n));
          if (powered) dim = *powered;
          if (!powered) {
            ctx_.diagnostics.report(DiagKind::InvalidExponent, e.args[1].range,
                                    "the unit of this power has powers beyond 32");
            return fail();
          }
        }
        t.unitless_literal = a.unitless_literal && b.unitless_literal;
        break;
      }
      default:  // + - * / AND OR: chain()
        return fail();
    }
    std::vector<ir::Expr> args;
    args.reserve(2);
    args.push_back(std::move(a.e));
    args.push_back(std::move(b.e));
    t.e = node(op, std::move(args), dim, boolean, loc);
    t.unitless_literal = t.unitless_literal && is_plain_const(t.e);
    return t;
  }

  bool numeric(const Typed& t, const ast::Expr& where, const std::string& what) {
    if (!t.e.boolean) return true;
    ctx_.diagnostics.report(DiagKind::PredicateExpected, where.range,
                            what + " must be a number, found a condition");
    return false;
  }

  // Operands that must share a unit, as a left fold of unify(): the first with a unit fixes
  // it (`dim`), unitless literals take it. Returns the first operand whose unit differs, or
  // v.size().
  static std::size_t unify_all(std::vector<Typed>& v, Dim& dim) {
    std::optional<Dim> d;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i].unitless_literal) continue;
      if (!d) d = v[i].e.dim;
      if (v[i].e.dim != *d) {
        dim = *d;
        return i;
      }
    }
    for (auto& t : v)
      if (d && t.unitless_literal) t.e.dim = *d;
    dim = d.value_or(v[0].e.dim);
    return v.size();
  }

  // Operands that must share a unit; a unitless literal takes the other side's.
  bool unify(Typed& a, Typed& b, const ast::Expr& where, const std::string& what) {
    if (a.unitless_literal && !b.unitless_literal) a.e.dim = b.e.dim;
    if (b.unitless_literal && !a.unitless_literal) b.e.dim = a.e.dim;
    if (a.e.dim == b.e.dim) return true;
    ctx_.diagnostics.report(
        DiagKind::UnitMismatch, where.range,
        what + " have different units: " + dim_text(a.e.dim) + " and " + dim_text(b.e.dim));
    return false;
  }

  Typed mismatch(const ast::Expr& where, const std::string& what, Dim found,
                 const std::string& expected) {
    ctx_.diagnostics.report(DiagKind::UnitMismatch, where.range,
                            what + " has unit " + dim_text(found) + ", expected " + expected);
    return fail();
  }

  const Scope& scope_;
  ExprContext& ctx_;
};

}  // namespace

// The one nesting limit holds for the lowered tree too (a `-` operand is a `neg` level more
// than the source counted): what the compiler writes the reader accepts.
Typed lower_expr(const ast::Expr& e, const Scope& scope, ExprContext& ctx) {
  Typed t = Lowerer(scope, ctx).lower(e);
  if (t.ok && ir::expr_depth(t.e) > ir::kMaxExprDepth) {
    ctx.diagnostics.report(
        DiagKind::NestingTooDeep, e.range,
        "expression nested more than " + std::to_string(ir::kMaxExprDepth) + " levels deep");
    t.ok = false;
  }
  return t;
}

bool require_dim(Typed& t, ir::Dim dim, const ast::Expr& where, const std::string& what,
                 ExprContext& ctx) {
  if (!t.ok) return false;
  if (t.e.boolean) {
    ctx.diagnostics.report(
        DiagKind::PredicateExpected, where.range,
        what + " must be a number with unit " + dim_text(dim) + ", found a condition");
    return false;
  }
  if (t.unitless_literal) t.e.dim = dim;
  if (t.e.dim == dim) return true;
  ctx.diagnostics.report(DiagKind::UnitMismatch, where.range,
                         what + " has unit " + dim_text(t.e.dim) + ", expected " + dim_text(dim));
  return false;
}

bool require_predicate(const Typed& t, const ast::Expr& where, const std::string& what,
                       ExprContext& ctx) {
  if (!t.ok) return false;
  if (t.e.boolean) return true;
  ctx.diagnostics.report(DiagKind::PredicateExpected, where.range,
                         what + " must be a condition, found a number");
  return false;
}

}  // namespace mmca::compiler::detail
