#include <catch2/catch.hpp>

#include "mmca/dsl/lexer.hpp"

using namespace mmca::dsl;

namespace {
struct Lexed {
  SourceManager sm;
  DiagnosticEngine diag;
  TokenBuffer tb;
};

std::unique_ptr<Lexed> lex_text(const std::string& text) {
  auto l = std::make_unique<Lexed>();
  const FileId f = l->sm.add_buffer("lex.mmca", text);
  l->tb = lex(l->sm, f, l->diag);
  return l;
}

std::vector<TokenKind> kinds(const TokenBuffer& tb) {
  std::vector<TokenKind> k;
  for (const auto& t : tb.tokens) k.push_back(t.kind);
  return k;
}
}  // namespace

TEST_CASE("tokens are kind, offset and length: comments and white space are skipped", "[lexer]") {
  auto l = lex_text("NAME = Approach; % a comment\r\n\tTRANSITION[Ready] = End;");
  using K = TokenKind;
  CHECK(kinds(l->tb) == std::vector<K>{K::KwName, K::Assign, K::Identifier, K::Semicolon,
                                       K::KwTransition, K::LBracket, K::Identifier, K::RBracket,
                                       K::Assign, K::Identifier, K::Semicolon, K::Eof});
  CHECK(l->tb.spelling(l->tb.tokens[2]) == "Approach");
  CHECK(l->tb.tokens[2].offset == 7);
  CHECK(l->tb.tokens[2].length == 8);
  CHECK(l->diag.diagnostics().empty());
  CHECK(sizeof(Token) <= 12);  // small values
}

TEST_CASE("keywords are upper case and case-sensitive", "[lexer]") {
  auto l = lex_text("BEGIN Begin begin END INITNODE InitNode AND and");
  using K = TokenKind;
  CHECK(kinds(l->tb) == std::vector<K>{K::KwBegin, K::Identifier, K::Identifier, K::KwEnd,
                                       K::KwInitnode, K::Identifier, K::KwAnd, K::Identifier,
                                       K::Eof});
}

TEST_CASE("numbers: integers, fractions, exponents, the sign a separate token", "[lexer]") {
  auto l = lex_text("12 0.8 1e-3 2.5E+2 -4");
  REQUIRE(l->tb.tokens.size() == 7);
  CHECK(l->tb.spelling(l->tb.tokens[0]) == "12");
  CHECK(l->tb.spelling(l->tb.tokens[1]) == "0.8");
  CHECK(l->tb.spelling(l->tb.tokens[2]) == "1e-3");
  CHECK(l->tb.spelling(l->tb.tokens[3]) == "2.5E+2");
  CHECK(l->tb.tokens[4].kind == TokenKind::Minus);
  CHECK(l->diag.diagnostics().empty());
}

TEST_CASE("operators of expressions", "[lexer]") {
  auto l = lex_text("<= >= == != < > ' ^ * / + - ( ) , : .");
  using K = TokenKind;
  CHECK(kinds(l->tb) == std::vector<K>{K::LessEqual, K::GreaterEqual, K::EqualEqual, K::NotEqual,
                                       K::Less, K::Greater, K::Prime, K::Caret, K::Star, K::Slash,
                                       K::Plus, K::Minus, K::LParen, K::RParen, K::Comma, K::Colon,
                                       K::Dot, K::Eof});
}

TEST_CASE("strings with escapes", "[lexer]") {
  auto l = lex_text(R"(IMPORT "a \"b\" \\c.mmca";)");
  REQUIRE(l->tb.tokens[1].kind == TokenKind::String);
  CHECK(string_value(l->tb.spelling(l->tb.tokens[1])) == R"(a "b" \c.mmca)");
  CHECK(l->diag.diagnostics().empty());
}

TEST_CASE("lexical errors are reported and lexing goes on", "[lexer]") {
  auto l = lex_text("a @@ b $ \"x\\q\" 1e+ \"open\nc");
  std::vector<std::string> codes;
  for (const auto& d : l->diag.diagnostics()) codes.push_back(d.code);
  // One E0101 per run of bad characters ("@@" once, "$" once).
  CHECK(codes == std::vector<std::string>{"E0101", "E0101", "E0103", "E0104", "E0102"});
  // The identifiers around the errors are still there.
  std::vector<std::string> idents;
  for (const auto& t : l->tb.tokens)
    if (t.kind == TokenKind::Identifier) idents.emplace_back(l->tb.spelling(t));
  CHECK(idents == std::vector<std::string>{"a", "b", "c"});
  CHECK(l->diag.diagnostics()[0].range.begin == 2);
  CHECK(l->diag.diagnostics()[0].range.end == 4);
}

TEST_CASE("control and non-ASCII characters outside comments are errors", "[lexer]") {
  auto l = lex_text("% comment with \xC3\xA9 is fine\nx \x01 \xC3\xA9");
  REQUIRE(l->diag.diagnostics().size() == 2);
  CHECK(l->diag.diagnostics()[0].message.find("control character 0x01") != std::string::npos);
  CHECK(l->diag.diagnostics()[1].message.find("non-ASCII") != std::string::npos);
}

TEST_CASE("unit names of the language", "[lexer]") {
  for (const char* u : {"1", "m", "mm", "cm", "rad", "deg", "s", "ms", "Hz", "kg", "N", "Nm"})
    CHECK(is_unit_name(u));
  CHECK_FALSE(is_unit_name("km"));
  CHECK_FALSE(is_unit_name("M"));
}
