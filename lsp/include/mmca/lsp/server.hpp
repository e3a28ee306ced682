// The MMCA language server (Language Server Protocol 3.17 over JSON-RPC 2.0).
//
// Server::handle takes one decoded message and returns what to send back: the response to a
// request and any notifications (textDocument/publishDiagnostics). serve() runs it over a pair
// of streams with the protocol's `Content-Length:` framing (`mmca lsp` uses stdin/stdout).
//
// Documents are synchronized in full (TextDocumentSyncKind.Full). Every open or change compiles
// the document with the same front end as `mmca check` and re-checks the open documents that
// depend on it (they import it or load it as their INTERFACE library). A compile reads every
// other open document from its editor text, saved or not (compiler::Options::unsaved_files),
// and the files that are not open from disk; closing a document re-checks its dependents
// against the file on disk.
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mmca::lsp {

struct ServerOptions {
  std::vector<std::string> lib_dirs;  // --lib DIR, before MMCA_PATH and the robot library
  std::string robot_lib_dir;          // empty: compiler::default_robot_lib_dir()
};

class Server {
 public:
  explicit Server(ServerOptions options = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Handles one message (request, notification or a response to us, which is ignored).
  std::vector<nlohmann::json> handle(const nlohmann::json& message);
  /// A body that is not JSON: the JSON-RPC parse error response.
  static nlohmann::json parse_error(const std::string& what);

  /// `exit` was received; the process exit code is 0 after `shutdown`, else 1 (LSP).
  bool exited() const { return exited_; }
  int exit_code() const { return shutdown_ ? 0 : 1; }

 private:
  struct State;
  std::unique_ptr<State> state_;
  bool shutdown_ = false;
  bool exited_ = false;
};

/// Reads one framed message body. nullopt at the end of the input (error empty) or on a framing
/// error (error set: a header without Content-Length, a short body...).
std::optional<std::string> read_message(std::istream& in, std::string& error);
void write_message(std::ostream& out, const nlohmann::json& message);

/// Serves until `exit` or the end of the input. Returns the process exit code (0 after a
/// shutdown/exit sequence, 1 otherwise, 2 on a framing error). Errors go to `log`.
int serve(std::istream& in, std::ostream& out, std::ostream& log, ServerOptions options = {});

// ---- helpers the server is built from (tested on their own) -----------------------------------

/// file:///a%20b/c.mmca -> /a b/c.mmca; nullopt for a URI that is not file://.
std::optional<std::string> uri_to_path(const std::string& uri);
std::string path_to_uri(const std::string& path);

/// Positions: a byte offset into `text` <-> an LSP position (0-based line, character counted
/// in UTF-16 code units, or bytes when `utf8`). Positions past a line's end clamp to it.
nlohmann::json offset_to_position(std::string_view text, std::uint32_t offset, bool utf8);
std::uint32_t position_to_offset(std::string_view text, int line, int character, bool utf8);

}  // namespace mmca::lsp
