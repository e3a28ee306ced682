// The recursive-descent parser for the grammar of docs/language.md, with error recovery: a
// syntax error is reported (E02xx, "expected X, found Y"), the parser skips to the next ';' or
// the start of the next item and goes on, so one run reports every independent error.
#pragma once

#include "mmca/dsl/ast.hpp"
#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/dsl/token.hpp"

namespace mmca::dsl {

/// Parses a lexed file.
ast::File parse(const TokenBuffer& tokens, DiagnosticEngine& diagnostics);
/// Lexes and parses one file of the manager.
ast::File parse_file(const SourceManager& sources, FileId file, DiagnosticEngine& diagnostics);

/// Parses `text` as a single expression (tests, tools); trailing tokens are an error.
ast::Expr parse_expression(const TokenBuffer& tokens, DiagnosticEngine& diagnostics);

}  // namespace mmca::dsl
