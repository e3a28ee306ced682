// The JSON-RPC side: lifecycle, document synchronization, dispatch of the feature requests,
// diagnostics of a changed document and of the open documents that depend on it.
#include <filesystem>
#include <iostream>
#include <map>

#include "internal.hpp"
#include "mmca/dsl/parser.hpp"
#include "mmca/lsp/server.hpp"

namespace mmca::lsp {

namespace detail {

Analysis analyze(const std::string& path, const std::string& text,
                 const compiler::Options& options) {
  Analysis a;
  a.result = compiler::compile_source(path, text, options);
  const dsl::SourceManager& sources = a.result.sources;
  dsl::DiagnosticEngine ignored;  // the compiler reported them already
  for (dsl::FileId f = 0; f < sources.file_count(); ++f) {
    a.files.push_back(dsl::parse_file(sources, f, ignored));
    if (f != a.doc && !sources.path(f).empty()) a.dependencies.insert(sources.path(f));
  }
  return a;
}

}  // namespace detail

namespace {

// JSON-RPC error codes (JSON-RPC 2.0 and LSP).
constexpr int kParseError = -32700;
constexpr int kInvalidRequest = -32600;
constexpr int kMethodNotFound = -32601;
constexpr int kInvalidParams = -32602;
constexpr int kInternalError = -32603;
constexpr int kServerNotInitialized = -32002;

struct RequestError : std::runtime_error {
  int code;
  RequestError(int c, const std::string& m) : std::runtime_error(m), code(c) {}
};

nlohmann::json error_response(const nlohmann::json& id, int code, const std::string& message) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}};
}

const nlohmann::json& member(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key))
    throw RequestError(kInvalidParams, std::string("missing '") + key + "'");
  return j.at(key);
}

std::string string_member(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = member(j, key);
  if (!v.is_string())
    throw RequestError(kInvalidParams, std::string("'") + key + "' must be a string");
  return v.get<std::string>();
}

int int_member(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = member(j, key);
  if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > (1 << 30))
    throw RequestError(kInvalidParams, std::string("'") + key + "' must be a non-negative integer");
  return v.get<int>();
}

}  // namespace

struct Server::State {
  ServerOptions options;
  bool initialized = false;
  bool utf8 = false;
  struct Document {
    std::string path;
    std::string canonical;  // its identity among the files a compile loads
    std::string text;
    detail::Analysis analysis;
  };
  std::map<std::string, Document> docs;  // by URI

  // The compiler options for document `self`: every other open document's text (saved or not)
  // stands in for its file, so a spec is checked against the libraries as the user sees them.
  compiler::Options compiler_options(const std::string& self) const {
    compiler::Options o;
    o.lib_dirs = options.lib_dirs;
    o.robot_lib_dir = options.robot_lib_dir;
    for (const auto& [uri, d] : docs)
      if (uri != self && !d.canonical.empty()) o.unsaved_files[d.canonical] = d.text;
    return o;
  }

  void analyze(const std::string& uri, Document& d) const {
    d.analysis = detail::analyze(d.path, d.text, compiler_options(uri));
  }

  Document& doc(const nlohmann::json& params) {
    const std::string uri = string_member(member(params, "textDocument"), "uri");
    auto it = docs.find(uri);
    if (it == docs.end()) throw RequestError(kInvalidParams, "document not open: " + uri);
    return it->second;
  }

  std::uint32_t offset(const Document& d, const nlohmann::json& params) const {
    const nlohmann::json& pos = member(params, "position");
    return position_to_offset(d.text, int_member(pos, "line"), int_member(pos, "character"), utf8);
  }

  detail::Env env(const std::string& uri, const Document& d) const {
    return detail::Env{utf8, d.analysis, uri};
  }

  nlohmann::json publish(const std::string& uri, const Document& d) const {
    return {{"jsonrpc", "2.0"},
            {"method", "textDocument/publishDiagnostics"},
            {"params", {{"uri", uri}, {"diagnostics", detail::diagnostics(env(uri, d))}}}};
  }

  // Re-checks every open document other than `uri` that loaded the file `canonical`.
  void recheck_dependents(const std::string& uri, const std::string& canonical,
                          std::vector<nlohmann::json>& out) {
    for (auto& [other_uri, other] : docs) {
      if (other_uri == uri || !other.analysis.dependencies.count(canonical)) continue;
      analyze(other_uri, other);
      out.push_back(publish(other_uri, other));
    }
  }

  // Re-checks `uri` and every open document that loaded it; one publish per document checked.
  void recheck(const std::string& uri, std::vector<nlohmann::json>& out) {
    Document& changed = docs.at(uri);
    analyze(uri, changed);
    out.push_back(publish(uri, changed));
    recheck_dependents(uri, changed.canonical, out);
  }

  nlohmann::json initialize(const nlohmann::json& params) {
    initialized = true;
    // LSP 3.17 position encodings: UTF-8 offsets are ours; else the mandatory UTF-16.
    if (params.is_object() && params.contains("capabilities")) {
      const auto& caps = params["capabilities"];
      if (caps.contains("general") && caps["general"].contains("positionEncodings")) {
        for (const auto& e : caps["general"]["positionEncodings"])
          if (e == "utf-8") utf8 = true;
      }
    }
    return {{"capabilities",
             {{"positionEncoding", utf8 ? "utf-8" : "utf-16"},
              {"textDocumentSync", {{"openClose", true}, {"change", 1}, {"save", true}}},
              {"hoverProvider", true},
              {"definitionProvider", true},
              {"completionProvider", {{"triggerCharacters", {"[", "="}}}},
              {"documentSymbolProvider", true}}},
            {"serverInfo", {{"name", "mmca"}, {"version", "1"}}}};
  }

  void did_open(const nlohmann::json& params, std::vector<nlohmann::json>& out) {
    const nlohmann::json& td = member(params, "textDocument");
    const std::string uri = string_member(td, "uri");
    const auto path = uri_to_path(uri);
    Document d;
    d.path = path ? *path : uri;
    std::error_code ec;
    if (path) d.canonical = std::filesystem::weakly_canonical(*path, ec).string();
    d.text = string_member(td, "text");
    docs[uri] = std::move(d);
    recheck(uri, out);
  }

  void did_change(const nlohmann::json& params, std::vector<nlohmann::json>& out) {
    Document& d = doc(params);
    const nlohmann::json& changes = member(params, "contentChanges");
    if (!changes.is_array() || changes.empty())
      throw RequestError(kInvalidParams, "no contentChanges");
    // Full synchronization: the last change holds the whole text.
    d.text = string_member(changes.back(), "text");
    recheck(string_member(member(params, "textDocument"), "uri"), out);
  }

  nlohmann::json request(const std::string& method, const nlohmann::json& params) {
    if (method == "initialize") return initialize(params);
    if (!initialized) throw RequestError(kServerNotInitialized, "initialize first");
    if (method == "textDocument/hover") {
      const Document& d = doc(params);
      return detail::hover(env(string_member(params["textDocument"], "uri"), d), offset(d, params));
    }
    if (method == "textDocument/definition") {
      const Document& d = doc(params);
      return detail::definition(env(string_member(params["textDocument"], "uri"), d),
                                offset(d, params));
    }
    if (method == "textDocument/completion") {
      const Document& d = doc(params);
      return detail::completion(env(string_member(params["textDocument"], "uri"), d),
                                offset(d, params));
    }
    if (method == "textDocument/documentSymbol") {
      const Document& d = doc(params);
      return detail::document_symbols(env(string_member(params["textDocument"], "uri"), d));
    }
    throw RequestError(kMethodNotFound, "method not supported: " + method);
  }

  void notification(const std::string& method, const nlohmann::json& params,
                    std::vector<nlohmann::json>& out) {
    if (!initialized) return;  // LSP: notifications before initialize are dropped
    if (method == "textDocument/didOpen") {
      did_open(params, out);
    } else if (method == "textDocument/didChange") {
      did_change(params, out);
    } else if (method == "textDocument/didSave") {
      const std::string uri = string_member(member(params, "textDocument"), "uri");
      if (docs.count(uri)) recheck(uri, out);
    } else if (method == "textDocument/didClose") {
      const std::string uri = string_member(member(params, "textDocument"), "uri");
      const auto it = docs.find(uri);
      const std::string canonical = it != docs.end() ? it->second.canonical : std::string();
      docs.erase(uri);
      out.push_back({{"jsonrpc", "2.0"},
                     {"method", "textDocument/publishDiagnostics"},
                     {"params", {{"uri", uri}, {"diagnostics", nlohmann::json::array()}}}});
      // its dependents read the file on disk again (the unsaved text is gone)
      if (!canonical.empty()) recheck_dependents(uri, canonical, out);
    }
    // initialized, $/cancelRequest, workspace/* and the rest: nothing to do.
  }
};

Server::Server(ServerOptions options) : state_(std::make_unique<State>()) {
  state_->options = std::move(options);
}
Server::~Server() = default;

nlohmann::json Server::parse_error(const std::string& what) {
  return error_response(nullptr, kParseError, "parse error: " + what);
}

std::vector<nlohmann::json> Server::handle(const nlohmann::json& message) {
  std::vector<nlohmann::json> out;
  if (!message.is_object() || message.value("jsonrpc", "") != "2.0") {
    out.push_back(error_response(nullptr, kInvalidRequest, "not a JSON-RPC 2.0 message"));
    return out;
  }
  const bool has_id = message.contains("id");
  if (!message.contains("method")) return out;  // a response to a request of ours: none are sent
  if (!message["method"].is_string()) {
    if (has_id)
      out.push_back(error_response(message["id"], kInvalidRequest, "method must be a string"));
    return out;
  }
  const std::string method = message["method"].get<std::string>();
  const nlohmann::json params = message.value("params", nlohmann::json::object());
  if (!has_id) {
    if (method == "exit") {
      exited_ = true;
      return out;
    }
    try {
      state_->notification(method, params, out);
    } catch (const std::exception&) {
      // A malformed notification has no one to answer to; drop it.
    }
    return out;
  }
  const nlohmann::json& id = message["id"];
  if (!id.is_string() && !id.is_number_integer()) {
    out.push_back(error_response(nullptr, kInvalidRequest, "id must be a string or an integer"));
    return out;
  }
  try {
    nlohmann::json result;
    if (method == "shutdown") {
      shutdown_ = true;
    } else {
      result = state_->request(method, params);
    }
    out.insert(out.begin(), nlohmann::json{{"jsonrpc", "2.0"}, {"id", id}, {"result", result}});
  } catch (const RequestError& e) {
    out.insert(out.begin(), error_response(id, e.code, e.what()));
  } catch (const nlohmann::json::exception& e) {
    out.insert(out.begin(), error_response(id, kInvalidParams, e.what()));
  } catch (const std::exception& e) {
    out.insert(out.begin(), error_response(id, kInternalError, e.what()));
  }
  return out;
}

int serve(std::istream& in, std::ostream& out, std::ostream& log, ServerOptions options) {
  Server server(std::move(options));
  std::string error;
  while (auto body = read_message(in, error)) {
    nlohmann::json message;
    try {
      message = nlohmann::json::parse(*body);
    } catch (const nlohmann::json::parse_error& e) {
      write_message(out, Server::parse_error(e.what()));
      continue;
    }
    for (const auto& reply : server.handle(message)) write_message(out, reply);
    if (server.exited()) return server.exit_code();
  }
  if (!error.empty()) {
    log << "mmca lsp: error: " << error << "\n";
    return 2;
  }
  return server.exit_code();  // the input ended without `exit`
}

}  // namespace mmca::lsp
