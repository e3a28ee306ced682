// The limits a program must respect, checked by the compiler and by the IR reader alike (one
// set of rules: a hand-edited IR cannot do what a spec cannot), and relied on by the runtime.
#pragma once

namespace mmca::ir {

/// Rates (channels, the engine's cycle) the runtime can represent: the period is a whole number
/// of nanoseconds, from 10 us (100 kHz) to 1,000 s (1 mHz).
inline constexpr double kMinRateHz = 1e-3;
inline constexpr double kMaxRateHz = 1e5;

/// The deepest expression tree: the front end bounds nesting and operator chains to fewer
/// levels, so everything the compiler writes the reader accepts.
inline constexpr int kMaxExprDepth = 1000;

/// SWEEP axes: 2 to this many steps.
inline constexpr int kMaxSweepSteps = 100000;

}  // namespace mmca::ir
