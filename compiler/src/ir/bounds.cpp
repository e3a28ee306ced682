#include "mmca/ir/bounds.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mmca::ir {

std::optional<double> parse_finite(std::string_view text) {
  // from_chars: no locale, no leading whitespace, the whole text or nothing.
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    return std::nullopt;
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
  const std::optional<double> v = parse_finite(text);
  if (!v) return "'" + std::string(text) + "' is not a finite number";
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
