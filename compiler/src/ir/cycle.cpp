#include "mmca/ir/cycle.hpp"

#include <cmath>

#include "mmca/ir/ir.hpp"

namespace mmca::ir {

double cycle_rate_hz(const Program& program, double requested_hz) {
  if (requested_hz > 0.0) return requested_hz;
  const double fastest = program.interface.max_rate_hz();
  return fastest > 0.0 ? fastest : kDefaultCycleRateHz;
}

std::int64_t cycle_period_ns(double rate_hz) {
  return std::llround(1e9 / rate_hz);
}

double cycle_period_s(double rate_hz) {
  return static_cast<double>(cycle_period_ns(rate_hz)) * 1e-9;
}

}  // namespace mmca::ir
