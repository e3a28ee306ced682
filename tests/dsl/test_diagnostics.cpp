#include <catch2/catch.hpp>

#include <set>

#include "mmca/dsl/diagnostics.hpp"

using namespace mmca::dsl;

namespace {
// Reference Levenshtein distance by plain recursion with memo (an independent formulation).
std::size_t ref_distance(const std::string& a, const std::string& b, std::size_t i, std::size_t j,
                         std::vector<std::vector<int>>& memo) {
  if (i == a.size()) return b.size() - j;
  if (j == b.size()) return a.size() - i;
  int& m = memo[i][j];
  if (m >= 0) return static_cast<std::size_t>(m);
  std::size_t best = ref_distance(a, b, i + 1, j + 1, memo) + (a[i] == b[j] ? 0 : 1);
  best = std::min(best, ref_distance(a, b, i + 1, j, memo) + 1);
  best = std::min(best, ref_distance(a, b, i, j + 1, memo) + 1);
  m = static_cast<int>(best);
  return best;
}
}  // namespace

TEST_CASE("the diagnostic table: unique stable codes, grouped by phase", "[diagnostics]") {
  std::set<std::string> codes;
  Phase last = Phase::Lexical;
  for (const auto& row : diagnostic_table()) {
    CHECK(codes.insert(row.code).second);
    CHECK(std::string(row.code).size() == 5);
    CHECK((row.code[0] == 'E' || row.code[0] == 'W'));
    CHECK((row.code[0] == 'W') == (row.severity == Severity::Warning));
    CHECK(static_cast<int>(row.phase) >= static_cast<int>(last));  // grouped, in phase order
    last = row.phase;
    CHECK(info(row.kind).code == row.code);
    CHECK(find_diagnostic(row.code) == &info(row.kind));
  }
  CHECK(find_diagnostic("E9999") == nullptr);
  CHECK(std::string(info(DiagKind::DuplicateNode).code) == "E0403");
}

TEST_CASE("edit distance agrees with a reference formulation", "[diagnostics]") {
  const std::vector<std::string> words = {"",      "a",     "Grasp",  "Grsp",     "Garsp",
                                          "grasp", "Pull",  "Push",   "Approach", "Aproach",
                                          "End",   "Ready", "kitten", "sitting"};
  for (const auto& a : words)
    for (const auto& b : words) {
      std::vector<std::vector<int>> memo(a.size() + 1, std::vector<int>(b.size() + 1, -1));
      CHECK(edit_distance(a, b) == ref_distance(a, b, 0, 0, memo));
    }
  CHECK(edit_distance("kitten", "sitting") == 3);
}

TEST_CASE("did you mean: close names only", "[diagnostics]") {
  const std::vector<std::string> names = {"Approach", "Grasp", "Pull", "End"};
  CHECK(closest_match("Grsp", names) == std::optional<std::string>("Grasp"));
  CHECK(closest_match("grasp", names) == std::optional<std::string>("Grasp"));
  CHECK(closest_match("Aproach", names) == std::optional<std::string>("Approach"));
  CHECK_FALSE(closest_match("Door", names));
  CHECK_FALSE(closest_match("Grasp", names));  // never the name itself
  CHECK(did_you_mean("Pul", names) == "; did you mean 'Pull'?");
  CHECK(did_you_mean("Xyzzy", names).empty());
}

namespace {
struct Sample {
  SourceManager sm;
  std::vector<Diagnostic> diags;
};
std::unique_ptr<Sample> sample() {
  auto s = std::make_unique<Sample>();
  const FileId f = s->sm.add_buffer("dir/door.mmca",
                                    "BEGIN\n  NAME = Grasp;\nEND\nBEGIN\n\tNAME = Grasp;\nEND\n");
  DiagnosticEngine e;
  e.report(DiagKind::DuplicateNode, {f, 40, 45}, "node 'Grasp' is defined twice")
      .note("first defined here", {f, 15, 20});
  auto& w = e.report(DiagKind::UnreachableNode, {f, 40, 45}, "node 'Grasp' is not reachable");
  w.extra = {{"witness", {{"x", 1.5}}}};
  e.report(Severity::Error, "A0101", {}, "an analysis finding without a location");
  s->diags = e.take();
  return s;
}
}  // namespace

TEST_CASE("text rendering: location, message, code, source line, caret, notes", "[diagnostics]") {
  auto s = sample();
  TextOptions o;
  const std::string text = render_text(s->diags, s->sm, o);
  const std::string expected =
      "dir/door.mmca:5:9: error: node 'Grasp' is defined twice [E0403]\n"
      "\tNAME = Grasp;\n"
      "\t       ^~~~~\n"
      "dir/door.mmca:2:10: note: first defined here\n"
      "  NAME = Grasp;\n"
      "         ^~~~~\n"
      "dir/door.mmca:5:9: warning: node 'Grasp' is not reachable [W0801]\n"
      "\tNAME = Grasp;\n"
      "\t       ^~~~~\n"
      "error: an analysis finding without a location [A0101]\n"
      "2 errors and 1 warning generated.\n";
  CHECK(text == expected);
}

TEST_CASE("werror promotes warnings, counts", "[diagnostics]") {
  auto s = sample();
  CHECK(count(s->diags, Severity::Warning) == 1);
  promote_warnings(s->diags);
  CHECK(count(s->diags, Severity::Warning) == 0);
  CHECK(count(s->diags, Severity::Error) == 3);
}

TEST_CASE("JSON rendering has the documented keys", "[diagnostics]") {
  auto s = sample();
  const nlohmann::json j = render_json(s->diags, s->sm);
  CHECK(j["errors"] == 2);
  CHECK(j["warnings"] == 1);
  const auto& d = j["diagnostics"][0];
  CHECK(d["severity"] == "error");
  CHECK(d["code"] == "E0403");
  CHECK(d["message"] == "node 'Grasp' is defined twice");
  CHECK(d["file"] == "dir/door.mmca");
  CHECK(d["line"] == 5);
  CHECK(d["column"] == 9);
  CHECK(d["end_line"] == 5);
  CHECK(d["end_column"] == 13);
  REQUIRE(d["notes"].size() == 1);
  CHECK(d["notes"][0]["message"] == "first defined here");
  CHECK(d["notes"][0]["line"] == 2);
  CHECK(d["notes"][0]["column"] == 10);
  CHECK_FALSE(d.contains("extra"));
  CHECK(j["diagnostics"][1]["extra"]["witness"]["x"] == 1.5);
  CHECK(j["diagnostics"][2]["file"] == "");
  CHECK(j["diagnostics"][2]["line"] == 0);
}

TEST_CASE("SARIF 2.1.0: the structure the schema requires", "[diagnostics]") {
  auto s = sample();
  SarifTool tool;
  tool.version = "0.1.0";
  tool.rules = {{"A0101", "SomeAnalysis", "an analysis rule"}};
  const nlohmann::json j = render_sarif(s->diags, s->sm, tool);
  CHECK(j["version"] == "2.1.0");
  CHECK(j["$schema"].get<std::string>().find("sarif-2.1.0") != std::string::npos);
  REQUIRE(j["runs"].size() == 1);
  const auto& run = j["runs"][0];
  const auto& driver = run["tool"]["driver"];
  CHECK(driver["name"] == "mmca");
  CHECK(driver["version"] == "0.1.0");
  const auto& rules = driver["rules"];
  const auto& results = run["results"];
  REQUIRE(results.size() == 3);
  for (const auto& r : results) {
    // ruleIndex points at the rule with the result's ruleId.
    CHECK(rules[r["ruleIndex"].get<std::size_t>()]["id"] == r["ruleId"]);
    CHECK(r["message"]["text"].is_string());
    const std::string level = r["level"];
    CHECK((level == "error" || level == "warning" || level == "note"));
  }
  CHECK(rules[0]["id"] == "A0101");  // the caller's rules come first
  const auto& r0 = results[0];
  CHECK(r0["ruleId"] == "E0403");
  CHECK(r0["level"] == "error");
  const auto& phys = r0["locations"][0]["physicalLocation"];
  CHECK(phys["artifactLocation"]["uri"] == "dir/door.mmca");
  CHECK(phys["region"]["startLine"] == 5);
  CHECK(phys["region"]["startColumn"] == 9);
  CHECK(phys["region"]["endLine"] == 5);
  CHECK(phys["region"]["endColumn"] == 14);  // SARIF's end column is exclusive
  CHECK(r0["relatedLocations"][0]["message"]["text"] == "first defined here");
  CHECK(r0["relatedLocations"][0]["physicalLocation"]["region"]["startLine"] == 2);
  CHECK(results[1]["level"] == "warning");
  CHECK(results[1]["properties"]["witness"]["x"] == 1.5);
  CHECK_FALSE(results[2].contains("locations"));
  CHECK(run["columnKind"] == "unicodeCodePoints");
  CHECK(run["artifacts"][0]["location"]["uri"] == "dir/door.mmca");
}

TEST_CASE("SARIF URIs: relative stay relative, absolute become file://, odd bytes escaped",
          "[diagnostics]") {
  SourceManager sm;
  const FileId a = sm.add_buffer("/abs/my spec.mmca", "x");
  DiagnosticEngine e;
  e.report(DiagKind::InvalidCharacter, {a, 0, 1}, "m");
  const auto diags = e.take();
  const nlohmann::json j = render_sarif(diags, sm, SarifTool{});
  CHECK(j["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] ==
        "file:///abs/my%20spec.mmca");
}

TEST_CASE("the engine caps the recorded diagnostics but keeps counting", "[diagnostics]") {
  DiagnosticEngine e(3);
  for (int i = 0; i < 10; ++i) e.report(DiagKind::InvalidCharacter, {}, "x").note("n");
  CHECK(e.diagnostics().size() == 3);
  CHECK(e.error_count() == 10);
}

TEST_CASE("valid_utf8 keeps valid text and replaces every invalid sequence", "[diagnostics]") {
  const std::string fffd = "\xEF\xBF\xBD";
  CHECK(valid_utf8("plain ASCII") == "plain ASCII");
  CHECK(valid_utf8("\xC3\xA9t\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80") ==
        "\xC3\xA9t\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80");  // 2, 3 and 4-byte forms
  CHECK(valid_utf8("a\xFF"
                   "b") == "a" + fffd + "b");
  CHECK(valid_utf8("\xC0\xAF") == fffd + fffd);                        // overlong '/'
  CHECK(valid_utf8("\xED\xA0\x80") == fffd + fffd + fffd);             // a UTF-16 surrogate
  CHECK(valid_utf8("\xF4\x90\x80\x80") == fffd + fffd + fffd + fffd);  // above U+10FFFF
  CHECK(valid_utf8("\xE2\x82") == fffd + fffd);                        // truncated
  // The JSON renderer's output can always be dumped (nlohmann throws on invalid UTF-8).
  SourceManager sm;
  const FileId f = sm.add_buffer("bad\xFF.mmca", "\"\xFF\"");
  DiagnosticEngine e;
  e.report(DiagKind::ExpectedToken, {f, 0, 3}, "found string \"\xFF\"").note("\xFE", {f, 1, 2});
  const auto diags = e.take();
  CHECK_NOTHROW(render_json(diags, sm).dump());
  CHECK_NOTHROW(render_sarif(diags, sm, SarifTool{}).dump());
}
