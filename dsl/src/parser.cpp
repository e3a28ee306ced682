#include "mmca/dsl/parser.hpp"

#include <cctype>
#include <charconv>
#include <iterator>
#include <optional>
#include <string>

#include "mmca/dsl/lexer.hpp"
#include "mmca/ir/limits.hpp"

namespace mmca::dsl {

namespace ast {
const char* op_spelling(BinaryOp op) {
  switch (op) {
    case BinaryOp::Or:
      return "OR";
    case BinaryOp::And:
      return "AND";
    case BinaryOp::Lt:
      return "<";
    case BinaryOp::Le:
      return "<=";
    case BinaryOp::Gt:
      return ">";
    case BinaryOp::Ge:
      return ">=";
    case BinaryOp::Eq:
      return "==";
    case BinaryOp::Ne:
      return "!=";
    case BinaryOp::Add:
      return "+";
    case BinaryOp::Sub:
      return "-";
    case BinaryOp::Mul:
      return "*";
    case BinaryOp::Div:
      return "/";
    case BinaryOp::Pow:
      return "^";
  }
  return "?";
}
}  // namespace ast

namespace {

using TK = TokenKind;
constexpr int kMaxDepth = ir::kMaxExprDepth;  // one limit: parser, compiler, IR reader

// Which block a statement belongs to: decides where error recovery stops.
enum class Block { Top, Node, Interface, Primitive, Verify };

bool is_item_start(TK k) {
  return k == TK::KwBegin || k == TK::KwInterface || k == TK::KwInitnode || k == TK::KwImport ||
         k == TK::KwPrimitive || k == TK::KwVerify;
}

bool is_statement_start(Block b, TK k) {
  switch (b) {
    case Block::Top:
      return false;
    case Block::Node:
      return k == TK::KwName || k == TK::KwType || k == TK::KwTransition;
    case Block::Interface:
      return k == TK::KwChannel;
    case Block::Primitive:
      return k == TK::KwParam || k == TK::KwVar || k == TK::KwInput || k == TK::KwEntry ||
             k == TK::KwFlow || k == TK::KwInvariant || k == TK::KwEvent || k == TK::KwFault;
    case Block::Verify:
      return k == TK::KwInit || k == TK::KwHorizon || k == TK::KwSafe || k == TK::KwReach ||
             k == TK::KwSweep;
  }
  return false;
}

class Parser {
 public:
  // Tokens come from a buffer lexed before, or straight from a lexer (no buffer at all).
  Parser(const TokenBuffer& tokens, DiagnosticEngine& diagnostics)
      : file_(tokens.file), text_(tokens.text), buffer_(&tokens.tokens), diag_(diagnostics) {}
  Parser(Lexer& lexer, DiagnosticEngine& diagnostics)
      : file_(lexer.file()), text_(lexer.text()), lexer_(&lexer), diag_(diagnostics) {}

  ast::File parse_file() {
    ast::File f;
    f.file = file_;
    while (!at(TK::Eof)) {
      panic_ = false;
      const std::size_t before = consumed_;
      switch (kind()) {
        case TK::KwInterface:
          if (kind(1) == TK::Assign)
            parse_interface_header(f);
          else
            f.interfaces.push_back(parse_interface_decl());
          break;
        case TK::KwInitnode:
          parse_initnode_header(f);
          break;
        case TK::KwImport:
          parse_import(f);
          break;
        case TK::KwBegin:
          f.nodes.push_back(parse_node());
          break;
        case TK::KwPrimitive:
          f.primitives.push_back(parse_primitive());
          break;
        case TK::KwVerify:
          f.verifies.push_back(parse_verify());
          break;
        default:
          error_here(
              "expected 'BEGIN', 'INTERFACE', 'INITNODE', 'IMPORT', 'PRIMITIVE' or 'VERIFY', "
              "found " +
              describe(cur()));
          advance();
          while (!at(TK::Eof) && !is_item_start(kind())) advance();
          break;
      }
      if (consumed_ == before) advance();  // never loop without progress
    }
    return f;
  }

  ast::Expr parse_single_expression() {
    ast::Expr e = parse_expr();
    if (!at(TK::Eof)) error_here("expected end of expression, found " + describe(cur()));
    return e;
  }

 private:
  // ---- token access ---------------------------------------------------------------------------
  // A ring of lookahead tokens (the grammar needs two), filled from the source on demand.
  // References returned by tok()/cur() stay valid until the next advance().
  Token pull() const {
    if (lexer_) return lexer_->next();
    const auto& b = *buffer_;
    if (next_ < b.size()) return b[next_++];
    const auto n = static_cast<std::uint32_t>(text_.size());
    return b.empty() ? Token{TK::Eof, n, 0} : b.back();  // a buffer always ends with Eof
  }
  const Token& tok(std::size_t k) const {
    while (count_ <= k) {
      ring_[(head_ + count_) % kRing] = pull();
      ++count_;
    }
    return ring_[(head_ + k) % kRing];
  }
  const Token& cur() const { return tok(0); }
  TK kind(std::size_t k = 0) const { return tok(k).kind; }
  bool at(TK k) const { return cur().kind == k; }
  Token advance() {
    const Token t = cur();
    if (t.kind != TK::Eof) {
      prev_end_ = t.end();
      head_ = (head_ + 1) % kRing;
      --count_;
      ++consumed_;
    }
    return t;
  }
  bool accept(TK k) {
    if (!at(k)) return false;
    advance();
    return true;
  }
  SourceRange range(const Token& t) const { return {file_, t.offset, t.end()}; }
  SourceRange from(std::uint32_t begin) const { return {file_, begin, prev_end_}; }
  std::string_view text(const Token& t) const { return text_.substr(t.offset, t.length); }

  std::string describe(const Token& t) const {
    switch (t.kind) {
      case TK::Eof:
        return "end of file";
      case TK::Identifier: {
        // "begin", "End" where BEGIN or END was meant: keywords are upper case.
        std::string upper(text(t));
        for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        TK kw{};
        const std::string hint = upper != text(t) && keyword_kind(upper, kw)
                                     ? " (keywords are upper case: '" + upper + "')"
                                     : "";
        return "identifier '" + std::string(text(t)) + "'" + hint;
      }
      case TK::Number:
        return "number '" + std::string(text(t)) + "'";
      case TK::String:
        return "string " + std::string(text(t).substr(0, 40));
      default:
        return token_kind_spelling(t.kind);
    }
  }

  // ---- errors ---------------------------------------------------------------------------------
  // In panic mode (after an error, until the parser re-synchronizes) nothing more is reported:
  // one mistake gives one diagnostic, not a cascade.
  Diagnostic* error(DiagKind k, SourceRange where, std::string message) {
    if (panic_) return nullptr;
    panic_ = true;
    return &diag_.report(k, where, std::move(message));
  }
  // At the end of the file, errors point just past the last token (not at a blank last line).
  SourceRange here() const {
    if (at(TK::Eof)) return {file_, prev_end_, prev_end_};
    return range(cur());
  }
  void error_here(std::string message) {
    error(DiagKind::ExpectedToken, here(), std::move(message));
  }
  bool expect(TK k, const char* context) {
    if (accept(k)) return true;
    error_here(std::string("expected ") + token_kind_spelling(k) + " " + context + ", found " +
               describe(cur()));
    return false;
  }
  // A newline between the previous token and the current one: a missing ';' at a line end is
  // reported and treated as present, so the next line still parses.
  bool newline_before_current() const {
    const std::uint32_t b = prev_end_, e = cur().offset;
    for (std::uint32_t i = b; i < e && i < text_.size(); ++i)
      if (text_[i] == '\n' || text_[i] == '\r') return true;
    return false;
  }
  // Ends a statement; on failure skips to the next ';' or statement start of `block`.
  void end_statement(Block block, const char* context) {
    if (!panic_) {
      if (accept(TK::Semicolon)) return;
      error(DiagKind::ExpectedToken, SourceRange{file_, prev_end_, prev_end_},
            std::string("expected ';' ") + context + ", found " + describe(cur()));
      if (newline_before_current() || at(TK::KwEnd) || is_statement_start(block, kind()) ||
          is_item_start(kind())) {
        panic_ = false;  // recovered: the ';' is taken as written
        return;
      }
    }
    sync(block);
  }
  void sync(Block block) {
    while (!at(TK::Eof)) {
      if (accept(TK::Semicolon)) break;
      if (at(TK::KwEnd) || is_item_start(kind()) || is_statement_start(block, kind())) break;
      advance();
    }
    panic_ = false;
  }

  // ---- pieces ---------------------------------------------------------------------------------
  bool parse_ident(ast::Ident& out, const char* what) {
    if (at(TK::Identifier)) {
      const Token& t = advance();
      out = {text(t), range(t)};
      return true;
    }
    std::string found = describe(cur());
    const bool end_for_target =
        kind() == TK::KwEnd && std::string_view(what) == "the target node's name";
    if (end_for_target)
      found += " (a reserved keyword; the terminal node is spelled 'End')";
    else if (is_keyword(kind()))
      found += " (a reserved keyword)";
    error_here(std::string("expected ") + what + ", found " + found);
    if (end_for_target) advance();  // read as End: the node's own END still closes it
    out = {{}, SourceRange{file_, cur().offset, cur().offset}};
    return false;
  }

  bool number_value(const Token& t, double& value, bool& is_integer) {
    std::string_view s = text(t);
    is_integer = s.find_first_of(".eE") == std::string_view::npos;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec == std::errc::result_out_of_range) {
      error(DiagKind::MalformedNumber, range(t), "number '" + std::string(s) + "' is out of range");
      value = 0.0;
      return false;
    }
    if (ec != std::errc() || p != s.data() + s.size()) {
      // The lexer already reported a malformed exponent; parse what is valid.
      value = 0.0;
    }
    return true;
  }

  bool parse_integer(std::int64_t& out, SourceRange& where, const char* what) {
    bool negative = false;
    const std::uint32_t begin = cur().offset;
    if (at(TK::Minus)) {
      negative = true;
      advance();
    }
    if (!at(TK::Number)) {
      error_here(std::string("expected ") + what + " (an integer), found " + describe(cur()));
      return false;
    }
    const Token& t = advance();
    where = from(begin);
    std::string_view s = text(t);
    std::int64_t v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) {
      error(DiagKind::InvalidInteger, where,
            std::string(what) + " is an integer too large to represent: '" + std::string(s) +
                "' (at most 9223372036854775807)");
      return false;
    }
    if (ec != std::errc() || p != s.data() + s.size()) {
      error(DiagKind::InvalidInteger, where,
            std::string(what) + " must be an integer, found '" + std::string(s) + "'");
      return false;
    }
    out = negative ? -v : v;
    return true;
  }

  // Does a unit start here (after a number)? A unit name, or `1` followed by `/` or `*`.
  bool unit_follows() const {
    if (at(TK::Identifier)) return true;  // a unit name, or an unknown unit (reported)
    if (at(TK::Number) && text(cur()) == "1" && (kind(1) == TK::Slash || kind(1) == TK::Star))
      return true;
    return false;
  }
  bool unit_factor_follows(std::size_t k) const {
    const Token& t = tok(k);
    if (t.kind == TK::Identifier) return is_unit_name(text(t));
    return t.kind == TK::Number && text(t) == "1";
  }

  // unit = factor { ('*' | '/') factor };  factor = '1' | name [ '^' ['-'] int ]
  // After a number (`after_number`) a '*' or '/' continues the unit only if a unit name follows,
  // so `2 m * x` is (2 m) * x while `0.5 rad/s` is one quantity.
  ast::Unit parse_unit(bool after_number) {
    ast::Unit u;
    const std::uint32_t begin = cur().offset;
    int sign = 1;
    for (;;) {
      if (at(TK::Number) && text(cur()) == "1") {
        advance();
      } else if (at(TK::Identifier)) {
        const Token& t = advance();
        ast::UnitFactor f{text(t), sign, range(t)};
        if (!is_unit_name(f.name)) {
          static const std::vector<std::string> names = {"m",  "mm", "cm", "rad", "deg", "s",
                                                         "ms", "Hz", "kg", "N",   "Nm"};
          error(DiagKind::UnknownUnit, range(t),
                "unknown unit '" + std::string(f.name) + "'" + did_you_mean(f.name, names) +
                    " (units: 1 m mm cm rad deg s ms Hz kg N Nm)");
        }
        if (at(TK::Caret)) {
          advance();
          std::int64_t e = 0;
          SourceRange where;
          if (parse_integer(e, where, "unit exponent")) {
            if (e < -8 || e > 8)
              error(DiagKind::InvalidInteger, where, "unit exponent must lie in [-8, 8]");
            else
              f.exponent = sign * static_cast<int>(e);
          }
          f.range = from(f.range.begin);
        }
        u.factors.push_back(f);
      } else {
        error_here("expected a unit (1 m mm cm rad deg s ms Hz kg N Nm), found " + describe(cur()));
        break;
      }
      if ((at(TK::Star) || at(TK::Slash)) && (!after_number || unit_factor_follows(1))) {
        sign = at(TK::Slash) ? -1 : 1;
        advance();
        continue;
      }
      break;
    }
    u.range = from(begin);
    return u;
  }

  // quantity = ['-'] number [unit]
  bool parse_quantity(ast::Quantity& q, const char* what) {
    const std::uint32_t begin = cur().offset;
    bool negative = false;
    if (at(TK::Minus)) {
      advance();
      negative = true;
    }
    if (!at(TK::Number)) {
      error_here(std::string("expected ") + what + ", found " + describe(cur()));
      q.range = from(begin);
      return false;
    }
    const Token& t = advance();
    number_value(t, q.value, q.is_integer);
    if (negative) q.value = -q.value;
    if (unit_follows()) q.unit = parse_unit(true);
    q.range = from(begin);
    return true;
  }

  bool parse_range(ast::Range& r, const char* what) {
    const std::uint32_t begin = cur().offset;
    if (!expect(TK::LBracket, what)) return false;
    if (!parse_quantity(r.lo, "the lower bound of the range")) return false;
    if (!expect(TK::Comma, "between the bounds of the range")) return false;
    if (!parse_quantity(r.hi, "the upper bound of the range")) return false;
    if (!expect(TK::RBracket, "to close the range")) return false;
    r.range = from(begin);
    return true;
  }

  // value = quantity | ident | string | TRUE | FALSE | '[' value {',' value} ']'
  ast::Value parse_value(int depth = 0) {
    ast::Value v;
    const std::uint32_t begin = cur().offset;
    if (depth > kMaxDepth) {
      error(DiagKind::NestingTooDeep, range(cur()), "value nested too deeply");
      v.range = range(cur());
      return v;
    }
    switch (kind()) {
      case TK::Minus:
      case TK::Number:
        v.kind = parse_quantity(v.quantity, "a value") ? ast::Value::Kind::Quantity
                                                       : ast::Value::Kind::Error;
        break;
      case TK::Identifier: {
        const Token& t = advance();
        v.kind = ast::Value::Kind::Ident;
        v.ident = {text(t), range(t)};
        break;
      }
      case TK::String: {
        const Token& t = advance();
        v.kind = ast::Value::Kind::String;
        v.string = string_value(text(t));
        break;
      }
      case TK::KwTrue:
      case TK::KwFalse:
        v.kind = ast::Value::Kind::Bool;
        v.boolean = at(TK::KwTrue);
        advance();
        break;
      case TK::LBracket: {
        advance();
        v.kind = ast::Value::Kind::List;
        for (;;) {
          v.list.push_back(parse_value(depth + 1));
          if (v.list.back().kind == ast::Value::Kind::Error) {
            v.kind = ast::Value::Kind::Error;
            break;
          }
          if (accept(TK::Comma)) continue;
          if (!expect(TK::RBracket, "to close the list")) v.kind = ast::Value::Kind::Error;
          break;
        }
        break;
      }
      default:
        error_here("expected a value (a number, a name, a string, TRUE, FALSE or a list), found " +
                   describe(cur()));
        v.kind = ast::Value::Kind::Error;
        break;
    }
    v.range = from(begin);
    if (v.range.end < v.range.begin) v.range.end = v.range.begin;
    return v;
  }

  // ---- expressions ----------------------------------------------------------------------------
  ast::Expr make_error(std::uint32_t begin) {
    ast::Expr e;
    e.kind = ast::Expr::Kind::Error;
    e.range = {file_, begin, std::max(begin, prev_end_)};
    return e;
  }
  ast::Expr make_binary(ast::BinaryOp op, ast::Expr lhs, ast::Expr rhs) {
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
  ast::Expr make_unary(ast::UnaryOp op, ast::Expr arg, std::uint32_t begin) {
    ast::Expr e;
    e.kind = ast::Expr::Kind::Unary;
    e.unary = op;
    e.range = {file_, begin, arg.range.end};
    e.args.push_back(std::move(arg));
    return e;
  }
  struct DepthGuard {
    int& d;
    explicit DepthGuard(int& depth) : d(depth) { ++d; }
    ~DepthGuard() { --d; }
  };
  // A chain `a + b - c` (or `p AND q AND r`) is one n-ary node: one level of nesting however
  // long, so that 30,000 `+` are one level, like the IR's n-ary node they become. A `/` in a
  // product is one more level (division is binary: it nests the product so far).
  struct ChainGuard {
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
  bool chain_level(ChainGuard& chain) {
    chain.add();
    if (depth_ < kMaxDepth) return true;
    error(DiagKind::NestingTooDeep, range(cur()),
          "expression nested more than " + std::to_string(kMaxDepth) + " levels deep");
    chain.reset();
    return false;
  }
  // first { op operand }: `to_op` maps the current token to the chain's operator (or nothing).
  template <class ToOp, class Operand>
  ast::Expr parse_chain(ast::Expr first, ToOp to_op, Operand operand) {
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
  bool too_deep() {
    if (depth_ <= kMaxDepth) return false;
    error(DiagKind::NestingTooDeep, range(cur()),
          "expression nested more than " + std::to_string(kMaxDepth) + " levels deep");
    return true;
  }

  ast::Expr parse_expr() { return parse_or(); }
  ast::Expr parse_or() {
    return parse_chain(
        parse_and(),
        [](TK k) { return k == TK::KwOr ? std::optional(ast::BinaryOp::Or) : std::nullopt; },
        [this] { return parse_and(); });
  }
  ast::Expr parse_and() {
    return parse_chain(
        parse_not(),
        [](TK k) { return k == TK::KwAnd ? std::optional(ast::BinaryOp::And) : std::nullopt; },
        [this] { return parse_not(); });
  }
  ast::Expr parse_not() {
    if (at(TK::KwNot)) {
      DepthGuard g(depth_);
      if (too_deep()) return make_error(cur().offset);
      const std::uint32_t begin = advance().offset;
      return make_unary(ast::UnaryOp::Not, parse_not(), begin);
    }
    return parse_cmp();
  }
  ast::Expr parse_cmp() {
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
  ast::Expr parse_sum() {
    return parse_chain(
        parse_prod(),
        [](TK k) -> std::optional<ast::BinaryOp> {
          if (k == TK::Plus) return ast::BinaryOp::Add;
          if (k == TK::Minus) return ast::BinaryOp::Sub;
          return std::nullopt;
        },
        [this] { return parse_prod(); });
  }
  ast::Expr parse_prod() {
    return parse_chain(
        parse_unary(),
        [](TK k) -> std::optional<ast::BinaryOp> {
          if (k == TK::Star) return ast::BinaryOp::Mul;
          if (k == TK::Slash) return ast::BinaryOp::Div;
          return std::nullopt;
        },
        [this] { return parse_unary(); });
  }
  ast::Expr parse_unary() {
    if (at(TK::Minus)) {
      DepthGuard g(depth_);
      if (too_deep()) return make_error(cur().offset);
      const std::uint32_t begin = advance().offset;
      return make_unary(ast::UnaryOp::Neg, parse_unary(), begin);
    }
    return parse_power();
  }
  ast::Expr parse_power() {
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
  ast::Expr parse_atom() {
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

  // ---- items ----------------------------------------------------------------------------------
  void parse_interface_header(ast::File& f) {
    const std::uint32_t begin = advance().offset;  // INTERFACE
    advance();                                     // =
    ast::InterfaceHeader h;
    if (parse_ident(h.name, "the interface name")) {
      h.range = from(begin);
      f.interface_headers.push_back(h);
    }
    end_statement(Block::Top, "after 'INTERFACE = name'");
  }
  void parse_initnode_header(ast::File& f) {
    const std::uint32_t begin = advance().offset;  // INITNODE
    ast::InitNodeHeader h;
    if (expect(TK::Assign, "after 'INITNODE'") && parse_ident(h.name, "the initial node's name")) {
      h.range = from(begin);
      f.initnode_headers.push_back(h);
    }
    end_statement(Block::Top, "after 'INITNODE = name'");
  }
  void parse_import(ast::File& f) {
    const std::uint32_t begin = advance().offset;  // IMPORT
    if (!at(TK::String)) {
      error_here("expected the path of the file to import as a string, found " + describe(cur()));
      end_statement(Block::Top, "after the import");
      return;
    }
    const Token& t = advance();
    if (t.length < 2 || text(t).back() != '"') {  // unterminated: reported by the lexer
      end_statement(Block::Top, "after the import path");
      return;
    }
    ast::Import imp;
    imp.path = string_value(text(t));
    imp.path_range = range(t);
    imp.range = from(begin);
    f.imports.push_back(std::move(imp));
    end_statement(Block::Top, "after the import path");
  }

  // Handles the end of a block: END, or the start of another item / end of file (E0204).
  // Returns true when the block loop must stop.
  bool block_end(SourceRange opener, const char* what) {
    if (at(TK::KwEnd)) {
      advance();
      return true;
    }
    if (at(TK::Eof) || is_item_start(kind())) {
      panic_ = false;
      if (Diagnostic* d = error(
              DiagKind::UnterminatedBlock, here(),
              std::string("expected 'END' to close the ") + what + ", found " + describe(cur())))
        d->note(std::string("the ") + what + " begins here", opener);
      panic_ = false;
      return true;
    }
    return false;
  }

  ast::Node parse_node() {
    ast::Node n;
    const Token& b = advance();  // BEGIN
    n.begin_range = range(b);
    const int errors_before = diag_.error_count();
    while (!block_end(n.begin_range, "node")) {
      panic_ = false;
      const std::uint32_t begin = cur().offset;
      switch (kind()) {
        case TK::KwName:
        case TK::KwType: {
          const bool is_name = at(TK::KwName);
          advance();
          ast::NodeField field;
          if (expect(TK::Assign, is_name ? "after 'NAME'" : "after 'TYPE'") &&
              parse_ident(field.value, is_name ? "the node's name" : "the node's type")) {
            field.range = from(begin);
            (is_name ? names_ : types_).push_back(field);
          }
          end_statement(Block::Node, is_name ? "after the node's name" : "after the node's type");
          break;
        }
        case TK::KwTransition: {
          advance();
          ast::TransitionItem tr;
          if (expect(TK::LBracket, "after 'TRANSITION'") &&
              parse_ident(tr.event, "an event name") &&
              expect(TK::RBracket, "after the event name") &&
              expect(TK::Assign, "after 'TRANSITION[event]'") &&
              parse_ident(tr.target, "the target node's name")) {
            tr.range = from(begin);
            transitions_.push_back(tr);
          }
          end_statement(Block::Node, "after the transition");
          break;
        }
        case TK::Identifier: {
          ast::ParamAssign p;
          parse_ident(p.name, "a parameter name");
          if (expect(TK::Assign, "after the parameter name")) {
            p.value = parse_value();
            p.range = from(begin);
            if (p.value.kind != ast::Value::Kind::Error) params_.push_back(std::move(p));
          }
          end_statement(Block::Node, "after the parameter value");
          break;
        }
        default:
          error_here("expected 'NAME', 'TYPE', 'TRANSITION', a parameter name or 'END', found " +
                     describe(cur()));
          advance();
          sync(Block::Node);
          break;
      }
    }
    // The items were collected in scratch vectors reused across nodes; each list is now
    // allocated once at its final size (a spec of 100,000 nodes makes this count).
    auto move_into = [](auto& scratch, auto& target) {
      target.assign(std::make_move_iterator(scratch.begin()),
                    std::make_move_iterator(scratch.end()));
      scratch.clear();
    };
    move_into(names_, n.names);
    move_into(types_, n.types);
    move_into(transitions_, n.transitions);
    move_into(params_, n.params);
    n.range = from(n.begin_range.begin);
    n.syntax_error = diag_.error_count() != errors_before;
    return n;
  }

  ast::InterfaceDecl parse_interface_decl() {
    ast::InterfaceDecl d;
    const Token& b = advance();  // INTERFACE
    const SourceRange opener = range(b);
    parse_ident(d.name, "the interface name or '='");
    panic_ = false;
    while (!block_end(opener, "interface")) {
      panic_ = false;
      const std::uint32_t begin = cur().offset;
      if (!at(TK::KwChannel)) {
        error_here("expected 'CHANNEL' or 'END', found " + describe(cur()));
        advance();
        sync(Block::Interface);
        continue;
      }
      advance();
      ast::Channel c;
      bool ok = parse_ident(c.name, "the channel name") &&
                expect(TK::LBracket, "after the channel name") &&
                parse_integer(c.size, c.size_range, "channel size") &&
                expect(TK::RBracket, "after the channel size") &&
                expect(TK::Colon, "before the channel's units");
      if (ok) {
        if (at(TK::LBracket)) {
          advance();
          c.unit_list = true;
          for (;;) {
            c.units.push_back(parse_unit(false));
            if (!accept(TK::Comma)) break;
          }
          ok = expect(TK::RBracket, "to close the unit list");
        } else {
          c.units.push_back(parse_unit(false));
        }
      }
      ok = ok && expect(TK::KwRate, "after the channel's units") &&
           parse_quantity(c.rate, "the channel rate");
      if (ok) {
        c.range = from(begin);
        d.channels.push_back(std::move(c));
      }
      end_statement(Block::Interface, "after the channel");
    }
    d.range = from(opener.begin);
    return d;
  }

  ast::Primitive parse_primitive() {
    ast::Primitive p;
    const Token& b = advance();  // PRIMITIVE
    const SourceRange opener = range(b);
    const int errors_before = diag_.error_count();
    parse_ident(p.name, "the primitive's name");
    panic_ = false;
    while (!block_end(opener, "primitive")) {
      panic_ = false;
      const std::uint32_t begin = cur().offset;
      switch (kind()) {
        case TK::KwParam: {
          advance();
          ast::ParamDecl d;
          bool ok = parse_ident(d.name, "the parameter name") &&
                    expect(TK::Colon, "after the parameter name");
          if (ok) {
            const std::uint32_t tb = cur().offset;
            if (accept(TK::KwSymbol))
              d.type.kind = ast::ParamType::Kind::Symbol;
            else if (accept(TK::KwInt))
              d.type.kind = ast::ParamType::Kind::Int;
            else if (accept(TK::KwBool))
              d.type.kind = ast::ParamType::Kind::Bool;
            else
              d.type.unit = parse_unit(false);
            d.type.range = from(tb);
            ok = !panic_;
          }
          if (ok && at(TK::KwIn)) {
            advance();
            d.range.emplace();
            ok = parse_range(*d.range, "after 'IN'");
          }
          if (ok && at(TK::Assign)) {
            advance();
            d.default_value = parse_value();
            ok = d.default_value->kind != ast::Value::Kind::Error;
          }
          if (ok) {
            d.range_of_decl = from(begin);
            p.params.push_back(std::move(d));
          }
          end_statement(Block::Primitive, "after the parameter declaration");
          break;
        }
        case TK::KwVar: {
          advance();
          ast::VarDecl d;
          bool ok = parse_ident(d.name, "the variable name") &&
                    expect(TK::Colon, "after the variable name");
          if (ok) {
            d.unit = parse_unit(false);
            ok = !panic_;
          }
          if (ok && at(TK::KwIn)) {
            advance();
            d.range.emplace();
            ok = parse_range(*d.range, "after 'IN'");
          }
          if (ok) {
            d.decl_range = from(begin);
            p.vars.push_back(std::move(d));
          }
          end_statement(Block::Primitive, "after the variable declaration");
          break;
        }
        case TK::KwInput: {
          advance();
          ast::InputDecl d;
          bool ok =
              parse_ident(d.name, "the input name") && expect(TK::Colon, "after the input name");
          if (ok) {
            d.unit = parse_unit(false);
            ok = !panic_;
          }
          ok = ok && expect(TK::KwIn, "after the input's unit (an input needs its bounds)") &&
               parse_range(d.range, "after 'IN'");
          if (ok) {
            d.decl_range = from(begin);
            p.inputs.push_back(std::move(d));
          }
          end_statement(Block::Primitive, "after the input declaration");
          break;
        }
        case TK::KwEntry: {
          advance();
          ast::EntryDecl d;
          const bool named = parse_ident(d.var, "the variable to reset");
          if (named && at(TK::KwIn)) {
            advance();  // ENTRY x IN [lo, hi]: the bounds are expressions (of the pre-state)
            if (expect(TK::LBracket, "after 'IN' (write ENTRY x IN [lo, hi])")) {
              d.value = parse_expr();
              if (!panic_ && expect(TK::Comma, "between the bounds of the ENTRY range")) {
                d.hi = parse_expr();
                if (!panic_ && expect(TK::RBracket, "to close the ENTRY range")) {
                  d.range = from(begin);
                  p.entries.push_back(std::move(d));
                }
              }
            }
          } else if (named && expect(TK::Assign, "after the ENTRY variable (or IN [lo, hi])")) {
            d.value = parse_expr();
            d.range = from(begin);
            if (!panic_) p.entries.push_back(std::move(d));
          }
          end_statement(Block::Primitive, "after the ENTRY reset");
          break;
        }
        case TK::KwFlow: {
          advance();
          ast::FlowDecl d;
          if (parse_ident(d.var, "the variable of the flow") &&
              expect(TK::Prime, "after the flow variable (write x' = ...)") &&
              expect(TK::Assign, "after x'")) {
            d.rhs = parse_expr();
            d.range = from(begin);
            if (!panic_) p.flows.push_back(std::move(d));
          }
          end_statement(Block::Primitive, "after the flow");
          break;
        }
        case TK::KwInvariant: {
          advance();
          ast::InvariantDecl d;
          d.predicate = parse_expr();
          d.range = from(begin);
          if (!panic_) p.invariants.push_back(std::move(d));
          end_statement(Block::Primitive, "after the invariant");
          break;
        }
        case TK::KwFault:
        case TK::KwEvent: {
          ast::EventDecl d;
          d.fault = at(TK::KwFault);
          advance();
          bool ok = !d.fault || expect(TK::KwEvent, "after 'FAULT' (write FAULT EVENT name)");
          ok = ok && parse_ident(d.name, "the event name");
          if (ok && at(TK::KwWhen)) {
            advance();
            d.when = parse_expr();
            ok = !panic_;
          }
          if (ok) {
            d.range = from(begin);
            p.events.push_back(std::move(d));
          }
          end_statement(Block::Primitive, "after the event");
          break;
        }
        default:
          error_here(
              "expected 'PARAM', 'VAR', 'INPUT', 'ENTRY', 'FLOW', 'INVARIANT', 'EVENT', 'FAULT' or "
              "'END', "
              "found " +
              describe(cur()));
          advance();
          sync(Block::Primitive);
          break;
      }
    }
    p.range = from(opener.begin);
    p.syntax_error = diag_.error_count() != errors_before;
    return p;
  }

  ast::Verify parse_verify() {
    ast::Verify v;
    const Token& b = advance();  // VERIFY
    const SourceRange opener = range(b);
    while (!block_end(opener, "VERIFY block")) {
      panic_ = false;
      const std::uint32_t begin = cur().offset;
      switch (kind()) {
        case TK::KwInit: {
          advance();
          ast::InitItem it;
          bool ok = parse_ident(it.var, "the variable name");
          if (ok && accept(TK::Assign)) {
            it.value.emplace();
            ok = parse_quantity(*it.value, "the initial value");
          } else if (ok && accept(TK::KwIn)) {
            it.range.emplace();
            ok = parse_range(*it.range, "after 'IN'");
          } else if (ok) {
            error_here("expected '=' or 'IN' after the INIT variable, found " + describe(cur()));
            ok = false;
          }
          if (ok) {
            it.item_range = from(begin);
            v.inits.push_back(std::move(it));
          }
          end_statement(Block::Verify, "after the INIT item");
          break;
        }
        case TK::KwHorizon: {
          advance();
          ast::HorizonItem h;
          if (expect(TK::Assign, "after 'HORIZON'") && parse_quantity(h.value, "the horizon")) {
            h.range = from(begin);
            v.horizons.push_back(std::move(h));
          }
          end_statement(Block::Verify, "after the horizon");
          break;
        }
        case TK::KwSafe: {
          advance();
          ast::SafeItem s;
          bool ok = true;
          if (at(TK::String)) {
            s.label = string_value(text(advance()));
            ok = expect(TK::Colon, "after the property label");
          }
          if (ok) {
            s.predicate = parse_expr();
            s.range = from(begin);
            if (!panic_) v.safes.push_back(std::move(s));
          }
          end_statement(Block::Verify, "after the SAFE property");
          break;
        }
        case TK::KwReach: {
          advance();
          ast::ReachItem r;
          if (parse_ident(r.node, "the node to reach") &&
              expect(TK::KwWithin, "after the node to reach") &&
              parse_quantity(r.within, "the time bound")) {
            r.range = from(begin);
            v.reaches.push_back(std::move(r));
          }
          end_statement(Block::Verify, "after the REACH property");
          break;
        }
        case TK::KwSweep: {
          advance();
          ast::SweepItem s;
          bool ok = parse_ident(s.first, "a variable or Node.Param");
          if (ok && accept(TK::Dot)) {
            s.second.emplace();
            ok = parse_ident(*s.second, "the parameter name after '.'");
          }
          ok = ok && expect(TK::KwIn, "after the sweep target") &&
               parse_range(s.range, "after 'IN'") && expect(TK::KwSteps, "after the range") &&
               parse_integer(s.steps, s.steps_range, "the number of steps");
          if (ok) {
            s.item_range = from(begin);
            v.sweeps.push_back(std::move(s));
          }
          end_statement(Block::Verify, "after the SWEEP axis");
          break;
        }
        default:
          error_here("expected 'INIT', 'HORIZON', 'SAFE', 'REACH', 'SWEEP' or 'END', found " +
                     describe(cur()));
          advance();
          sync(Block::Verify);
          break;
      }
    }
    v.range = from(opener.begin);
    return v;
  }

  static constexpr std::size_t kRing = 4;
  FileId file_;
  std::string_view text_;
  Lexer* lexer_ = nullptr;
  const std::vector<Token>* buffer_ = nullptr;
  mutable std::size_t next_ = 0;  // next token of buffer_
  mutable Token ring_[kRing];
  mutable std::size_t head_ = 0, count_ = 0;
  std::size_t consumed_ = 0;  // tokens consumed: the top-level loop checks it makes progress
  DiagnosticEngine& diag_;
  std::uint32_t prev_end_ = 0;
  bool panic_ = false;
  int depth_ = 0;
  std::vector<ast::NodeField> names_, types_;
  std::vector<ast::TransitionItem> transitions_;
  std::vector<ast::ParamAssign> params_;
};

}  // namespace

ast::File parse(const TokenBuffer& tokens, DiagnosticEngine& diagnostics) {
  return Parser(tokens, diagnostics).parse_file();
}

ast::File parse_file(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics) {
  Lexer lexer(sources, file, diagnostics);
  return Parser(lexer, diagnostics).parse_file();
}

ast::Expr parse_expression(const TokenBuffer& tokens, DiagnosticEngine& diagnostics) {
  return Parser(tokens, diagnostics).parse_single_expression();
}

}  // namespace mmca::dsl
