// The arithmetic of the IR's flat evaluators (CompiledExpr in expr.cpp, ExprBlock in
// expr_block.cpp), written once so that they agree bit for bit. X(OP, EXPR): a binary operator
// computes EXPR from the doubles a and b, a unary one from v.
//
// min/max are written out rather than std::fmin/fmax: those may return either zero for
// min(-0, +0), and compilers may swap their operands. Here a tie returns the first operand and a
// NaN operand is ignored (as fmin/fmax do), so every evaluator of the library agrees bit for bit.
#pragma once

#include <cmath>

#define MMCA_IR_BINARY_OPS(X)                \
  X(Add, a + b)                              \
  X(Sub, a - b)                              \
  X(Mul, (a * b))                            \
  X(Div, a / b)                              \
  X(Pow, std::pow(a, b))                     \
  X(Lt, a < b ? 1.0 : 0.0)                   \
  X(Le, a <= b ? 1.0 : 0.0)                  \
  X(Gt, a > b ? 1.0 : 0.0)                   \
  X(Ge, a >= b ? 1.0 : 0.0)                  \
  X(Eq, a == b ? 1.0 : 0.0)                  \
  X(Ne, a != b ? 1.0 : 0.0)                  \
  X(And, (a != 0.0 && b != 0.0) ? 1.0 : 0.0) \
  X(Or, (a != 0.0 || b != 0.0) ? 1.0 : 0.0)  \
  X(Atan2, std::atan2(a, b))                 \
  X(Min, (b < a || std::isnan(a)) ? b : a)   \
  X(Max, (b > a || std::isnan(a)) ? b : a)

#define MMCA_IR_UNARY_OPS(X)   \
  X(Neg, -v)                   \
  X(Not, v == 0.0 ? 1.0 : 0.0) \
  X(Sin, std::sin(v))          \
  X(Cos, std::cos(v))          \
  X(Tan, std::tan(v))          \
  X(Asin, std::asin(v))        \
  X(Acos, std::acos(v))        \
  X(Atan, std::atan(v))        \
  X(Exp, std::exp(v))          \
  X(Log, std::log(v))          \
  X(Sqrt, std::sqrt(v))        \
  X(Abs, std::fabs(v))

namespace mmca::ir::detail {
// Opcodes beyond the Op values: a binary operator whose right (or left) operand is a constant
// carries it as an immediate, saving a push (or a register) and a dispatch.
constexpr unsigned kImmRight = 64;
constexpr unsigned kImmLeft = 128;
}  // namespace mmca::ir::detail
