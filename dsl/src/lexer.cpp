#include "mmca/dsl/lexer.hpp"

#include <array>
#include <charconv>

namespace mmca::dsl {

namespace {
struct Keyword {
  std::string_view text;
  TokenKind kind;
};
constexpr Keyword kKeywords[] = {
    {"BEGIN", TokenKind::KwBegin},
    {"END", TokenKind::KwEnd},
    {"NAME", TokenKind::KwName},
    {"TYPE", TokenKind::KwType},
    {"TRANSITION", TokenKind::KwTransition},
    {"INTERFACE", TokenKind::KwInterface},
    {"INITNODE", TokenKind::KwInitnode},
    {"IMPORT", TokenKind::KwImport},
    {"PRIMITIVE", TokenKind::KwPrimitive},
    {"PARAM", TokenKind::KwParam},
    {"VAR", TokenKind::KwVar},
    {"INPUT", TokenKind::KwInput},
    {"FLOW", TokenKind::KwFlow},
    {"INVARIANT", TokenKind::KwInvariant},
    {"EVENT", TokenKind::KwEvent},
    {"WHEN", TokenKind::KwWhen},
    {"ENTRY", TokenKind::KwEntry},
    {"CHANNEL", TokenKind::KwChannel},
    {"RATE", TokenKind::KwRate},
    {"VERIFY", TokenKind::KwVerify},
    {"INIT", TokenKind::KwInit},
    {"HORIZON", TokenKind::KwHorizon},
    {"SAFE", TokenKind::KwSafe},
    {"REACH", TokenKind::KwReach},
    {"WITHIN", TokenKind::KwWithin},
    {"SWEEP", TokenKind::KwSweep},
    {"STEPS", TokenKind::KwSteps},
    {"IN", TokenKind::KwIn},
    {"AND", TokenKind::KwAnd},
    {"OR", TokenKind::KwOr},
    {"NOT", TokenKind::KwNot},
    {"TRUE", TokenKind::KwTrue},
    {"FALSE", TokenKind::KwFalse},
    {"SYMBOL", TokenKind::KwSymbol},
    {"INT", TokenKind::KwInt},
    {"BOOL", TokenKind::KwBool},
    {"FAULT", TokenKind::KwFault},
};

bool is_ident_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_ident_char(char c) {
  return is_ident_start(c) || (c >= '0' && c <= '9');
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
// Characters that could start some token (used to end a run of bad characters).
bool starts_token(char c) {
  switch (c) {
    case '%':
    case ';':
    case ',':
    case ':':
    case '.':
    case '\'':
    case '[':
    case ']':
    case '(':
    case ')':
    case '+':
    case '-':
    case '*':
    case '/':
    case '^':
    case '=':
    case '!':
    case '<':
    case '>':
    case '"':
      return true;
    default:
      return is_ident_start(c) || is_digit(c) || is_space(c);
  }
}
}  // namespace

const char* token_kind_spelling(TokenKind kind) {
  switch (kind) {
    case TokenKind::Eof:
      return "end of file";
    case TokenKind::Identifier:
      return "identifier";
    case TokenKind::Number:
      return "number";
    case TokenKind::String:
      return "string";
    case TokenKind::Semicolon:
      return "';'";
    case TokenKind::Comma:
      return "','";
    case TokenKind::Colon:
      return "':'";
    case TokenKind::Dot:
      return "'.'";
    case TokenKind::Prime:
      return "'''";
    case TokenKind::LBracket:
      return "'['";
    case TokenKind::RBracket:
      return "']'";
    case TokenKind::LParen:
      return "'('";
    case TokenKind::RParen:
      return "')'";
    case TokenKind::Plus:
      return "'+'";
    case TokenKind::Minus:
      return "'-'";
    case TokenKind::Star:
      return "'*'";
    case TokenKind::Slash:
      return "'/'";
    case TokenKind::Caret:
      return "'^'";
    case TokenKind::Assign:
      return "'='";
    case TokenKind::EqualEqual:
      return "'=='";
    case TokenKind::NotEqual:
      return "'!='";
    case TokenKind::Less:
      return "'<'";
    case TokenKind::LessEqual:
      return "'<='";
    case TokenKind::Greater:
      return "'>'";
    case TokenKind::GreaterEqual:
      return "'>='";
    default:
      break;
  }
  static const std::array<std::string, std::size(kKeywords)> quoted = [] {
    std::array<std::string, std::size(kKeywords)> q;
    for (std::size_t i = 0; i < std::size(kKeywords); ++i)
      q[i] = "'" + std::string(kKeywords[i].text) + "'";
    return q;
  }();
  for (std::size_t i = 0; i < std::size(kKeywords); ++i)
    if (kKeywords[i].kind == kind) return quoted[i].c_str();
  return "token";
}

bool is_keyword(TokenKind kind) {
  return kind >= TokenKind::KwBegin;
}

bool keyword_kind(std::string_view text, TokenKind& kind) {
  // Keywords are upper case and 2..10 letters: most identifiers are rejected on the first test.
  if (text.size() < 2 || text.size() > 10 || text[0] < 'A' || text[0] > 'Z') return false;
  for (const auto& k : kKeywords)
    if (k.text == text) {
      kind = k.kind;
      return true;
    }
  return false;
}

bool is_unit_name(std::string_view name) {
  static constexpr std::string_view kUnits[] = {"1", "m",  "mm", "cm", "rad", "deg",
                                                "s", "ms", "Hz", "kg", "N",   "Nm"};
  for (auto u : kUnits)
    if (u == name) return true;
  return false;
}

std::string string_value(std::string_view text) {
  std::string out;
  if (text.size() < 2) return out;
  // Drop the opening quote and, if present, the closing one.
  std::size_t end = text.size();
  if (text.back() == '"' && end >= 2) --end;
  for (std::size_t i = 1; i < end; ++i) {
    if (text[i] == '\\' && i + 1 < end && (text[i + 1] == '"' || text[i + 1] == '\\')) {
      out += text[++i];
    } else {
      out += text[i];
    }
  }
  return out;
}

Lexer::Lexer(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics)
    : file_(file), text_(sources.text(file)), diag_(diagnostics) {}

Token Lexer::next() {
  const std::string_view t = text_;
  const auto n = static_cast<std::uint32_t>(t.size());
  auto range = [&](std::uint32_t b, std::uint32_t e) { return SourceRange{file_, b, e}; };
  DiagnosticEngine& diagnostics = diag_;
  std::uint32_t& i = pos_;
  while (i < n) {
    const char c = t[i];
    if (is_space(c)) {
      ++i;
      continue;
    }
    if (c == '%') {  // comment to the end of the line
      while (i < n && t[i] != '\n' && t[i] != '\r') ++i;
      continue;
    }
    const std::uint32_t start = i;
    if (is_ident_start(c)) {
      while (i < n && is_ident_char(t[i])) ++i;
      TokenKind kind = TokenKind::Identifier;
      keyword_kind(t.substr(start, i - start), kind);
      return {kind, start, i - start};
    }
    if (is_digit(c)) {
      while (i < n && is_digit(t[i])) ++i;
      if (i + 1 < n && t[i] == '.' && is_digit(t[i + 1])) {
        ++i;
        while (i < n && is_digit(t[i])) ++i;
      }
      if (i < n && (t[i] == 'e' || t[i] == 'E')) {
        std::uint32_t j = i + 1;
        if (j < n && (t[j] == '+' || t[j] == '-')) ++j;
        if (j < n && is_digit(t[j])) {
          while (j < n && is_digit(t[j])) ++j;
          i = j;
        } else if (!(j < n && is_ident_start(t[j])) || j > i + 1) {
          // "1e", "1e+" : an exponent without digits. ("1 em" style unit text is never glued.)
          diagnostics.report(
              DiagKind::MalformedNumber, range(start, j),
              "exponent of '" + std::string(t.substr(start, j - start)) + "' has no digits");
          i = j;
        }
        // else: "2eV" and the like — the number ends before the letter; the parser sees an
        // identifier next (an unknown unit).
      }
      return {TokenKind::Number, start, i - start};
    }
    if (c == '"') {
      ++i;
      bool closed = false;
      while (i < n && t[i] != '\n' && t[i] != '\r') {
        if (t[i] == '\\') {
          if (i + 1 < n && (t[i + 1] == '"' || t[i + 1] == '\\')) {
            i += 2;
            continue;
          }
          const std::uint32_t e = i + 1 < n && t[i + 1] != '\n' && t[i + 1] != '\r' ? i + 2 : i + 1;
          diagnostics.report(DiagKind::InvalidEscape, range(i, e),
                             R"(unknown escape sequence in string (only \" and \\ are allowed))");
          ++i;
          continue;
        }
        if (t[i] == '"') {
          ++i;
          closed = true;
          break;
        }
        ++i;
      }
      if (!closed)
        diagnostics.report(DiagKind::UnterminatedString, range(start, start + 1),
                           "missing terminating '\"' character");
      return {TokenKind::String, start, i - start};
    }
    TokenKind kind = TokenKind::Eof;
    std::uint32_t len = 1;
    const char d = i + 1 < n ? t[i + 1] : '\0';
    switch (c) {
      case ';':
        kind = TokenKind::Semicolon;
        break;
      case ',':
        kind = TokenKind::Comma;
        break;
      case ':':
        kind = TokenKind::Colon;
        break;
      case '.':
        kind = TokenKind::Dot;
        break;
      case '\'':
        kind = TokenKind::Prime;
        break;
      case '[':
        kind = TokenKind::LBracket;
        break;
      case ']':
        kind = TokenKind::RBracket;
        break;
      case '(':
        kind = TokenKind::LParen;
        break;
      case ')':
        kind = TokenKind::RParen;
        break;
      case '+':
        kind = TokenKind::Plus;
        break;
      case '-':
        kind = TokenKind::Minus;
        break;
      case '*':
        kind = TokenKind::Star;
        break;
      case '/':
        kind = TokenKind::Slash;
        break;
      case '^':
        kind = TokenKind::Caret;
        break;
      case '=':
        if (d == '=')
          kind = TokenKind::EqualEqual, len = 2;
        else
          kind = TokenKind::Assign;
        break;
      case '<':
        if (d == '=')
          kind = TokenKind::LessEqual, len = 2;
        else
          kind = TokenKind::Less;
        break;
      case '>':
        if (d == '=')
          kind = TokenKind::GreaterEqual, len = 2;
        else
          kind = TokenKind::Greater;
        break;
      case '!':
        if (d == '=') {
          kind = TokenKind::NotEqual;
          len = 2;
        }
        break;
      default:
        break;
    }
    if (kind != TokenKind::Eof) {
      i += len;
      return {kind, start, len};
    }
    // A run of characters that start no token: one report for the run.
    ++i;
    while (i < n && !starts_token(t[i])) ++i;
    std::string shown(t.substr(start, std::min<std::uint32_t>(i - start, 16)));
    const auto first = static_cast<unsigned char>(c);
    std::string message;
    if (first < 0x20 || first == 0x7F) {
      static const char* hex = "0123456789ABCDEF";
      message = std::string("invalid control character 0x") + hex[first >> 4] + hex[first & 15];
    } else if (first >= 0x80) {
      message = "non-ASCII character in source (only comments and strings may hold them)";
    } else {
      message = "invalid character '" + shown.substr(0, 1) + "'";
    }
    diagnostics.report(DiagKind::InvalidCharacter, range(start, i), message);
  }
  return {TokenKind::Eof, n, 0};
}

TokenBuffer lex(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics) {
  TokenBuffer buffer;
  buffer.file = file;
  buffer.text = sources.text(file);
  // Reserving is free (pages are touched only when written): never reallocate for a typical
  // spec, which has one token per 5 to 6 bytes.
  buffer.tokens.reserve(buffer.text.size() / 3 + 16);
  Lexer lexer(sources, file, diagnostics);
  for (;;) {
    buffer.tokens.push_back(lexer.next());
    if (buffer.tokens.back().kind == TokenKind::Eof) break;
  }
  return buffer;
}

}  // namespace mmca::dsl
