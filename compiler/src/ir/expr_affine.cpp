// affine_form(): c + sum a_i x_i + sum b_j u_j, or the smallest subexpression that is not affine.
#include <cmath>
#include <stdexcept>
#include <string>

#include "mmca/ir/expr.hpp"

namespace mmca::ir {
namespace {

struct Builder {
  int num_vars;
  int num_inputs;
  AffineResult failure;

  bool fail(const Expr& e, std::string reason) {
    failure.culprit = &e;
    failure.reason = std::move(reason);
    return false;
  }

  static bool is_constant(const AffineForm& f) {
    for (double c : f.var_coeffs)
      if (c != 0.0) return false;
    for (double c : f.input_coeffs)
      if (c != 0.0) return false;
    return true;
  }

  AffineForm zero() const {
    AffineForm f;
    f.var_coeffs.assign(static_cast<std::size_t>(num_vars), 0.0);
    f.input_coeffs.assign(static_cast<std::size_t>(num_inputs), 0.0);
    return f;
  }

  static void scale(AffineForm& f, double k) {
    f.constant *= k;
    for (double& c : f.var_coeffs) c *= k;
    for (double& c : f.input_coeffs) c *= k;
  }
  static void add_to(AffineForm& f, const AffineForm& g, double k) {
    f.constant += k * g.constant;
    for (std::size_t i = 0; i < f.var_coeffs.size(); ++i) f.var_coeffs[i] += k * g.var_coeffs[i];
    for (std::size_t i = 0; i < f.input_coeffs.size(); ++i)
      f.input_coeffs[i] += k * g.input_coeffs[i];
  }

  // Constant subtrees are folded with the pointwise semantics of CompiledExpr.
  static double fold(const Expr& op, const std::vector<double>& args) {
    Expr e = op;
    for (std::size_t i = 0; i < e.args.size(); ++i) {
      Expr c;
      c.op = Op::Const;
      c.value = args[i];
      e.args[i] = c;
    }
    return CompiledExpr(e).eval({});
  }

  bool build(const Expr& e, AffineForm& out) {
    if (!arity_fits(e.op, e.args.size()))
      throw std::invalid_argument(std::string("affine_form: operator '") + op_name(e.op) +
                                  "' has " + std::to_string(e.args.size()) + " arguments");
    out = zero();
    switch (e.op) {
      case Op::Const:
        if (e.boolean) return fail(e, "a truth value is not a quantity");
        out.constant = e.value;
        return true;
      case Op::Var:
      case Op::Input: {
        const bool var = e.op == Op::Var;
        const int n = var ? num_vars : num_inputs;
        if (e.index < 0 || e.index >= n)
          throw std::invalid_argument(std::string("affine_form: ") + (var ? "variable" : "input") +
                                      " index " + std::to_string(e.index) + " but " +
                                      std::to_string(n) + " were declared");
        (var ? out.var_coeffs : out.input_coeffs)[static_cast<std::size_t>(e.index)] = 1.0;
        return true;
      }
      case Op::InNode:
        return fail(e, "a node predicate is not a quantity");
      default:
        break;
    }
    if (e.boolean || (e.op >= Op::Lt && e.op <= Op::Or) || e.op == Op::Not)
      return fail(e, std::string("'") + op_name(e.op) + "' gives a truth value, not a quantity");

    std::vector<AffineForm> a(e.args.size());
    for (std::size_t i = 0; i < e.args.size(); ++i)
      if (!build(e.args[i], a[i])) return false;  // the culprit lies deeper
    bool all_const = true;
    for (const auto& f : a) all_const = all_const && is_constant(f);

    switch (e.op) {
      case Op::Neg:
        out = a[0];
        scale(out, -1.0);
        return true;
      case Op::Add:
      case Op::Sub:
        out = a[0];
        for (std::size_t i = 1; i < a.size(); ++i) add_to(out, a[i], e.op == Op::Add ? 1.0 : -1.0);
        return true;
      case Op::Mul:  // a left fold: at most one factor may be non-constant
        out = a[0];
        for (std::size_t i = 1; i < a.size(); ++i) {
          if (is_constant(out)) {
            const double k = out.constant;
            out = a[i];
            scale(out, k);
          } else if (is_constant(a[i])) {
            scale(out, a[i].constant);
          } else {
            return fail(e, "product of two non-constant factors");
          }
        }
        return true;
      case Op::Div:
        if (!is_constant(a[1])) return fail(e, "division by a non-constant expression");
        if (a[1].constant == 0.0) return fail(e, "division by zero");
        out = a[0];
        scale(out, 1.0 / a[1].constant);
        return true;
      case Op::Pow:
        if (!is_constant(a[1])) return fail(e, "non-constant exponent");
        if (a[1].constant == 1.0) {
          out = a[0];
          return true;
        }
        if (a[1].constant == 0.0) {  // x^0 = 1
          out.constant = 1.0;
          return true;
        }
        if (!all_const) return fail(e, "power of a non-constant base");
        break;
      default:
        if (!all_const)
          return fail(e, std::string(op_name(e.op)) + "() of a non-constant argument");
        break;
    }
    std::vector<double> values;
    values.reserve(a.size());
    for (const auto& f : a) values.push_back(f.constant);
    out.constant = fold(e, values);
    return true;
  }
};

}  // namespace

AffineResult affine_form(const Expr& e, int num_vars, int num_inputs) {
  if (num_vars < 0 || num_inputs < 0)
    throw std::invalid_argument("affine_form: negative number of variables or inputs");
  Builder b{num_vars, num_inputs, {}};
  AffineForm f;
  if (b.build(e, f)) {
    AffineResult r;
    r.form = std::move(f);
    return r;
  }
  return std::move(b.failure);
}

}  // namespace mmca::ir
