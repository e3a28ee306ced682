// Physical dimensions of IR quantities.
//
// Every quantity in the IR is stored in SI (angles in rad) and carries its dimension as integer
// exponents of the base units m, kg, s and rad. Angle is kept as a dimension of its own so that
// the compiler can tell `90 deg` from `90 m` ("unit not convertible"); `1` is dimensionless.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace mmca::ir {

struct Dim {
  // Exponents of m, kg, s, rad.
  std::array<std::int8_t, 4> exp{0, 0, 0, 0};

  static constexpr Dim none() { return Dim{}; }
  static constexpr Dim length() { return Dim{{1, 0, 0, 0}}; }
  static constexpr Dim mass() { return Dim{{0, 1, 0, 0}}; }
  static constexpr Dim time() { return Dim{{0, 0, 1, 0}}; }
  static constexpr Dim angle() { return Dim{{0, 0, 0, 1}}; }

  constexpr bool dimensionless() const { return exp == std::array<std::int8_t, 4>{0, 0, 0, 0}; }
  friend constexpr bool operator==(const Dim&, const Dim&) = default;
  friend constexpr Dim operator*(Dim a, Dim b) {
    for (int i = 0; i < 4; ++i) a.exp[i] = static_cast<std::int8_t>(a.exp[i] + b.exp[i]);
    return a;
  }
  friend constexpr Dim operator/(Dim a, Dim b) {
    for (int i = 0; i < 4; ++i) a.exp[i] = static_cast<std::int8_t>(a.exp[i] - b.exp[i]);
    return a;
  }
  constexpr Dim pow(int n) const {
    Dim r = *this;
    for (auto& e : r.exp) e = static_cast<std::int8_t>(e * n);
    return r;
  }
};

/// A unit as written in source: its dimension and the factor that converts a value to SI.
/// `deg` is {angle, pi/180}; `mm` is {length, 1e-3}; `Hz` is {time^-1, 1}.
struct Unit {
  Dim dim;
  double to_si = 1.0;
};

/// Canonical SI spelling of a dimension, e.g. "m", "rad/s", "kg*m^2/s^2", "1/s", "1".
std::string to_string(Dim dim);

/// Parses a canonical SI spelling as produced by to_string (used by the IR reader).
std::optional<Dim> parse_dim(std::string_view text);

/// Looks up one unit name of the language (`1 m mm cm rad deg s ms Hz kg N Nm`).
std::optional<Unit> lookup_unit(std::string_view name);

}  // namespace mmca::ir
