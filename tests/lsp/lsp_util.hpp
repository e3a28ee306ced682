// Helpers of the LSP tests: a scripted client around an in-process Server, scratch directories,
// and the line (0-based) of the first line of a file that contains a string (the oracle for
// locations: found by reading the file, not by the server's own position code).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/lsp/server.hpp"

namespace lsptest {

using nlohmann::json;
namespace fs = std::filesystem;

inline std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

inline fs::path scratch(const std::string& name) {
  auto p = fs::path(MMCA_BINARY_DIR) / "lsp_tests_out" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// {line, column} (0-based) of the first occurrence of `needle` in `text` (ASCII text).
inline std::pair<int, int> find_pos(const std::string& text, const std::string& needle,
                                    std::size_t from = 0) {
  const std::size_t at = text.find(needle, from);
  if (at == std::string::npos) return {-1, -1};
  int line = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < at; ++i)
    if (text[i] == '\n') {
      ++line;
      start = i + 1;
    }
  return {line, static_cast<int>(at - start)};
}

struct Client {
  mmca::lsp::Server server;
  int next_id = 1;
  std::vector<json> notifications;

  Client()
      : server(mmca::lsp::ServerOptions{{}, (fs::path(MMCA_SOURCE_DIR) / "robots/lib").string()}) {
    request("initialize",
            {{"processId", nullptr}, {"rootUri", nullptr}, {"capabilities", json::object()}});
    notify("initialized", json::object());
  }

  json request(const std::string& method, const json& params) {
    const int id = next_id++;
    auto out =
        server.handle({{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}});
    json response;
    for (auto& m : out) {
      if (m.contains("id") && m["id"] == id)
        response = m;
      else
        notifications.push_back(m);
    }
    return response;
  }
  void notify(const std::string& method, const json& params) {
    for (auto& m : server.handle({{"jsonrpc", "2.0"}, {"method", method}, {"params", params}}))
      notifications.push_back(m);
  }
  void open(const std::string& uri, const std::string& text) {
    notify(
        "textDocument/didOpen",
        {{"textDocument", {{"uri", uri}, {"languageId", "mmca"}, {"version", 1}, {"text", text}}}});
  }
  void change(const std::string& uri, const std::string& text, int version) {
    notify("textDocument/didChange", {{"textDocument", {{"uri", uri}, {"version", version}}},
                                      {"contentChanges", json::array({{{"text", text}}})}});
  }
  /// The diagnostics of the last publish for `uri` (null if none was published).
  json diagnostics(const std::string& uri) const {
    // Backwards by index: clang 14 cannot parse libstdc++ 12's std::ranges::reverse_view.
    for (std::size_t i = notifications.size(); i-- > 0;) {
      const json& n = notifications[i];
      if (n["method"] == "textDocument/publishDiagnostics" && n["params"]["uri"] == uri)
        return n["params"]["diagnostics"];
    }
    return nullptr;
  }
  int publishes(const std::string& uri) const {
    int n = 0;
    for (const auto& m : notifications)
      n += m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri;
    return n;
  }
  json at(const std::string& method, const std::string& uri, std::pair<int, int> pos) {
    return request(method, {{"textDocument", {{"uri", uri}}},
                            {"position", {{"line", pos.first}, {"character", pos.second}}}});
  }
};

}  // namespace lsptest
