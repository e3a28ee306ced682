// Scripted sessions with the server: requests in, responses checked. Locations are checked
// against positions found by searching the files' text, and diagnostics against the CLI's
// `mmca check --format json` for the same file.
#include <catch2/catch.hpp>

#include <cstdio>

#include "lsp_util.hpp"
#include "run_command.hpp"

using namespace lsptest;

namespace {

const fs::path kDoor = fs::path(MMCA_SOURCE_DIR) / "examples/door_opening/door.mmca";
const fs::path kLib = fs::path(MMCA_SOURCE_DIR) / "robots/lib/Puma560_XR4000.mmca";

std::string door_uri() {
  return mmca::lsp::path_to_uri(kDoor.string());
}

json cli_check(const fs::path& spec) {
  const std::string cmd =
      std::string(MMCA_EXE) + " check --format json '" + spec.string() + "' 2>/dev/null";
  return json::parse(mmca::test::run_command(cmd).out);
}

std::vector<std::string> labels(const json& completion) {
  std::vector<std::string> out;
  for (const auto& i : completion["result"]["items"]) out.push_back(i["label"]);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("initialize announces the features, requests before it are refused", "[session]") {
  mmca::lsp::Server raw;
  auto early = raw.handle({{"jsonrpc", "2.0"},
                           {"id", 1},
                           {"method", "textDocument/hover"},
                           {"params", json::object()}});
  REQUIRE(early.size() == 1);
  CHECK(early[0]["error"]["code"] == -32002);
  Client c;
  auto again =
      c.request("initialize",
                {{"capabilities", {{"general", {{"positionEncodings", {"utf-8", "utf-16"}}}}}}});
  const auto& caps = again["result"]["capabilities"];
  CHECK(caps["positionEncoding"] == "utf-8");
  CHECK(caps["hoverProvider"] == true);
  CHECK(caps["definitionProvider"] == true);
  CHECK(caps["documentSymbolProvider"] == true);
  CHECK(caps["textDocumentSync"]["change"] == 1);
  CHECK(c.request("no/such", json::object())["error"]["code"] == -32601);
  CHECK(c.request("textDocument/hover",
                  {{"textDocument", {{"uri", "file:///nope.mmca"}}},
                   {"position", {{"line", 0}, {"character", 0}}}})["error"]["code"] == -32602);
  CHECK(c.request("shutdown", nullptr)["result"].is_null());
  c.notify("exit", nullptr);
  CHECK(c.server.exited());
  CHECK(c.server.exit_code() == 0);
}

TEST_CASE("diagnostics on open and change, at the CLI's locations", "[session][diagnostics]") {
  const fs::path dir = scratch("diagnostics");
  std::string text = read(kDoor);
  // Two errors: an unknown transition target and an event the type does not declare.
  text.replace(text.find("TRANSITION[Got_Grip] = Pull;"), 28, "TRANSITION[Got_Grip] = Pul;");
  text.replace(text.find("TRANSITION[Ready] = End;"), 24, "TRANSITION[Redy] = End;");
  const fs::path bad = dir / "bad.mmca";
  write(bad, text);
  const json cli = cli_check(bad);
  REQUIRE(cli["errors"].get<int>() >= 2);

  Client c;
  const std::string uri = mmca::lsp::path_to_uri(bad.string());
  c.open(uri, text);
  const json d = c.diagnostics(uri);
  REQUIRE(d.is_array());
  REQUIRE(d.size() == cli["diagnostics"].size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const json& want = cli["diagnostics"][i];
    INFO(d[i].dump());
    CHECK(d[i]["code"] == want["code"]);
    CHECK(d[i]["source"] == "mmca");
    CHECK(d[i]["severity"] == (want["severity"] == "error" ? 1 : 2));
    // ASCII text: LSP's 0-based line/character is the CLI's 1-based line/column minus one; the
    // CLI's end is inclusive, LSP's exclusive.
    CHECK(d[i]["range"]["start"]["line"] == want["line"].get<int>() - 1);
    CHECK(d[i]["range"]["start"]["character"] == want["column"].get<int>() - 1);
    CHECK(d[i]["range"]["end"]["line"] == want["end_line"].get<int>() - 1);
    CHECK(d[i]["range"]["end"]["character"] == want["end_column"].get<int>());
  }
  // The error's place, from the text itself: 'Pul' after "TRANSITION[Got_Grip] = ".
  const auto pul = find_pos(text, "= Pul;");
  bool found = false;
  for (const auto& x : d)
    found |= x["range"]["start"]["line"] == pul.first &&
             x["range"]["start"]["character"] == pul.second + 2;
  CHECK(found);

  // Fixed in the editor: the errors go away at once (nothing saved).
  c.change(uri, read(kDoor), 2);
  CHECK(c.diagnostics(uri).empty());
}

TEST_CASE("hover: the primitive's contract on TYPE, a parameter's declaration",
          "[session][hover]") {
  Client c;
  const std::string text = read(kDoor);
  c.open(door_uri(), text);
  REQUIRE(c.diagnostics(door_uri()).empty());
  auto pos = find_pos(text, "Visual_Servo");
  const json h = c.at("textDocument/hover", door_uri(), {pos.first, pos.second + 3});
  REQUIRE(h["result"].is_object());
  const std::string md = h["result"]["contents"]["value"];
  INFO(md);
  CHECK(h["result"]["contents"]["kind"] == "markdown");
  // What the robot library declares, as written there.
  const std::string lib = read(kLib);
  for (const char* decl :
       {"PARAM Gain : 1/s IN [0.1, 20] = 2;", "PARAM Tolerance : m IN [0.0001, 0.1] = 0.005;",
        "PARAM Object : SYMBOL;", "FLOW ex' = -Min_Approach + wx;",
        "INPUT wx : m/s IN [-0.57, 0.93];", "ENTRY e0 = ex + ey + ez;"}) {
    REQUIRE(lib.find(decl) != std::string::npos);
    CHECK(md.find(decl) != std::string::npos);
  }
  CHECK(md.find("EVENT End_Position WHEN") != std::string::npos);
  CHECK(md.find("FAULT EVENT Out_Of_Reach WHEN") != std::string::npos);
  CHECK(h["result"]["range"]["start"] == json{{"line", pos.first}, {"character", pos.second}});
  CHECK(h["result"]["range"]["end"] == json{{"line", pos.first}, {"character", pos.second + 12}});

  pos = find_pos(text, "Radius = 0.8");
  const json p = c.at("textDocument/hover", door_uri(), pos);
  const std::string pm = p["result"]["contents"]["value"];
  CHECK(pm.find("PARAM Radius : m IN [0.1, 3] = 0.8;") != std::string::npos);
  CHECK(pm.find("Follow_Arc") != std::string::npos);
  // White space and comments have nothing to show.
  CHECK(c.at("textDocument/hover", door_uri(), find_pos(text, "% Servo"))["result"].is_null());
}

TEST_CASE("definition: type -> PRIMITIVE, target -> node, INTERFACE -> library",
          "[session][definition]") {
  Client c;
  const std::string text = read(kDoor);
  const std::string lib = read(kLib);
  c.open(door_uri(), text);
  const std::string lib_uri = mmca::lsp::path_to_uri(fs::canonical(kLib).string());

  json r = c.at("textDocument/definition", door_uri(), find_pos(text, "Grasp_Object"));
  CHECK(r["result"]["uri"] == lib_uri);
  auto want = find_pos(lib, "PRIMITIVE Grasp_Object");
  CHECK(r["result"]["range"]["start"] ==
        json{{"line", want.first}, {"character", want.second + 10}});

  auto from = find_pos(text, "= Grasp;");  // TRANSITION[End_Position] = Grasp;
  r = c.at("textDocument/definition", door_uri(), {from.first, from.second + 3});
  want = find_pos(text, "NAME = Grasp;");
  CHECK(r["result"]["uri"] == door_uri());
  CHECK(r["result"]["range"]["start"] ==
        json{{"line", want.first}, {"character", want.second + 7}});

  r = c.at("textDocument/definition", door_uri(), {0, 14});  // INTERFACE = Puma560_XR4000;
  CHECK(r["result"]["uri"] == lib_uri);
  want = find_pos(lib, "INTERFACE Puma560_XR4000");
  CHECK(r["result"]["range"]["start"]["line"] == want.first);

  from = find_pos(text, "TRANSITION[Ready]");
  r = c.at("textDocument/definition", door_uri(), {from.first, from.second + 12});
  want = find_pos(lib, "EVENT Ready");
  CHECK(r["result"]["range"]["start"] ==
        json{{"line", want.first}, {"character", want.second + 6}});
  // End has no declaration.
  from = find_pos(text, "= End;");
  CHECK(c.at("textDocument/definition", door_uri(), {from.first, from.second + 2})["result"]
            .is_null());
}

TEST_CASE("completion: events in [ ], nodes after =, types, parameters, keywords",
          "[session][completion]") {
  Client c;
  const std::string base = read(kDoor);
  // The Grasp node being edited: a new transition half typed.
  std::string text = base;
  const std::size_t at = text.find("  TRANSITION[Lost_Grip]");
  text.insert(at, "  TRANSITION[\n");
  c.open(door_uri(), text);
  auto pos = find_pos(text, "TRANSITION[\n");
  CHECK(labels(c.at("textDocument/completion", door_uri(), {pos.first, pos.second + 11})) ==
        std::vector<std::string>{"Got_Grip", "Lost_Grip"});

  text = base;
  text.insert(text.find("  TRANSITION[Lost_Grip]"), "  TRANSITION[Got_Grip] = \n");
  c.change(door_uri(), text, 2);
  pos = find_pos(text, "TRANSITION[Got_Grip] = \n");
  CHECK(labels(c.at("textDocument/completion", door_uri(), {pos.first, pos.second + 23})) ==
        std::vector<std::string>{"Approach", "End", "Grasp", "Pull"});

  text = base;
  text.replace(text.find("TYPE = Follow_Arc;"), 18, "TYPE = Fo");
  c.change(door_uri(), text, 3);
  pos = find_pos(text, "TYPE = Fo");
  CHECK(labels(c.at("textDocument/completion", door_uri(), {pos.first, pos.second + 9})) ==
        std::vector<std::string>{"Follow_Arc", "Grasp_Object", "Visual_Servo"});

  // At the start of a statement in Pull: the keywords and Follow_Arc's parameters not yet set
  // (Radius and Angle are).
  text = base;
  text.insert(text.find("  Radius = 0.8;"), "  \n");
  c.change(door_uri(), text, 4);
  pos = find_pos(text, "  \n  Radius");
  CHECK(
      labels(c.at("textDocument/completion", door_uri(), {pos.first, 2})) ==
      std::vector<std::string>{"END", "Grace", "Min_Speed", "NAME", "Speed", "TRANSITION", "TYPE"});
  // At the top level: the file-level keywords.
  CHECK(
      labels(c.at("textDocument/completion", door_uri(), {0, 0})) ==
      std::vector<std::string>{"BEGIN", "IMPORT", "INITNODE", "INTERFACE", "PRIMITIVE", "VERIFY"});
}

TEST_CASE("document symbols: nodes with their types and transitions, primitives",
          "[session][symbols]") {
  Client c;
  const std::string text = read(kDoor);
  c.open(door_uri(), text);
  const json s =
      c.request("textDocument/documentSymbol", {{"textDocument", {{"uri", door_uri()}}}})["result"];
  REQUIRE(s.size() == 3);
  CHECK(s[0]["name"] == "Approach");
  CHECK(s[0]["detail"] == "Visual_Servo");
  CHECK(s[1]["name"] == "Grasp");
  CHECK(s[1]["children"].size() == 2);
  CHECK(s[1]["children"][1]["name"] == "Lost_Grip");
  CHECK(s[1]["children"][1]["detail"] == "-> Approach");
  CHECK(s[2]["selectionRange"]["start"]["line"] == find_pos(text, "NAME = Pull").first);

  const std::string lib = read(kLib);
  const std::string lib_uri = mmca::lsp::path_to_uri(kLib.string());
  c.open(lib_uri, lib);
  const json ls =
      c.request("textDocument/documentSymbol", {{"textDocument", {{"uri", lib_uri}}}})["result"];
  std::vector<std::string> names;
  for (const auto& x : ls) names.push_back(x["name"]);
  CHECK(std::count(names.begin(), names.end(), "Visual_Servo") == 1);
  CHECK(std::count(names.begin(), names.end(), "Puma560_XR4000") == 1);
}

namespace {
// A spec that imports lib.mmca (its primitive Wait with event Done), both written to `dir`.
struct Dependents {
  fs::path dir;
  std::string lib_v1 = "PRIMITIVE Wait\n  EVENT Done;\nEND\n";
  std::string spec =
      "IMPORT \"lib.mmca\";\nINTERFACE Here CHANNEL a[1] : m RATE 10 Hz; END\n"
      "INTERFACE = Here; INITNODE = A;\nBEGIN NAME = A; TYPE = Wait; TRANSITION[Done] = End; END\n";
  std::string lib_uri, spec_uri;
  explicit Dependents(const std::string& name) : dir(scratch(name)) {
    write(dir / "lib.mmca", lib_v1);
    write(dir / "spec.mmca", spec);
    lib_uri = mmca::lsp::path_to_uri((dir / "lib.mmca").string());
    spec_uri = mmca::lsp::path_to_uri((dir / "spec.mmca").string());
  }
};
}  // namespace

TEST_CASE("a change re-checks the document's open dependents", "[session][dependents]") {
  const Dependents f("dependents");
  const auto& [dir, lib_v1, spec, lib_uri, spec_uri] = f;
  Client c;
  c.open(spec_uri, spec);
  c.open(lib_uri, lib_v1);
  REQUIRE(c.diagnostics(spec_uri).empty());
  const int before = c.publishes(spec_uri);
  // The event renamed in the library (and saved): the spec's transition is now an error.
  const std::string lib_v2 = "PRIMITIVE Wait\n  EVENT Finished;\nEND\n";
  write(dir / "lib.mmca", lib_v2);
  c.change(lib_uri, lib_v2, 2);
  CHECK(c.publishes(spec_uri) == before + 1);
  const json d = c.diagnostics(spec_uri);
  REQUIRE(d.size() >= 1);
  CHECK(d[0]["range"]["start"]["line"] == 3);
  CHECK(d[0]["severity"] == 1);
}

TEST_CASE("dependents are checked against the libraries' unsaved text", "[session][dependents]") {
  // The library on disk never changes: only the editor's text does. The spec follows the
  // unsaved text while the library is open, and the disk again once it is closed.
  const Dependents f("unsaved");
  const auto& [dir, lib_disk, spec, lib_uri, spec_uri] = f;
  Client c;
  c.open(lib_uri, lib_disk);
  c.open(spec_uri, spec);
  REQUIRE(c.diagnostics(spec_uri).empty());
  c.change(lib_uri, "PRIMITIVE Wait\n  EVENT Finished;\nEND\n", 2);  // not saved
  const json d = c.diagnostics(spec_uri);
  REQUIRE(d.size() >= 1);
  CHECK(d[0]["range"]["start"]["line"] == 3);
  CHECK(d[0]["severity"] == 1);
  // Opening the spec again now also reads the unsaved library.
  c.open(spec_uri, spec);
  CHECK(c.diagnostics(spec_uri).size() >= 1);
  // Closed without saving: the spec is checked against the file on disk, which is fine.
  c.notify("textDocument/didClose", {{"textDocument", {{"uri", lib_uri}}}});
  CHECK(c.diagnostics(spec_uri).empty());
}
