// Expressions: precedence climbing with n-ary chains and a bounded nesting depth.
#include "parser_impl.hpp"

namespace mmca::dsl::detail {

ast::Expr Parser::make_error(std::uint32_t begin) {
  ast::Expr e;
  e.kind = ast::Expr::Kind::Error;
  e.range = {file_, begin, std::max(begin, prev_end_)};
  return e;
}
ast::Expr Parser::make_binary(ast::BinaryOp op, ast::Expr lhs, ast::Expr rhs) {
  ast::Expr e;
  e.kind = ast::Expr::Kind::Binary;
  e.binary = op;
  e.range = lhs.range.to(rhs.range);
  e.args.reserve(2);
  e.args.push_back(std::move(lhs));
  e.args.push_back(std::move(rhs));
  e.ops.push_back(op);
  return e;
}
ast::Expr Parser::make_unary(ast::UnaryOp op, ast::Expr arg, std::uint32_t begin) {
  ast::Expr e;
  e.kind = ast::Expr::Kind::Unary;
  e.unary = op;
  e.range = {file_, begin, arg.range.end};
  e.args.push_back(std::move(arg));
  return e;
}
namespace {
struct DepthGuard {
  int& d;
  explicit DepthGuard(int& depth) : d(depth) { ++d; }
  ~DepthGuard() { --d; }
};
}  // namespace

// A chain `a + b - c` (or `p AND q AND r`) is one n-ary node: one level of nesting however
// long, so that 30,000 `+` are one level, like the IR's n-ary node they become. A `/` in a
// product is one more level (division is binary: it nests the product so far).
struct Parser::ChainGuard {
  int& d;
  int n = 0;
  explicit ChainGuard(int& depth) : d(depth) {}
  ~ChainGuard() { d -= n; }
  void add() {
    ++d;
    ++n;
  }
  void reset() {
    d -= n;
    n = 0;
  }
};
// One more level for the chain; false (reported, and the rest of the chain parsed at its own
// depth) when no room is left for the next operand's own level.
bool Parser::chain_level(ChainGuard& chain) {
  chain.add();
  if (depth_ < kMaxDepth) return true;
  error(DiagKind::NestingTooDeep, range(cur()),
        "expression nested more than " + std::to_string(kMaxDepth) + " levels deep");
  chain.reset();
  return false;
}
// first { op operand }: `to_op` maps the current token to the chain's operator (or nothing).
template <class ToOp, class Operand>
ast::Expr Parser::parse_chain(ast::Expr first, ToOp to_op, Operand operand) {
  std::optional<ast::BinaryOp> op = to_op(kind());
  if (!op) return first;
  const std::uint32_t begin = first.range.begin;
  ast::Expr chain;
  chain.kind = ast::Expr::Kind::Binary;
  chain.binary = *op;
  chain.args.push_back(std::move(first));
  ChainGuard guard(depth_);
  bool ok = chain_level(guard);
  for (; op; op = to_op(kind())) {
    advance();
    if (ok && *op == ast::BinaryOp::Div) ok = chain_level(guard);
    ast::Expr rhs = operand();
    chain.ops.push_back(*op);
    chain.args.push_back(std::move(rhs));
  }
  if (!ok) return make_error(begin);
  chain.range = chain.args.front().range.to(chain.args.back().range);
  return chain;
}
bool Parser::too_deep() {
  if (depth_ <= kMaxDepth) return false;
  error(DiagKind::NestingTooDeep, range(cur()),
        "expression nested more than " + std::to_string(kMaxDepth) + " levels deep");
  return true;
}

ast::Expr Parser::parse_or() {
  return parse_chain(
      parse_and(),
      [](TK k) { return k == TK::KwOr ? std::optional(ast::BinaryOp::Or) : std::nullopt; },
      [this] { return parse_and(); });
}
ast::Expr Parser::parse_and() {
  return parse_chain(
      parse_not(),
      [](TK k) { return k == TK::KwAnd ? std::optional(ast::BinaryOp::And) : std::nullopt; },
      [this] { return parse_not(); });
}
ast::Expr Parser::parse_not() {
  if (at(TK::KwNot)) {
    DepthGuard g(depth_);
    if (too_deep()) return make_error(cur().offset);
    const std::uint32_t begin = advance().offset;
    return make_unary(ast::UnaryOp::Not, parse_not(), begin);
  }
  return parse_cmp();
}
ast::Expr Parser::parse_cmp() {
  ast::Expr lhs = parse_sum();
  ast::BinaryOp op;
  switch (kind()) {
    case TK::Less:
      op = ast::BinaryOp::Lt;
      break;
    case TK::LessEqual:
      op = ast::BinaryOp::Le;
      break;
    case TK::Greater:
      op = ast::BinaryOp::Gt;
      break;
    case TK::GreaterEqual:
      op = ast::BinaryOp::Ge;
      break;
    case TK::EqualEqual:
      op = ast::BinaryOp::Eq;
      break;
    case TK::NotEqual:
      op = ast::BinaryOp::Ne;
      break;
    default:
      return lhs;
  }
  advance();
  ast::Expr e = make_binary(op, std::move(lhs), parse_sum());
  switch (kind()) {
    case TK::Less:
    case TK::LessEqual:
    case TK::Greater:
    case TK::GreaterEqual:
    case TK::EqualEqual:
    case TK::NotEqual:
      error_here("comparisons do not chain: write 'a < b AND b < c'");
      break;
    default:
      break;
  }
  return e;
}
ast::Expr Parser::parse_sum() {
  return parse_chain(
      parse_prod(),
      [](TK k) -> std::optional<ast::BinaryOp> {
        if (k == TK::Plus) return ast::BinaryOp::Add;
        if (k == TK::Minus) return ast::BinaryOp::Sub;
        return std::nullopt;
      },
      [this] { return parse_prod(); });
}
ast::Expr Parser::parse_prod() {
  return parse_chain(
      parse_unary(),
      [](TK k) -> std::optional<ast::BinaryOp> {
        if (k == TK::Star) return ast::BinaryOp::Mul;
        if (k == TK::Slash) return ast::BinaryOp::Div;
        return std::nullopt;
      },
      [this] { return parse_unary(); });
}
ast::Expr Parser::parse_unary() {
  if (at(TK::Minus)) {
    DepthGuard g(depth_);
    if (too_deep()) return make_error(cur().offset);
    const std::uint32_t begin = advance().offset;
    return make_unary(ast::UnaryOp::Neg, parse_unary(), begin);
  }
  return parse_power();
}
ast::Expr Parser::parse_power() {
  ast::Expr base = parse_atom();
  if (at(TK::Caret)) {
    DepthGuard g(depth_);
    if (too_deep()) return make_error(cur().offset);
    advance();
    return make_binary(ast::BinaryOp::Pow, std::move(base), parse_unary());
  }
  return base;
}
// Nesting (parentheses, calls, prefix operators, exponents) is bounded so that hostile input
// cannot exhaust the stack: depth_ counts the open constructs.
ast::Expr Parser::parse_atom() {
  DepthGuard g(depth_);
  const std::uint32_t begin = cur().offset;
  if ((at(TK::LParen) || at(TK::Identifier)) && too_deep()) return make_error(begin);
  ast::Expr e;
  switch (kind()) {
    case TK::Number:
      e.kind = ast::Expr::Kind::Number;
      if (!parse_quantity(e.number, "a number")) e.kind = ast::Expr::Kind::Error;
      break;
    case TK::Identifier: {
      const Token& t = advance();
      e.name = {text(t), range(t)};
      e.kind = ast::Expr::Kind::Name;
      if (at(TK::LParen)) {
        advance();
        e.kind = ast::Expr::Kind::Call;
        if (!at(TK::RParen)) {
          for (;;) {
            e.args.push_back(parse_expr());
            if (!accept(TK::Comma)) break;
          }
        }
        if (!expect(TK::RParen, "to close the argument list")) e.kind = ast::Expr::Kind::Error;
      }
      break;
    }
    case TK::LParen: {
      advance();
      e = parse_expr();
      if (!expect(TK::RParen, "to close the parenthesis")) return make_error(begin);
      e.range = from(begin);  // the parentheses belong to the range
      return e;
    }
    case TK::KwTrue:
    case TK::KwFalse:
      e.kind = ast::Expr::Kind::Bool;
      e.boolean = at(TK::KwTrue);
      advance();
      break;
    default: {
      std::string found = describe(cur());
      if (is_keyword(kind()) && kind() != TK::KwEnd) found += " (a reserved keyword)";
      error_here("expected an expression, found " + found);
      return make_error(begin);
    }
  }
  e.range = from(begin);
  return e;
}

}  // namespace mmca::dsl::detail
