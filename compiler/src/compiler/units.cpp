// Units of the source: resolved to a dimension and a factor to SI, with the exponents checked.
#include <cmath>

#include "internal.hpp"

namespace mmca::compiler::detail {

using ir::Dim;

std::optional<Dim> checked_product(Dim a, Dim b, bool divide) {
  for (std::size_t i = 0; i < a.exp.size(); ++i) {
    const int e = int{a.exp[i]} + (divide ? -int{b.exp[i]} : int{b.exp[i]});
    if (e < -kMaxDimPower || e > kMaxDimPower) return std::nullopt;
    a.exp[i] = static_cast<std::int8_t>(e);
  }
  return a;
}

std::optional<Dim> checked_power(Dim a, int n) {
  for (auto& x : a.exp) {
    const long e = long{x} * n;
    if (e < -kMaxDimPower || e > kMaxDimPower) return std::nullopt;
    x = static_cast<std::int8_t>(e);
  }
  return a;
}

std::optional<ir::Unit> resolve_unit(const ast::Unit& unit, dsl::DiagnosticEngine& diagnostics) {
  ir::Unit u{Dim::none(), 1.0};
  for (const auto& f : unit.factors) {
    auto base = ir::lookup_unit(f.name);
    if (!base) return std::nullopt;  // reported by the parser
    auto powered = checked_power(base->dim, f.exponent);
    auto dim = powered ? checked_product(u.dim, *powered, false) : std::nullopt;
    if (!dim) {
      diagnostics.report(DiagKind::InvalidExponent, unit.range,
                         "this unit has powers beyond 32 (of m, kg, s or rad)");
      return std::nullopt;
    }
    u.dim = *dim;
    u.to_si *= std::pow(base->to_si, f.exponent);
  }
  if (!std::isfinite(u.to_si) || u.to_si == 0.0) {
    diagnostics.report(DiagKind::InvalidExponent, unit.range,
                       "this unit's factor to SI is not representable as a number");
    return std::nullopt;
  }
  return u;
}

std::string unit_text(const dsl::SourceManager& sources, const ast::Unit& unit) {
  std::string_view t = sources.text(unit.range);
  return t.empty() ? std::string("1") : std::string(t);
}

std::string dim_text(ir::Dim dim) {
  if (dim.dimensionless()) return "1 (dimensionless)";
  return ir::to_string(dim);
}

}  // namespace mmca::compiler::detail
