// The limits a program must respect, checked by the compiler and by the IR reader alike (one
// set of rules: a hand-edited IR cannot do what a spec cannot), and relied on by the runtime.
#pragma once

namespace mmca::ir {

/// Rates (channels, the engine's cycle) the runtime can represent: the period is a whole number
/// of nanoseconds, from 10 us (100 kHz) to 1,000 s (1 mHz).
inline constexpr double kMinRateHz = 1e-3;
inline constexpr double kMaxRateHz = 1e5;

/// The deepest expression, in levels (expr_depth: an n-ary chain is one level), one limit for
/// the parser (source nesting, E0205), the compiler's lowered trees and the IR reader: every pass
/// that recurses over an expression recurses over its depth only, never over a chain's length.
inline constexpr int kMaxExprDepth = 200;

/// SWEEP axes: 2 to this many steps.
inline constexpr int kMaxSweepSteps = 100000;

}  // namespace mmca::ir
