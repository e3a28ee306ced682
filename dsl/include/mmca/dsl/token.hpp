// Tokens of the MMCA language: small values (kind, byte offset, length) in a buffer. Their text
// is a view into the SourceManager's buffer; line and column are computed only when printed.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "mmca/dsl/source_manager.hpp"

namespace mmca::dsl {

enum class TokenKind : std::uint8_t {
  Eof,
  Identifier,
  Number,  // 12, 0.8, 1e-3, 2.5E+2 (no sign: '-' is its own token)
  String,  // "..." with \" and \\ escapes; the token spans the quotes
  // punctuation
  Semicolon,
  Comma,
  Colon,
  Dot,
  Prime,  // ' in FLOW x' = ...
  LBracket,
  RBracket,
  LParen,
  RParen,
  Plus,
  Minus,
  Star,
  Slash,
  Caret,
  Assign,        // =
  EqualEqual,    // ==
  NotEqual,      // !=
  Less,          // <
  LessEqual,     // <=
  Greater,       // >
  GreaterEqual,  // >=
  // keywords (upper case, reserved)
  KwBegin,
  KwEnd,
  KwName,
  KwType,
  KwTransition,
  KwInterface,
  KwInitnode,
  KwImport,
  KwPrimitive,
  KwParam,
  KwVar,
  KwInput,
  KwFlow,
  KwInvariant,
  KwEvent,
  KwWhen,
  KwEntry,
  KwChannel,
  KwRate,
  KwVerify,
  KwInit,
  KwHorizon,
  KwSafe,
  KwReach,
  KwWithin,
  KwSweep,
  KwSteps,
  KwIn,
  KwAnd,
  KwOr,
  KwNot,
  KwTrue,
  KwFalse,
  KwSymbol,
  KwInt,
  KwBool,
  KwFault,
};

/// How a kind is spelled in messages: "';'", "'BEGIN'", "identifier", "end of file".
const char* token_kind_spelling(TokenKind kind);
bool is_keyword(TokenKind kind);
/// The keyword spelled `text`, if any (keywords are case-sensitive).
bool keyword_kind(std::string_view text, TokenKind& kind);

struct Token {
  TokenKind kind = TokenKind::Eof;
  std::uint32_t offset = 0;
  std::uint32_t length = 0;

  std::uint32_t end() const { return offset + length; }
};

/// The tokens of one file, ending with one Eof token (at the end of the text).
struct TokenBuffer {
  FileId file = kNoFile;
  std::string_view text;  // the file's text (owned by the SourceManager)
  std::vector<Token> tokens;

  std::string_view spelling(const Token& t) const { return text.substr(t.offset, t.length); }
  SourceRange range(const Token& t) const { return {file, t.offset, t.end()}; }
};

}  // namespace mmca::dsl
