// The server's view of one open document: its text, the compile result (every file it loaded,
// with their syntax trees) and what the features (features.cpp) compute from them.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/dsl/ast.hpp"

namespace mmca::lsp::detail {

struct Analysis {
  compiler::CompileResult result;
  std::vector<dsl::ast::File> files;  // by FileId, parsed from result.sources
  dsl::FileId doc = 0;                // the document itself (compile_source's first buffer)
  std::set<std::string> dependencies; // canonical paths of the other files it loaded
};

/// Compiles `text` as the file `path` and parses every file it loaded.
Analysis analyze(const std::string& path, const std::string& text,
                 const compiler::Options& options);

/// What the features need besides the analysis: the position encoding and the URI of a file.
struct Env {
  bool utf8 = false;
  const Analysis& a;
  std::string doc_uri;

  std::string_view text(dsl::FileId f) const { return a.result.sources.text(f); }
  std::string uri(dsl::FileId f) const;
  nlohmann::json range(const dsl::SourceRange& r) const;
  nlohmann::json location(const dsl::SourceRange& r) const;
};

/// The LSP diagnostics of the document (diagnostics in other files are shown at the start of
/// the document with their location in the message).
nlohmann::json diagnostics(const Env& env);
/// textDocument/hover, definition, completion, documentSymbol at a byte offset of the document.
nlohmann::json hover(const Env& env, std::uint32_t offset);
nlohmann::json definition(const Env& env, std::uint32_t offset);
nlohmann::json completion(const Env& env, std::uint32_t offset);
nlohmann::json document_symbols(const Env& env);

}  // namespace mmca::lsp::detail
