// Expression trees of the IR, and the expression library the analyses and the runtime share.
//
// An Expr is a small immutable-by-convention tree: parameters have been folded into constants by
// the compiler, every value is in SI, every node keeps its dimension and its source location.
// Variables refer to Program::variables by index, inputs to Node::inputs by index.
//
// The library (compiler/src/expr_*.cpp):
//   - CompiledExpr: a tree flattened once into a postfix program, evaluated without allocation;
//   - derivative(): symbolic partial derivatives, simplified;
//   - eval_interval(): interval evaluation with outward rounding (sound enclosures);
//   - affine_form(): the affine form c + sum a_i x_i + sum b_j u_j, or the culprit subexpression.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mmca/ir/source.hpp"
#include "mmca/ir/units.hpp"

namespace mmca::ir {

enum class Op : std::uint8_t {
  // leaves
  Const,   // value (booleans are 0/1 with Expr::boolean set)
  Var,     // index into Program::variables
  Input,   // index into the enclosing Node::inputs
  InNode,  // VERIFY only: "the automaton is in node `index`" (index -1 means End)
  // unary
  Neg,
  Not,
  // binary arithmetic
  Add,
  Sub,
  Mul,
  Div,
  Pow,
  // comparisons (boolean result)
  Lt,
  Le,
  Gt,
  Ge,
  Eq,
  Ne,
  // logic
  And,
  Or,
  // functions of the language: sin cos tan asin acos atan atan2 exp log sqrt abs min max
  Sin,
  Cos,
  Tan,
  Asin,
  Acos,
  Atan,
  Atan2,
  Exp,
  Log,
  Sqrt,
  Abs,
  Min,
  Max,
};

/// Spelling used in the IR JSON and in printed expressions ("+", "<=", "sin", "AND", ...).
const char* op_name(Op op);
std::optional<Op> op_from_name(const std::string& name);
/// Number of arguments an operator takes (0 for leaves); for an n-ary operator the least, 2.
int op_arity(Op op);
/// The n-ary operators + * AND OR min max take any number n >= 2 of arguments, applied left to
/// right: +(a, b, c) = (a + b) + c bit for bit, so a chain of the source is one node, not a
/// left-leaning tree one level deeper per operator. Subtraction in a sum is a `neg` argument
/// (a - b = a + (-b) exactly in IEEE 754); `-` and `/` remain binary.
bool op_is_nary(Op op);
/// True if operator `op` takes `n` arguments.
bool arity_fits(Op op, std::size_t n);

struct Expr {
  Op op = Op::Const;
  double value = 0.0;    // Const
  int index = -1;        // Var, Input, InNode
  bool boolean = false;  // the expression is a predicate (comparison, logic, TRUE/FALSE)
  Dim dim;               // dimension of the value; dimensionless for predicates
  SourceLoc loc;         // where it was written
  std::vector<Expr> args;

  friend bool operator==(const Expr&, const Expr&) = default;
};

/// Levels of the tree: a leaf is 1, a node 1 + its deepest argument's (an n-ary node is one
/// level whatever its number of arguments). Bounded by kMaxExprDepth (limits.hpp) in every valid
/// program; recursive over depth only.
int expr_depth(const Expr& e);

// ---- construction helpers (dimension bookkeeping is the caller's business) -----------------
Expr make_const(double value, Dim dim = {}, SourceLoc loc = {});
Expr make_bool(bool value, SourceLoc loc = {});
Expr make_var(int index, Dim dim, SourceLoc loc = {});
Expr make_input(int index, Dim dim, SourceLoc loc = {});
/// An operator node. For an n-ary operator a first argument of the same operator is spliced in,
/// so that a left fold stays flat: make_op(Add, {+(a, b), c}) is +(a, b, c) (the same value bit
/// for bit; a later argument is never spliced: a + (b + c) is not (a + b) + c in floating point).
Expr make_op(Op op, std::vector<Expr> args, SourceLoc loc = {});

/// Names used when printing an expression.
struct ExprNames {
  std::span<const std::string> variables;
  std::span<const std::string> inputs;
  std::span<const std::string> nodes;
};
/// Human-readable infix form, e.g. "abs(ex) <= 0.005".
std::string to_string(const Expr& e, const ExprNames& names);

/// Constant folding and algebraic identities (x*1, x+0, 0*x, --x, ...); keeps source locations.
Expr simplify(const Expr& e);

/// Which leaf a derivative is taken with respect to.
enum class LeafKind : std::uint8_t { Var, Input };

/// d e / d (leaf `index`), simplified. Predicates have no derivative (throws
/// std::invalid_argument). abs, min and max are differentiated piecewise (the derivative at a kink
/// is that of one branch).
Expr derivative(const Expr& e, LeafKind kind, int index);

// ---- flat evaluation --------------------------------------------------------------------------

/// The values an expression is evaluated at. x indexes Program::variables, u Node::inputs.
struct EvalPoint {
  std::span<const double> x;
  std::span<const double> u;
  int node = -1;  // current node for InNode
};

/// A tree compiled once into a postfix program over a fixed-size value stack. eval() does not
/// allocate; it is safe to call from a control cycle. Predicates evaluate to 1.0 (true) or 0.0.
class CompiledExpr {
 public:
  CompiledExpr() = default;
  explicit CompiledExpr(const Expr& e);

  /// Throws std::invalid_argument if `at.x` / `at.u` are shorter than the variables / inputs the
  /// expression uses (checked once at entry; the loop itself does no checks and no allocation).
  /// Thread-safe for stack_depth() <= kLocalStack (the stack then lives on the C++ stack).
  double eval(const EvalPoint& at) const;
  bool holds(const EvalPoint& at) const { return eval(at) != 0.0; }
  bool empty() const { return code_.empty(); }
  std::size_t stack_depth() const { return max_depth_; }
  /// Number of variables / inputs the expression needs (largest index used + 1).
  int num_vars() const { return num_vars_; }
  int num_inputs() const { return num_inputs_; }
  /// Number of instructions of the postfix program.
  std::size_t size() const { return code_.size(); }
  static constexpr std::size_t kLocalStack = 64;

 private:
  struct Instr {
    Op op;
    int index;
    double value;
  };
  std::vector<Instr> code_;
  std::size_t max_depth_ = 0;
  int num_vars_ = 0;
  int num_inputs_ = 0;
  mutable std::vector<double> stack_;  // sized once at compile time; eval never grows it
};

// ---- intervals --------------------------------------------------------------------------------

/// A closed interval [lo, hi]; empty when lo > hi. Arithmetic on it rounds outward.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool empty() const { return lo > hi; }
  double width() const { return hi - lo; }
  double mid() const { return 0.5 * (lo + hi); }
  bool contains(double v) const { return lo <= v && v <= hi; }
};

/// Three-valued truth of a predicate over a box.
enum class Truth : std::uint8_t { False, True, Unknown };

struct IntervalBox {
  std::span<const Interval> x;
  std::span<const Interval> u;
  int node = -1;
};

/// A sound enclosure of { e(x, u) : x in box.x, u in box.u } (outward rounded).
Interval eval_interval(const Expr& e, const IntervalBox& box);
/// True if the predicate holds at every point of the box, False if at none, else Unknown.
Truth eval_truth(const Expr& predicate, const IntervalBox& box);

// ---- affine forms -----------------------------------------------------------------------------

/// c + sum_i a[i] x_i + sum_j b[j] u_j (dense coefficient vectors).
struct AffineForm {
  double constant = 0.0;
  std::vector<double> var_coeffs;    // size = number of variables
  std::vector<double> input_coeffs;  // size = number of inputs
};

struct AffineResult {
  std::optional<AffineForm> form;  // set when the expression is affine
  const Expr* culprit = nullptr;   // otherwise: the smallest subexpression that is not affine
  std::string reason;              // e.g. "product of two non-constant factors"
};

AffineResult affine_form(const Expr& e, int num_vars, int num_inputs);

}  // namespace mmca::ir
