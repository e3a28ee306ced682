// `mmca verify` and `mmca guards` end to end: exit codes, JSON, SARIF and the JUnit report.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "specs.hpp"
#include "temp_dir.hpp"

void check_sarif_log(const nlohmann::json& log);  // test_render.cpp

namespace {

namespace fs = std::filesystem;

using Run = mmca::test::CommandResult;

Run run(const std::string& args) {
  return mmca::test::run_command(std::string(MMCA_EXE) + " " + args + " 2>/dev/null");
}

// Every test case writes into its own directory (ctest -j2 runs cases as parallel processes).
std::string write_spec(const mmca::test::TempDir& dir, const std::string& name,
                       const std::string& text) {
  const fs::path file = dir / name;
  std::ofstream(file) << text;
  return file.string();
}

const char* kHeader =
    "INTERFACE Sim\n  CHANNEL s[1] : m RATE 100 Hz;\nEND\nINTERFACE = Sim;\n"
    "INITNODE = A;\n";

// clean: one event, a half-space guard, nothing to report
const char* kClean = R"(PRIMITIVE T
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT x <= 5 m;
  EVENT Done WHEN x >= 5 m;
END
BEGIN  NAME = A;  TYPE = T;  TRANSITION[Done] = End;  END
)";

// a warning only (Never is dead: x stays within [0, 10]) and a note (Left and Right overlap;
// Left, declared first, is taken there)
const char* kWarning = R"(PRIMITIVE T
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 10];
  EVENT Left WHEN x + y <= 4 m;
  EVENT Right WHEN x - y >= 1 m;
  EVENT Never WHEN x >= 20 m;
END
BEGIN
  NAME = A;  TYPE = T;
  TRANSITION[Left] = End;  TRANSITION[Right] = End;  TRANSITION[Never] = End;
END
)";

// an error finding (blocking)
const char* kError = R"(PRIMITIVE T
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT x <= 5 m;
  EVENT Out WHEN x >= 5 m AND y >= 3 m;
END
BEGIN  NAME = A;  TYPE = T;  TRANSITION[Out] = End;  END
)";

}  // namespace

TEST_CASE("mmca verify gates with the documented exit codes", "[cli]") {
  const mmca::test::TempDir dir("analysis-cli");
  const std::string clean = write_spec(dir, "clean.mmca", std::string(kHeader) + kClean);
  const std::string warn = write_spec(dir, "warn.mmca", std::string(kHeader) + kWarning);
  const std::string err = write_spec(dir, "err.mmca", std::string(kHeader) + kError);
  const std::string broken =
      write_spec(dir, "broken.mmca", std::string(kHeader) + "BEGIN NAME = A; END\n");
  CHECK(run("verify " + clean).code == 0);
  CHECK(run("verify " + warn).code == 0);
  CHECK(run("verify --werror " + warn).code == 1);
  CHECK(run("verify --werror " + clean).code == 0);
  CHECK(run("verify " + err).code == 1);
  CHECK(run("verify " + broken).code == 1);                                // compile error
  CHECK(run("verify /nonexistent/spec.mmca").code == 2);                   // I/O
  CHECK(run("verify --format yaml " + clean).code == 2);                   // usage
  CHECK(run("verify").code == 2);                                          // usage: no SPEC
  CHECK(run("verify --junit /nonexistent/dir/r.xml " + clean).code == 2);  // cannot write
  CHECK(run("guards " + warn).code == 0);
  CHECK(run("guards " + err).code == 1);
  CHECK(run("guards --werror " + warn).code == 1);
  CHECK(run("guards /nonexistent.mmca").code == 2);
}

TEST_CASE("mmca verify --format json lists findings with the documented keys", "[cli]") {
  const mmca::test::TempDir dir("analysis-cli");
  const std::string warn = write_spec(dir, "warn.mmca", std::string(kHeader) + kWarning);
  const Run r = run("verify --format json " + warn);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["command"] == "verify");
  CHECK(j["gate"] == "passed");
  REQUIRE(j["findings"].size() == 2);
  std::set<std::string> kinds;
  for (const auto& g : j["findings"]) kinds.insert(g["kind"].get<std::string>());
  CHECK(kinds == std::set<std::string>{"overlap", "dead_guard"});
  const auto& f = j["findings"][0]["kind"] == "overlap" ? j["findings"][0] : j["findings"][1];
  CHECK(f["severity"] == "note");
  CHECK(f["node"] == "A");
  CHECK(f["events"] == nlohmann::json::array({"Left", "Right"}));
  const double x = f["witness"]["x"], y = f["witness"]["y"];
  CHECK(x + y <= 4.0);  // the witness satisfies both guards (by hand)
  CHECK(x - y >= 1.0);
  CHECK(f["location"]["line"] == 15);  // the TRANSITION[Left] line
  CHECK(j["passes"].size() == 4);  // discrete, guards, reach, and simulation (mmca verify appends it)
  CHECK(j["passes"].back()["name"] == "simulation");
}

TEST_CASE("mmca verify --format sarif prints a valid SARIF 2.1.0 log", "[cli][sarif]") {
  const mmca::test::TempDir dir("analysis-cli");
  const std::string err = write_spec(dir, "err.mmca", std::string(kHeader) + kError);
  const Run r = run("verify --format sarif " + err);
  CHECK(r.code == 1);
  const nlohmann::json log = nlohmann::json::parse(r.out);
  check_sarif_log(log);
  bool blocking = false;
  for (const auto& res : log["runs"][0]["results"]) blocking |= res["ruleId"] == "blocking";
  CHECK(blocking);
}

TEST_CASE("mmca verify --junit writes a testcase per pass and per property", "[cli][junit]") {
  const std::string door =
      std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door_verified.mmca";
  const mmca::test::TempDir dir("analysis-cli");
  const fs::path xml = dir / "door.junit.xml";
  const Run r = run("verify " + door + " --junit " + xml.string());
  CHECK(r.code == 0);
  std::ifstream in(xml);
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  INFO(s);
  CHECK(s.rfind(R"(<?xml version="1.0" encoding="UTF-8"?>)", 0) == 0);
  CHECK(s.find("<testsuites") != std::string::npos);
  CHECK(s.find("name=\"compile\"") != std::string::npos);
  CHECK(s.find("name=\"discrete\"") != std::string::npos);
  CHECK(s.find("name=\"guards\"") != std::string::npos);
  CHECK(s.find("name=\"SAFE &quot;never pull before the grip&quot;: NOT (Pull AND g &lt; 1)\"") !=
        std::string::npos);
  CHECK(s.find("name=\"reach\"") != std::string::npos);
  CHECK(s.find("passed (reach): ") != std::string::npos);  // REACH End WITHIN 30 s
  CHECK(s.find("name=\"simulation\"") != std::string::npos);
  CHECK(s.find("tests=\"8\"") != std::string::npos);  // compile + 4 passes + 3 properties
  CHECK(s.find("failures=\"0\"") != std::string::npos);
  CHECK(s.find("skipped=\"0\"") != std::string::npos);  // SWEEP passed by the simulation

  // a failing spec: the failing pass is a <failure>
  const std::string err = write_spec(dir, "err.mmca", std::string(kHeader) + kError);
  const fs::path xml2 = dir / "err.junit.xml";
  CHECK(run("verify " + err + " --junit " + xml2.string()).code == 1);
  std::ifstream in2(xml2);
  std::stringstream s2;
  s2 << in2.rdbuf();
  CHECK(s2.str().find("<failure message=\"1 error finding(s)\"") != std::string::npos);
  CHECK(s2.str().find("failures=\"1\"") != std::string::npos);  // only the guards pass fails
}

TEST_CASE("the shipped example has the findings docs/analysis.md names", "[cli][example]") {
  const std::string spec = std::string(MMCA_SOURCE_DIR) + "/examples/analysis/findings.mmca";
  const Run r = run("verify --format json " + spec);
  CHECK(r.code == 1);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::set<std::string> kinds;
  for (const auto& f : j["findings"]) kinds.insert(f["kind"].get<std::string>());
  CHECK(kinds == std::set<std::string>{"blocking", "entry_invariant", "overlap", "dead_guard",
                                       "sample_skip"});
}

// The graph structure is computed once (ir::compute_structure) and reported once: `check` as the
// compiler's W0801/W0803, `verify` as the discrete pass's findings, in the same words.
TEST_CASE("structure findings: compiler warnings in check, discrete findings in verify, once",
          "[cli][structure]") {
  const mmca::test::TempDir dir("analysis-cli");
  const std::string spec = write_spec(dir, "structure.mmca", std::string(kHeader) + R"(PRIMITIVE T
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  EVENT Done WHEN x >= 5 m;
  EVENT Spare WHEN x >= 9 m;
END
BEGIN  NAME = A;  TYPE = T;  TRANSITION[Done] = End;  END
BEGIN  NAME = B;  TYPE = T;  TRANSITION[Done] = End;  TRANSITION[Spare] = End;  END
)");
  const Run c = run("check --format json " + spec);
  REQUIRE(c.code == 0);
  std::map<std::string, std::string> warnings;             // code -> message
  const nlohmann::json cj = nlohmann::json::parse(c.out);  // kept: the loop reads into it
  for (const auto& d : cj["diagnostics"])
    warnings[d["code"].get<std::string>()] = d["message"].get<std::string>();
  CHECK(warnings.size() == 2);
  REQUIRE(warnings.count("W0801"));  // B is not reachable
  REQUIRE(warnings.count("W0803"));  // A maps no transition to Spare
  CHECK(warnings["W0801"].find("'B'") != std::string::npos);

  const Run v = run("verify --format json " + spec);
  const nlohmann::json j = nlohmann::json::parse(v.out);
  for (const auto& d : j["diagnostics"]) CHECK(d["code"].get<std::string>().rfind("W08", 0) != 0);
  std::map<std::string, std::vector<std::string>> findings;  // kind -> messages
  for (const auto& f : j["findings"])
    findings[f["kind"].get<std::string>()].push_back(f["message"].get<std::string>());
  CHECK(findings["unreachable"] == std::vector<std::string>{warnings["W0801"]});
  CHECK(findings["unmapped_event"] == std::vector<std::string>{warnings["W0803"]});
  CHECK(findings["no_path_to_end"].empty());
}
