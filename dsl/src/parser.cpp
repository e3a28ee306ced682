#include "mmca/dsl/parser.hpp"

#include <cctype>
#include <charconv>
#include <iterator>
#include <optional>
#include <string>

#include "mmca/dsl/lexer.hpp"
#include "mmca/ir/limits.hpp"

#include "parser_impl.hpp"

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

namespace detail {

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

ast::File Parser::parse_file() {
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

ast::Expr Parser::parse_single_expression() {
  ast::Expr e = parse_expr();
  if (!at(TK::Eof)) error_here("expected end of expression, found " + describe(cur()));
  return e;
}

std::string Parser::describe(const Token& t) const {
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
Diagnostic* Parser::error(DiagKind k, SourceRange where, std::string message) {
  if (panic_) return nullptr;
  panic_ = true;
  return &diag_.report(k, where, std::move(message));
}
// At the end of the file, errors point just past the last token (not at a blank last line).
SourceRange Parser::here() const {
  if (at(TK::Eof)) return {file_, prev_end_, prev_end_};
  return range(cur());
}
void Parser::error_here(std::string message) {
  error(DiagKind::ExpectedToken, here(), std::move(message));
}
bool Parser::expect(TK k, const char* context) {
  if (accept(k)) return true;
  error_here(std::string("expected ") + token_kind_spelling(k) + " " + context + ", found " +
             describe(cur()));
  return false;
}
// A newline between the previous token and the current one: a missing ';' at a line end is
// reported and treated as present, so the next line still parses.
bool Parser::newline_before_current() const {
  const std::uint32_t b = prev_end_, e = cur().offset;
  for (std::uint32_t i = b; i < e && i < text_.size(); ++i)
    if (text_[i] == '\n' || text_[i] == '\r') return true;
  return false;
}
// Ends a statement; on failure skips to the next ';' or statement start of `block`.
void Parser::end_statement(Block block, const char* context) {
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
void Parser::sync(Block block) {
  while (!at(TK::Eof)) {
    if (accept(TK::Semicolon)) break;
    if (at(TK::KwEnd) || is_item_start(kind()) || is_statement_start(block, kind())) break;
    advance();
  }
  panic_ = false;
}

// ---- pieces ---------------------------------------------------------------------------------
bool Parser::parse_ident(ast::Ident& out, const char* what) {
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

bool Parser::number_value(const Token& t, double& value, bool& is_integer) {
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

bool Parser::parse_integer(std::int64_t& out, SourceRange& where, const char* what) {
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
bool Parser::unit_follows() const {
  if (at(TK::Identifier)) return true;  // a unit name, or an unknown unit (reported)
  if (at(TK::Number) && text(cur()) == "1" && (kind(1) == TK::Slash || kind(1) == TK::Star))
    return true;
  return false;
}
bool Parser::unit_factor_follows(std::size_t k) const {
  const Token& t = tok(k);
  if (t.kind == TK::Identifier) return is_unit_name(text(t));
  return t.kind == TK::Number && text(t) == "1";
}

// unit = factor { ('*' | '/') factor };  factor = '1' | name [ '^' ['-'] int ]
// After a number (`after_number`) a '*' or '/' continues the unit only if a unit name follows,
// so `2 m * x` is (2 m) * x while `0.5 rad/s` is one quantity.
ast::Unit Parser::parse_unit(bool after_number) {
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
bool Parser::parse_quantity(ast::Quantity& q, const char* what) {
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

bool Parser::parse_range(ast::Range& r, const char* what) {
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
ast::Value Parser::parse_value(int depth) {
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

}  // namespace detail

ast::File parse(const TokenBuffer& tokens, DiagnosticEngine& diagnostics) {
  return detail::Parser(tokens, diagnostics).parse_file();
}

ast::File parse_file(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics) {
  Lexer lexer(sources, file, diagnostics);
  return detail::Parser(lexer, diagnostics).parse_file();
}

ast::Expr parse_expression(const TokenBuffer& tokens, DiagnosticEngine& diagnostics) {
  return detail::Parser(tokens, diagnostics).parse_single_expression();
}

}  // namespace mmca::dsl
