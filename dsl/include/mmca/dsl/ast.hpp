// The abstract syntax tree of one .mmca file, for the whole grammar of docs/language.md.
//
// Every node carries the SourceRange it was parsed from. Identifier texts are views into the
// SourceManager's buffer (which owns the text and outlives the tree); string literals are decoded
// copies. Where the parser recovered from a syntax error it leaves an Error node (an Expr or a
// Value of kind Error) so that later phases can skip it without reporting again.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/dsl/source_manager.hpp"

namespace mmca::dsl::ast {

struct Ident {
  std::string_view text;
  SourceRange range;
};

/// A unit as written: factors name^exponent (a denominator factor has a negative exponent).
/// `1` alone (or `1/s`'s numerator) contributes no factor.
struct UnitFactor {
  std::string_view name;
  int exponent = 1;
  SourceRange range;
};
struct Unit {
  std::vector<UnitFactor> factors;
  SourceRange range;
};

/// `[-] number [unit]`.
struct Quantity {
  double value = 0.0;       // as written, sign applied, in the written unit
  bool is_integer = false;  // the number has no fraction and no exponent
  std::optional<Unit> unit;
  SourceRange range;
};

/// A parameter value in a node: quantity, identifier (a symbol), string, TRUE/FALSE or a list.
struct Value {
  enum class Kind : std::uint8_t { Quantity, Ident, String, Bool, List, Error };
  Kind kind = Kind::Error;
  Quantity quantity;
  Ident ident;
  std::string string;
  bool boolean = false;
  std::vector<Value> list;
  SourceRange range;
};

struct Range {
  Quantity lo;
  Quantity hi;
  SourceRange range;
};

// ---- expressions -------------------------------------------------------------------------------

enum class UnaryOp : std::uint8_t { Neg, Not };
enum class BinaryOp : std::uint8_t { Or, And, Lt, Le, Gt, Ge, Eq, Ne, Add, Sub, Mul, Div, Pow };
const char* op_spelling(BinaryOp op);

struct Expr {
  enum class Kind : std::uint8_t { Number, Name, Call, Unary, Binary, Bool, Error };
  Kind kind = Kind::Error;
  UnaryOp unary = UnaryOp::Neg;
  BinaryOp binary = BinaryOp::Add;
  Quantity number;         // Number
  Ident name;              // Name, Call (the function)
  bool boolean = false;    // Bool
  std::vector<Expr> args;  // Unary: 1, Binary: 2 or more (a chain), Call: the arguments
  // Binary: the operator before args[i] is ops[i - 1] (ops[0] == binary). A chain of one
  // precedence level, `a + b - c` or `p AND q AND r`, is one node with all its operands.
  std::vector<BinaryOp> ops;
  SourceRange range;
};

// ---- headers -----------------------------------------------------------------------------------

struct InterfaceHeader {  // INTERFACE = X;
  Ident name;
  SourceRange range;
};
struct InitNodeHeader {  // INITNODE = X;
  Ident name;
  SourceRange range;
};
struct Import {  // IMPORT "path";
  std::string path;
  SourceRange path_range;
  SourceRange range;
};

// ---- nodes -------------------------------------------------------------------------------------

struct NodeField {  // NAME = X;  TYPE = X;
  Ident value;
  SourceRange range;
};
struct TransitionItem {  // TRANSITION [event] = target;
  Ident event;
  Ident target;
  SourceRange range;
};
struct ParamAssign {  // name = value;
  Ident name;
  Value value;
  SourceRange range;
};
struct Node {
  std::vector<NodeField> names;  // more than one is an error (E0406)
  std::vector<NodeField> types;
  std::vector<TransitionItem> transitions;
  std::vector<ParamAssign> params;
  SourceRange range;  // BEGIN ... END
  SourceRange begin_range;
  bool syntax_error = false;  // the parser recovered inside: later phases skip "missing" checks
};

// ---- INTERFACE declaration ---------------------------------------------------------------------

struct Channel {  // CHANNEL name [size] : unit_list RATE quantity;
  Ident name;
  std::int64_t size = 0;
  SourceRange size_range;
  std::vector<Unit> units;  // one unit (repeated) or one per element
  bool unit_list = false;   // written as [u, u, ...]
  Quantity rate;
  SourceRange range;
};
struct InterfaceDecl {
  Ident name;
  std::vector<Channel> channels;
  SourceRange range;
};

// ---- PRIMITIVE declaration ---------------------------------------------------------------------

struct ParamType {
  enum class Kind : std::uint8_t { Quantity, Symbol, Int, Bool };
  Kind kind = Kind::Quantity;
  Unit unit;  // Quantity
  SourceRange range;
};
struct ParamDecl {  // PARAM name : ptype [IN range] [= value];
  Ident name;
  ParamType type;
  std::optional<Range> range;
  std::optional<Value> default_value;
  SourceRange range_of_decl;
};
struct VarDecl {  // VAR name : unit [IN range];
  Ident name;
  Unit unit;
  std::optional<Range> range;
  SourceRange decl_range;
};
struct InputDecl {  // INPUT name : unit IN range;
  Ident name;
  Unit unit;
  Range range;
  SourceRange decl_range;
};
struct EntryDecl {  // ENTRY var = expr;  or  ENTRY var IN [lo, hi];
  Ident var;
  Expr value;              // the value, or the lower bound of a range reset
  std::optional<Expr> hi;  // present: a range reset (value is its lower bound)
  SourceRange range;
};
struct FlowDecl {  // FLOW var ' = expr;
  Ident var;
  Expr rhs;
  SourceRange range;
};
struct InvariantDecl {  // INVARIANT expr;
  Expr predicate;
  SourceRange range;
};
struct EventDecl {  // [FAULT] EVENT name [WHEN expr];
  Ident name;
  std::optional<Expr> when;
  bool fault = false;  // FAULT EVENT: unmapped, it stops the automaton (a fault), not ignored
  SourceRange range;
};
struct Primitive {
  Ident name;
  std::vector<ParamDecl> params;
  std::vector<VarDecl> vars;
  std::vector<InputDecl> inputs;
  std::vector<EntryDecl> entries;
  std::vector<FlowDecl> flows;
  std::vector<InvariantDecl> invariants;
  std::vector<EventDecl> events;
  SourceRange range;
  bool syntax_error = false;  // the parser recovered inside: nodes of this type are not checked
};

// ---- VERIFY block ------------------------------------------------------------------------------

struct InitItem {  // INIT var = quantity;  |  INIT var IN range;
  Ident var;
  std::optional<Quantity> value;
  std::optional<Range> range;
  SourceRange item_range;
};
struct HorizonItem {  // HORIZON = quantity;
  Quantity value;
  SourceRange range;
};
struct SafeItem {  // SAFE ["label" :] expr;
  std::optional<std::string> label;
  Expr predicate;
  SourceRange range;
};
struct ReachItem {  // REACH node WITHIN quantity;
  Ident node;
  Quantity within;
  SourceRange range;
};
struct SweepItem {  // SWEEP target IN range STEPS int;  target = ident [. ident]
  Ident first;
  std::optional<Ident> second;
  Range range;
  std::int64_t steps = 0;
  SourceRange steps_range;
  SourceRange item_range;
};
struct Verify {
  std::vector<InitItem> inits;
  std::vector<HorizonItem> horizons;
  std::vector<SafeItem> safes;
  std::vector<ReachItem> reaches;
  std::vector<SweepItem> sweeps;
  SourceRange range;
};

// ---- file --------------------------------------------------------------------------------------

/// Every item of one file, by kind, each list in source order.
struct File {
  FileId file = kNoFile;
  std::vector<InterfaceHeader> interface_headers;
  std::vector<InitNodeHeader> initnode_headers;
  std::vector<Import> imports;
  std::vector<Node> nodes;
  std::vector<InterfaceDecl> interfaces;
  std::vector<Primitive> primitives;
  std::vector<Verify> verifies;
};

}  // namespace mmca::dsl::ast
