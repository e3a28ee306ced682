#include "mmca/ir/bounds.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mmca::ir {

namespace {
enum class Parsed { Number, NotANumber, NotFinite };

// from_chars: no locale, no leading whitespace, the whole text or nothing. "nan", "inf" and
// numbers beyond a double (1e999) are numbers that are not finite.
Parsed parse_number(std::string_view text, double& v) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || end != text.data() + text.size()) return Parsed::NotANumber;
  if (ec == std::errc::result_out_of_range || !std::isfinite(v)) return Parsed::NotFinite;
  return ec == std::errc() ? Parsed::Number : Parsed::NotANumber;
}
}  // namespace

std::optional<double> parse_finite(std::string_view text) {
  double v = 0.0;
  if (parse_number(text, v) != Parsed::Number) return std::nullopt;
  return v;
}

namespace {
std::string number_text(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

std::string bounds_text(const Bounds& b) {
  std::string s = b.integer ? "an integer in " : "";
  s += (b.lo_open ? "(" : "[") + number_text(b.lo) + ", " + number_text(b.hi) + "]";
  if (!b.unit.empty()) s += " " + std::string(b.unit);
  return s;
}

std::string bounds_error(std::string_view text, const Bounds& b) {
  double value = 0.0;
  switch (parse_number(text, value)) {
    case Parsed::NotANumber:
      return "'" + std::string(text) + "' is not a number";
    case Parsed::NotFinite:
      return "'" + std::string(text) + "' is not finite";
    case Parsed::Number:
      break;
  }
  const std::optional<double> v = value;
  if (b.integer && std::floor(*v) != *v) return std::string(text) + " is not an integer";
  const bool below = b.lo_open ? !(*v > b.lo) : *v < b.lo;
  if (!below && !(*v > b.hi)) return {};
  Bounds range = b;
  range.integer = false;  // "3000 is outside [1, 1000]"
  return std::string(text) + " is outside " + bounds_text(range);
}

double parse_bounded(std::string_view name, std::string_view text, const Bounds& b) {
  if (std::string why = bounds_error(text, b); !why.empty())
    throw std::invalid_argument(std::string(name) + "=" + std::string(text) + ": " + why);
  return *parse_finite(text);
}

}  // namespace mmca::ir
