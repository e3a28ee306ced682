// `mmca lsp` as an editor runs it: framed messages on stdin, framed answers on stdout.
#include <catch2/catch.hpp>

#include <cstdio>
#include <sstream>

#include "lsp_util.hpp"

using namespace lsptest;

namespace {

std::string frame(const json& j) {
  const std::string body = j.dump();
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

struct Run {
  int code = -1;
  std::vector<json> messages;
  std::string framing_error;
};

Run run_session(const fs::path& dir, const std::string& input) {
  write(dir / "in", input);
  const std::string cmd = std::string(MMCA_EXE) + " lsp < '" + (dir / "in").string() + "' > '" +
                          (dir / "out").string() + "' 2>'" + (dir / "err").string() + "'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream out(read(dir / "out"));
  std::string error;
  while (auto body = mmca::lsp::read_message(out, error)) r.messages.push_back(json::parse(*body));
  r.framing_error = error;
  return r;
}

}  // namespace

TEST_CASE("stdio: a whole session through mmca lsp", "[stdio]") {
  const fs::path dir = scratch("stdio");
  const fs::path door = fs::path(MMCA_SOURCE_DIR) / "examples/door_opening/door.mmca";
  const std::string uri = mmca::lsp::path_to_uri(door.string());
  const std::string text = read(door);
  const auto type_pos = find_pos(text, "Grasp_Object");
  std::string in;
  in += frame({{"jsonrpc", "2.0"},
               {"id", 1},
               {"method", "initialize"},
               {"params", {{"capabilities", json::object()}}}});
  in += frame({{"jsonrpc", "2.0"}, {"method", "initialized"}, {"params", json::object()}});
  in += frame({{"jsonrpc", "2.0"},
               {"method", "textDocument/didOpen"},
               {"params",
                {{"textDocument",
                  {{"uri", uri}, {"languageId", "mmca"}, {"version", 1}, {"text", text}}}}}});
  in += frame({{"jsonrpc", "2.0"},
               {"id", 2},
               {"method", "textDocument/hover"},
               {"params",
                {{"textDocument", {{"uri", uri}}},
                 {"position", {{"line", type_pos.first}, {"character", type_pos.second}}}}}});
  in += "Content-Length: 5\r\n\r\n{oops";  // not JSON: a parse error, and the session goes on
  in += frame({{"jsonrpc", "2.0"}, {"id", 3}, {"method", "shutdown"}});
  in += frame({{"jsonrpc", "2.0"}, {"method", "exit"}});
  const Run r = run_session(dir, in);
  CHECK(r.code == 0);
  CHECK(r.framing_error.empty());
  REQUIRE(r.messages.size() == 5);
  CHECK(r.messages[0]["id"] == 1);
  CHECK(r.messages[0]["result"]["capabilities"]["positionEncoding"] == "utf-16");
  CHECK(r.messages[1]["method"] == "textDocument/publishDiagnostics");
  CHECK(r.messages[1]["params"]["diagnostics"].empty());
  CHECK(r.messages[2]["id"] == 2);
  CHECK(r.messages[2]["result"]["contents"]["value"].get<std::string>().find("EVENT Lost_Grip;") !=
        std::string::npos);
  CHECK(r.messages[3]["error"]["code"] == -32700);
  CHECK(r.messages[3]["id"].is_null());
  CHECK(r.messages[4]["id"] == 3);
}

TEST_CASE("stdio: exit without shutdown is status 1, a broken frame status 2", "[stdio]") {
  const fs::path dir = scratch("stdio-exit");
  const Run a = run_session(dir, frame({{"jsonrpc", "2.0"}, {"method", "exit"}}));
  CHECK(a.code == 1);
  const Run b = run_session(dir, "Content-Length: 100\r\n\r\n{}");
  CHECK(b.code == 2);
  CHECK(read(dir / "err").find("mmca lsp: error: the input ended inside a message") !=
        std::string::npos);
}
