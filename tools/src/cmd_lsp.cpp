// mmca lsp: the language server on stdin/stdout (lsp/include/mmca/lsp/server.hpp), for editors
// (editors/vscode/, docs/editors.md). Exit status: 0 after shutdown and exit, 1 when the client
// exits without shutdown or the input ends, 2 on a framing error (or a usage error).
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "mmca/lsp/server.hpp"
#include "mmca/tools/command.hpp"

namespace mmca::tools {
namespace {

CommandAction setup(CLI::App& app) {
  auto options = std::make_shared<lsp::ServerOptions>();
  auto stdio = std::make_shared<bool>(true);
  app.add_option("--lib", options->lib_dirs,
                 "a directory searched for INTERFACE libraries (repeatable), before MMCA_PATH")
      ->type_name("DIR");
  app.add_flag("--stdio", *stdio, "talk over stdin/stdout (the default and only transport)");
  app.footer(
      "JSON-RPC 2.0 over stdio (Language Server Protocol 3.17): diagnostics, hover, definition, "
      "completion, document symbols. See docs/editors.md.");
  return [options, stdio] {
    std::ios::sync_with_stdio(false);
    return lsp::serve(std::cin, std::cout, std::cerr, *options);
  };
}

const bool registered =
    register_command({"lsp", "The language server for editors (LSP over stdin/stdout)", setup});

}  // namespace
}  // namespace mmca::tools
