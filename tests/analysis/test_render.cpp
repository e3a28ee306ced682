// Rendering: findings as compiler-style text, JSON with the documented keys, and SARIF 2.1.0
// with the structure the schema requires (checked field by field here).
#include "specs.hpp"

#include <nlohmann/json.hpp>

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

const char* kSpec = R"(INTERFACE Sim
  CHANNEL s[1] : m RATE 100 Hz;
END
INTERFACE = Sim;
INITNODE = A;
PRIMITIVE T
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT x <= 5 m;
  EVENT Left WHEN x + y <= 4 m;
  EVENT Right WHEN x - y >= 1 m;
END
BEGIN
  NAME = A;
  TYPE = T;
  TRANSITION[Left] = End;
  TRANSITION[Right] = End;
END
)";

struct Rendered {
  compiler::CompileResult compiled;
  VerifyReport report;
};

Rendered render() {
  Rendered r{compiler::compile_source("render.mmca", kSpec), {}};
  REQUIRE(r.compiled.program);
  r.report = run_verify(*r.compiled.program);
  return r;
}

}  // namespace

TEST_CASE("findings print like compiler diagnostics", "[render]") {
  Rendered r = render();
  const LocationMap locations(*r.compiled.program, r.compiled.sources);
  const auto diags = to_diagnostics(r.report.findings, locations);
  dsl::TextOptions t;
  t.summary = false;
  const std::string text = dsl::render_text(diags, r.compiled.sources, t);
  INFO(text);
  // file:line:col: severity: message [kind], the source line and a caret line
  CHECK(text.find("render.mmca:17:3: note: guards of events 'Left' and 'Right' overlap") !=
        std::string::npos);
  CHECK(text.find("[overlap]") != std::string::npos);
  CHECK(text.find("  TRANSITION[Left] = End;\n  ^~~~") != std::string::npos);
  CHECK(text.find("note: guard of 'Left': x + y <= 4") != std::string::npos);
  // the blocking of x <= 5 where neither guard holds (x = 5, y in (1, 4)... no: y < 4 - 5 is
  // impossible, x - y >= 1 fails for y > 4): an error
  CHECK(text.find("error: node 'A' can block") != std::string::npos);
}

TEST_CASE("finding JSON carries kind, severity, node, events, witness and location", "[render]") {
  Rendered r = render();
  const LocationMap locations(*r.compiled.program, r.compiled.sources);
  REQUIRE_FALSE(r.report.findings.empty());
  for (const Finding& f : r.report.findings) {
    const nlohmann::json j = finding_to_json(f, locations);
    INFO(j.dump(2));
    REQUIRE(j.contains("kind"));
    CHECK(kind_from_name(j["kind"].get<std::string>()).has_value());
    CHECK((j["severity"] == "warning" || j["severity"] == "error" || j["severity"] == "note"));
    CHECK(j["node"] == "A");
    CHECK(j["events"].is_array());
    CHECK((j["witness"].is_object() || j["witness"].is_null()));
    REQUIRE(j["location"].is_object());
    CHECK(j["location"]["file"] == "render.mmca");
    CHECK(j["location"]["line"].get<int>() > 0);
    if (j["kind"] == "overlap") {
      CHECK(j["events"] == nlohmann::json::array({"Left", "Right"}));
      CHECK(j["witness"].contains("x"));
      CHECK(j["witness"].contains("y"));
      CHECK(j["witness_exact"].is_object());
    }
  }
  // every kind name round-trips
  for (int k = 0; k < kFindingKindCount; ++k) {
    const auto kind = static_cast<FindingKind>(k);
    CHECK(kind_from_name(kind_name(kind)) == kind);
  }
}

// The required structure of SARIF 2.1.0 (sarif-schema-2.1.0.json): a log has `version` "2.1.0"
// and `runs`; a run has `tool.driver` with a `name`; a result has a `message` with `text` (or an
// id); `level` is one of none/note/warning/error; `ruleIndex` points at `tool.driver.rules`
// whose id equals `ruleId`; a physicalLocation has an artifactLocation and a region whose
// startLine/startColumn are >= 1 and end not before start.
void check_sarif(const nlohmann::json& log) {
  REQUIRE(log.is_object());
  CHECK(log["version"] == "2.1.0");
  if (log.contains("$schema")) CHECK(log["$schema"].is_string());
  REQUIRE(log["runs"].is_array());
  REQUIRE(log["runs"].size() >= 1);
  for (const auto& run : log["runs"]) {
    REQUIRE(run["tool"]["driver"]["name"].is_string());
    const auto& driver = run["tool"]["driver"];
    const nlohmann::json rules =
        driver.contains("rules") ? driver["rules"] : nlohmann::json::array();
    REQUIRE(rules.is_array());
    for (const auto& rule : rules) REQUIRE(rule["id"].is_string());
    REQUIRE(run["results"].is_array());
    for (const auto& res : run["results"]) {
      REQUIRE(res["message"].is_object());
      CHECK((res["message"].contains("text") || res["message"].contains("id")));
      if (res.contains("level")) {
        const std::string level = res["level"];
        CHECK((level == "none" || level == "note" || level == "warning" || level == "error"));
      }
      if (res.contains("ruleIndex")) {
        const int idx = res["ruleIndex"];
        REQUIRE(idx >= 0);
        REQUIRE(idx < static_cast<int>(rules.size()));
        CHECK(rules[static_cast<std::size_t>(idx)]["id"] == res["ruleId"]);
      }
      if (res.contains("properties")) CHECK(res["properties"].is_object());
      if (!res.contains("locations")) continue;
      REQUIRE(res["locations"].is_array());
      for (const auto& loc : res["locations"]) {
        if (!loc.contains("physicalLocation")) continue;
        const auto& phys = loc["physicalLocation"];
        REQUIRE(phys["artifactLocation"].is_object());
        CHECK(phys["artifactLocation"]["uri"].is_string());
        if (!phys.contains("region")) continue;
        const auto& reg = phys["region"];
        CHECK(reg["startLine"].get<int>() >= 1);
        if (reg.contains("startColumn")) CHECK(reg["startColumn"].get<int>() >= 1);
        if (reg.contains("endLine"))
          CHECK(reg["endLine"].get<int>() >= reg["startLine"].get<int>());
      }
    }
  }
}

TEST_CASE("SARIF of the findings has the structure of SARIF 2.1.0", "[render][sarif]") {
  Rendered r = render();
  const LocationMap locations(*r.compiled.program, r.compiled.sources);
  dsl::SarifTool tool;
  tool.version = "test";
  tool.rules = analysis_rules();
  const nlohmann::json log =
      dsl::render_sarif(to_diagnostics(r.report.findings, locations), r.compiled.sources, tool);
  INFO(log.dump(2));
  check_sarif(log);
  const auto& results = log["runs"][0]["results"];
  REQUIRE(results.size() == r.report.findings.size());
  bool overlap = false;
  for (const auto& res : results)
    if (res["ruleId"] == "overlap") {
      overlap = true;
      CHECK(res["level"] == "note");  // resolved by priority
      CHECK(res["properties"]["witness"].is_object());
      CHECK(res["properties"]["events"].size() == 2);
    }
  CHECK(overlap);
}

// Exposed for the end-to-end test, which validates the SARIF that `mmca verify` prints.
void check_sarif_log(const nlohmann::json& log) {
  check_sarif(log);
}
