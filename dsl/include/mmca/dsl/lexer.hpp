// The lexer: turns one file of a SourceManager into a TokenBuffer, reporting lexical errors
// (E01xx) and going on, so that one run reports every bad character.
#pragma once

#include <string>
#include <string_view>

#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/dsl/token.hpp"

namespace mmca::dsl {

/// Produces the tokens of one file one at a time (the parser reads a spec this way, holding two
/// tokens of lookahead instead of a buffer of the whole file). After the last token, next()
/// returns Eof at the end of the text, forever.
class Lexer {
 public:
  Lexer(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics);
  Token next();
  FileId file() const { return file_; }
  std::string_view text() const { return text_; }

 private:
  FileId file_;
  std::string_view text_;
  DiagnosticEngine& diag_;
  std::uint32_t pos_ = 0;
};

/// Lexes the whole file into a buffer. `%` comments and white space (space, tab, CR, LF, FF, VT)
/// are skipped. Bad characters are reported once per run of them and skipped; an unterminated
/// string ends at the end of its line; a malformed number is reported and lexed as far as it is
/// valid.
TokenBuffer lex(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics);

/// The value of a string token with its escapes decoded (the token spans the quotes).
std::string string_value(std::string_view token_text);

/// The unit names of the language: 1 m mm cm rad deg s ms Hz kg N Nm ("1" is the unit one).
bool is_unit_name(std::string_view name);

}  // namespace mmca::dsl
