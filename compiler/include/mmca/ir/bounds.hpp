// Admissible values of a number given on a command line or as an interface option: finite and
// in a documented range, else refused with the name, the value and the range. One layer for
// every option of every command (tools' CLI validators and the sim's `--sim KEY=VALUE` table),
// so "nan", "1e10 s" and "0 Hz" get the same clear answer everywhere.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace mmca::ir {

struct Bounds {
  constexpr Bounds(double lo_, double hi_, std::string_view unit_ = {}, bool lo_open_ = false,
                   bool integer_ = false)
      : lo(lo_), hi(hi_), unit(unit_), lo_open(lo_open_), integer(integer_) {}
  double lo = 0.0;
  double hi = 0.0;
  std::string_view unit;  // printed after the range ("s", "Hz"); may be empty
  bool lo_open = false;   // (lo, hi] instead of [lo, hi]
  bool integer = false;   // whole numbers only
};

/// The whole text as a finite number, else nullopt ("nan", "inf", "1e999", "3x" are not).
std::optional<double> parse_finite(std::string_view text);

/// "[0.001, 100000] Hz", "(0, 1e+06] s", "an integer in [1, 1000]".
std::string bounds_text(const Bounds& b);

/// Empty when `text` is an admissible value, else why not ("'nan' is not finite", "'3x' is not a
/// number", "1e+10 is outside (0, 1e+06] s").
std::string bounds_error(std::string_view text, const Bounds& b);

/// The value of `text`; throws std::invalid_argument("NAME=TEXT: why") when it is not admissible.
double parse_bounded(std::string_view name, std::string_view text, const Bounds& b);

}  // namespace mmca::ir
