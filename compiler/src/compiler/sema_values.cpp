// Quantities, ranges and parameter values in SI, shared by the phases of the checker.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sema.hpp"

namespace mmca::compiler::detail {

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

bool in_range(double v, const ir::Range& r) {
  // Bounds and values went through the same unit conversions: allow for their rounding.
  const double tol = 1e-9 * std::max({1.0, std::abs(r.lo), std::abs(r.hi)});
  return v >= r.lo - tol && v <= r.hi + tol;
}

namespace {

std::string value_text(const ast::Value& v) {
  switch (v.kind) {
    case ast::Value::Kind::Quantity:
      return "a number";
    case ast::Value::Kind::Ident:
      return "the name '" + str(v.ident.text) + "'";
    case ast::Value::Kind::String:
      return "a string";
    case ast::Value::Kind::Bool:
      return v.boolean ? "TRUE" : "FALSE";
    case ast::Value::Kind::List:
      return "a list";
    case ast::Value::Kind::Error:
      return "an invalid value";
  }
  return "";
}

}  // namespace

std::optional<double> Sema::quantity_si(const ast::Quantity& q, const ir::Unit& expected,
                                        const std::string& expected_name, const std::string& what) {
  auto finite = [&](double si) -> std::optional<double> {
    if (std::isfinite(si)) return si;
    report(DiagKind::ValueOutOfRange, q.range,
           what + ": '" + str(sources_.text(q.range)) +
               "' is not representable: in SI it overflows a double");
    return std::nullopt;
  };
  if (!q.unit) return finite(q.value * expected.to_si);
  auto u = resolve_unit(*q.unit, diag_);
  if (!u) return std::nullopt;  // unknown unit, reported by the parser
  if (u->dim != expected.dim) {
    report(DiagKind::UnitMismatch, q.range,
           what + ": '" + str(sources_.text(q.range)) + "' is not convertible to " + expected_name +
               " (" + dim_text(u->dim) + " vs " + dim_text(expected.dim) + ")");
    return std::nullopt;
  }
  return finite(q.value * u->to_si);
}

std::optional<ir::Range> Sema::range_si(const ast::Range& r, const ir::Unit& expected,
                                        const std::string& expected_name, const std::string& what) {
  auto lo = quantity_si(r.lo, expected, expected_name, what);
  auto hi = quantity_si(r.hi, expected, expected_name, what);
  if (!lo || !hi) return std::nullopt;
  if (*lo > *hi) {
    report(DiagKind::InvalidRange, r.range, what + ": the lower bound exceeds the upper bound");
    return std::nullopt;
  }
  return ir::Range{*lo, *hi};
}

std::string Sema::shown(double si, const ParamInfo& p) const {
  if (p.ir.kind != ir::ParamKind::Quantity) return format_number(si);
  std::string s = format_number(si / p.unit.to_si);
  if (p.unit_name != "1") s += " " + p.unit_name;
  return s;
}

std::string Sema::shown_range(const ir::Range& r, const ParamInfo& p) const {
  std::string s =
      "[" + format_number(r.lo / p.unit.to_si) + ", " + format_number(r.hi / p.unit.to_si) + "]";
  if (p.ir.kind == ir::ParamKind::Quantity && p.unit_name != "1") s += " " + p.unit_name;
  return s;
}

bool Sema::check_param_range(double si, SourceRange where, const ParamInfo& p,
                             const std::string& who) {
  if (p.ir.range && !in_range(si, *p.ir.range)) {
    report(DiagKind::ValueOutOfRange, where,
           who + ": " + p.ir.name + " = " + shown(si, p) + " is out of its range " +
               shown_range(*p.ir.range, p))
        .note("the range is declared here", p.decl->range_of_decl);
    return false;
  }
  return true;
}

// A Quantity parameter's value: one number or a list of numbers, each in the range.
bool Sema::param_numbers(const ast::Value& v, const ParamInfo& p, const std::string& who,
                         ir::ParamValue& out) {
  const std::string what = who + ": parameter '" + p.ir.name + "'";
  if (v.kind == ast::Value::Kind::Quantity) {
    auto si = quantity_si(v.quantity, p.unit, p.unit_name, what);
    if (!si || !check_param_range(*si, v.range, p, who)) return false;
    out.number = *si;
    return true;
  }
  bool ok = true;
  for (const auto& el : v.list) {
    if (el.kind != ast::Value::Kind::Quantity) {
      report(DiagKind::IllTypedParameter, el.range,
             what + " takes a list of numbers, found " + value_text(el));
      ok = false;
      continue;
    }
    auto si = quantity_si(el.quantity, p.unit, p.unit_name, what);
    if (!si || !check_param_range(*si, el.range, p, who)) {
      ok = false;
      continue;
    }
    out.numbers.push_back(*si);
  }
  if (!ok) return false;
  out.number = out.numbers.empty() ? 0.0 : out.numbers[0];
  return true;
}

std::optional<ir::ParamValue> Sema::param_value(const ast::Value& v, const ParamInfo& p,
                                                const std::string& who) {
  ir::ParamValue out;
  out.name = p.ir.name;
  out.kind = p.ir.kind;
  out.dim = p.ir.dim;
  out.loc = loc_(v.range);
  auto ill = [&](const std::string& expected) -> std::optional<ir::ParamValue> {
    report(DiagKind::IllTypedParameter, v.range,
           who + ": parameter '" + p.ir.name + "' takes " + expected + ", found " + value_text(v))
        .note("'" + p.ir.name + "' declared here", p.decl->range_of_decl);
    return std::nullopt;
  };
  switch (p.ir.kind) {
    case ir::ParamKind::Quantity:
      if (v.kind == ast::Value::Kind::Quantity || v.kind == ast::Value::Kind::List) {
        if (!param_numbers(v, p, who, out)) return std::nullopt;
        return out;
      }
      return ill(std::string("a number in ") + p.unit_name);
    case ir::ParamKind::Symbol:
      if (v.kind == ast::Value::Kind::Ident) {
        out.symbol = str(v.ident.text);
        return out;
      }
      if (v.kind == ast::Value::Kind::String) {
        out.symbol = dsl::valid_utf8(v.string);
        return out;
      }
      return ill("a symbol (a name)");
    case ir::ParamKind::Int:
      if (v.kind == ast::Value::Kind::Quantity && v.quantity.is_integer && !v.quantity.unit) {
        if (!check_param_range(v.quantity.value, v.range, p, who)) return std::nullopt;
        out.number = v.quantity.value;
        return out;
      }
      return ill("an integer without a unit");
    case ir::ParamKind::Bool:
      if (v.kind == ast::Value::Kind::Bool) {
        out.number = v.boolean ? 1.0 : 0.0;
        return out;
      }
      return ill("TRUE or FALSE");
  }
  return std::nullopt;
}

}  // namespace mmca::compiler::detail
