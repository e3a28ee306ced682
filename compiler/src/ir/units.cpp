// Dimensions and the unit table of the language.
#include "mmca/ir/units.hpp"

#include <cctype>
#include <charconv>
#include <numbers>

namespace mmca::ir {
namespace {

// Base units in the order they are printed: "kg*m^2/s^2", "rad/s", "m*rad".
// Index into Dim::exp (m, kg, s, rad).
struct BaseUnit {
  const char* name;
  int slot;
};
constexpr BaseUnit kPrintOrder[] = {{"kg", 1}, {"m", 0}, {"rad", 3}, {"s", 2}};

void append_factor(std::string& out, const char* name, int power) {
  out += name;
  if (power != 1) {
    out += '^';
    out += std::to_string(power);
  }
}

}  // namespace

std::string to_string(Dim dim) {
  std::string num;
  std::string den;
  for (const auto& b : kPrintOrder) {
    // NOLINTNEXTLINE(bugprone-signed-char-misuse): the exponents are small signed integers
    const int e = dim.exp[static_cast<std::size_t>(b.slot)];
    if (e > 0) {
      if (!num.empty()) num += '*';
      append_factor(num, b.name, e);
    } else if (e < 0) {
      den += '/';
      append_factor(den, b.name, -e);
    }
  }
  // (built by append rather than assignment: gcc 12 warns falsely on `num = "1"` here)
  std::string out = num.empty() ? std::string(1, '1') : std::move(num);
  out += den;
  return out;
}

// Grammar (whitespace allowed around tokens):
//   dim    = factor { ("*" | "/") factor }
//   factor = ("1" | "m" | "kg" | "s" | "rad") [ "^" ["-"] digits ]
// Every factor after a "/" is divided; "1" contributes nothing. Order is free, so that
// hand-written IR like "m/s*kg" is accepted; to_string always prints the canonical order.
std::optional<Dim> parse_dim(std::string_view text) {
  std::size_t pos = 0;
  auto skip_space = [&] {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  };
  int acc[4] = {0, 0, 0, 0};
  bool divide = false;
  bool first = true;
  while (true) {
    skip_space();
    if (!first) {
      if (pos >= text.size()) break;
      if (text[pos] == '*') {
        divide = false;
      } else if (text[pos] == '/') {
        divide = true;
      } else {
        return std::nullopt;
      }
      ++pos;
      skip_space();
    }
    first = false;
    // factor name
    std::size_t start = pos;
    while (pos < text.size() && (std::isalnum(static_cast<unsigned char>(text[pos])))) ++pos;
    const std::string_view name = text.substr(start, pos - start);
    int slot = -1;
    if (name == "m") {
      slot = 0;
    } else if (name == "kg") {
      slot = 1;
    } else if (name == "s") {
      slot = 2;
    } else if (name == "rad") {
      slot = 3;
    } else if (name != "1") {
      return std::nullopt;
    }
    skip_space();
    int power = 1;
    if (pos < text.size() && text[pos] == '^') {
      ++pos;
      skip_space();
      const char* b = text.data() + pos;
      const char* e = text.data() + text.size();
      auto [ptr, ec] = std::from_chars(b, e, power);
      if (ec != std::errc{} || ptr == b || power < -128 || power > 127) return std::nullopt;
      pos += static_cast<std::size_t>(ptr - b);
    }
    if (slot >= 0) {
      acc[slot] += divide ? -power : power;
      if (acc[slot] < -128 || acc[slot] > 127) return std::nullopt;
    }
  }
  Dim d;
  for (int i = 0; i < 4; ++i) d.exp[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(acc[i]);
  return d;
}

std::optional<Unit> lookup_unit(std::string_view name) {
  const Dim force = Dim::mass() * Dim::length() / Dim::time().pow(2);  // N = kg*m/s^2
  if (name == "1") return Unit{Dim::none(), 1.0};
  if (name == "m") return Unit{Dim::length(), 1.0};
  if (name == "mm") return Unit{Dim::length(), 1e-3};
  if (name == "cm") return Unit{Dim::length(), 1e-2};
  if (name == "rad") return Unit{Dim::angle(), 1.0};
  if (name == "deg") return Unit{Dim::angle(), std::numbers::pi / 180.0};
  if (name == "s") return Unit{Dim::time(), 1.0};
  if (name == "ms") return Unit{Dim::time(), 1e-3};
  if (name == "Hz") return Unit{Dim::none() / Dim::time(), 1.0};
  if (name == "kg") return Unit{Dim::mass(), 1.0};
  if (name == "N") return Unit{force, 1.0};
  if (name == "Nm") return Unit{force * Dim::length(), 1.0};  // torque, kg*m^2/s^2
  return std::nullopt;
}

}  // namespace mmca::ir
