// The automaton's cycle, one rule for everything that reads a program: the runtime runs at it,
// and reach, the guard pass and the simulator decide the spec at the same instants
// (docs/language.md 5.6). A spec without a channel RATE still cycles: at kDefaultCycleRateHz.
#pragma once

#include <cstdint>

namespace mmca::ir {

struct Program;

/// The rate of a spec whose interface declares no channel rate, Hz.
inline constexpr double kDefaultCycleRateHz = 100.0;

/// The rate a program cycles at: `requested_hz` when > 0 (a run's --rate), else the fastest
/// channel rate, else kDefaultCycleRateHz.
double cycle_rate_hz(const Program& program, double requested_hz = 0.0);

/// The period the runtime counts in: a whole number of nanoseconds, llround(1e9 / rate).
std::int64_t cycle_period_ns(double rate_hz);

/// cycle_period_ns in seconds: the period the analyses must use to see the runtime's instants.
double cycle_period_s(double rate_hz);

}  // namespace mmca::ir
