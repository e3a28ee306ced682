// End-to-end: the mmca binary's check, compile and graph commands, their formats and exit codes.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/ir/ir_json.hpp"
#include "test_util.hpp"

using namespace mmca;
namespace fs = std::filesystem;
using test::run_mmca;

namespace {
const std::string kDoor = "examples/door_opening/door.mmca";
const std::string kGolden = "tests/compiler/golden/";
}  // namespace

TEST_CASE("mmca check: the door sample is clean (exit 0)", "[e2e]") {
  auto r = run_mmca("check " + kDoor);
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());
  CHECK(r.out.find("ok: 3 nodes") != std::string::npos);
  CHECK(run_mmca("check examples/door_opening/door_verified.mmca").exit_code == 0);
}

TEST_CASE("mmca check: errors give located, named diagnostics and exit 1", "[e2e]") {
  auto r = run_mmca("check " + kGolden + "node_errors.mmca");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find(kGolden + "node_errors.mmca:7:30: error: unknown target node 'Grsp'; did you "
                             "mean 'Grasp'? [E0409]\n"
                             "  TRANSITION[End_Position] = Grsp;\n"
                             "                             ^~~~\n") != std::string::npos);
  CHECK(r.err.find("note: first defined here") != std::string::npos);
  CHECK(r.err.find("errors generated.") != std::string::npos);
}

TEST_CASE("mmca check: usage and I/O errors exit 2", "[e2e]") {
  auto missing = run_mmca("check no/such/spec.mmca");
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("cannot open 'no/such/spec.mmca': no such file") != std::string::npos);
  CHECK(run_mmca("check").exit_code == 2);
  CHECK(run_mmca("check --format xml " + kDoor).exit_code == 2);
  CHECK(run_mmca("check examples").exit_code == 2);  // a directory
  CHECK(run_mmca("help check").exit_code == 0);
}

TEST_CASE("mmca check --werror: warnings make the exit code 1", "[e2e]") {
  const std::string spec = kGolden + "structure_warnings.mmca";
  auto plain = run_mmca("check " + spec);
  CHECK(plain.exit_code == 0);
  CHECK(plain.err.find("warning:") != std::string::npos);
  auto strict = run_mmca("check --werror " + spec);
  CHECK(strict.exit_code == 1);
  CHECK(strict.err.find("error: node 'Orphan' is not reachable") != std::string::npos);
}

TEST_CASE("mmca check --format json: documented keys", "[e2e]") {
  auto r = run_mmca("check --format json " + kGolden + "node_errors.mmca");
  CHECK(r.exit_code == 1);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["command"] == "check");
  CHECK(j["ok"] == false);
  CHECK(j["errors"].get<int>() == 10);
  CHECK(j["warnings"] == 0);
  REQUIRE(j["diagnostics"].size() == 10);
  for (const auto& d : j["diagnostics"]) {
    for (const char* key : {"severity", "code", "message", "file", "line", "column", "end_line",
                            "end_column", "notes"})
      CHECK(d.contains(key));
    CHECK(d["notes"].is_array());
  }
  const auto& first = j["diagnostics"][0];
  CHECK(first["code"] == "E0409");
  CHECK(first["line"] == 7);
  CHECK(first["column"] == 30);
  CHECK(first["end_column"] == 33);
  auto clean = nlohmann::json::parse(run_mmca("check --format json " + kDoor).out);
  CHECK(clean["ok"] == true);
  CHECK(clean["nodes"] == 3);
  CHECK(clean["diagnostics"].empty());
}

TEST_CASE("mmca check --format sarif: a SARIF 2.1.0 log", "[e2e]") {
  auto r = run_mmca("check --format sarif " + kGolden + "parameter_errors.mmca");
  CHECK(r.exit_code == 1);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["version"] == "2.1.0");
  CHECK(j.contains("$schema"));
  const auto& run = j["runs"][0];
  CHECK(run["tool"]["driver"]["name"] == "mmca");
  CHECK(run["tool"]["driver"]["version"].is_string());
  CHECK(run["tool"]["driver"]["rules"].is_array());
  REQUIRE(run["results"].size() == 8);
  for (const auto& res : run["results"]) {
    CHECK(res["ruleId"].get<std::string>().size() == 5);
    CHECK(res["level"] == "error");
    CHECK(res["message"]["text"].is_string());
    const auto& loc = res["locations"][0]["physicalLocation"];
    CHECK(loc["artifactLocation"]["uri"] == kGolden + "parameter_errors.mmca");
    for (const char* k : {"startLine", "startColumn", "endLine", "endColumn"})
      CHECK(loc["region"][k].get<int>() >= 1);
  }
}

TEST_CASE("mmca compile -o writes an IR that reads back equal to the in-process program", "[e2e]") {
  const fs::path dir = test::scratch("compile");
  const fs::path out = dir / "door.ir.json";
  auto r = run_mmca("compile examples/door_opening/door_verified.mmca -o '" + out.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const ir::Program back = ir::read_ir_file(out.string());
  compiler::Options o;
  o.use_mmca_path = false;
  // Same spec, compiled from the same working directory as the binary ran in.
  const fs::path cwd = fs::current_path();
  fs::current_path(test::source_dir());
  auto in_process = compiler::compile_file("examples/door_opening/door_verified.mmca", o);
  fs::current_path(cwd);
  REQUIRE(in_process.program);
  CHECK(back == *in_process.program);
  CHECK_THAT(back.nodes.at(2).params.at(1).number,
             Catch::Matchers::WithinRel(std::acos(-1.0) / 2, 1e-12));
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename() == "door.ir.json");  // no temporary left behind
}

TEST_CASE("mmca compile: errors write nothing (exit 1), unwritable output exits 2", "[e2e]") {
  const fs::path dir = test::scratch("compile_err");
  const fs::path out = dir / "bad.ir.json";
  auto r = run_mmca("compile " + kGolden + "model_errors.mmca -o '" + out.string() + "'");
  CHECK(r.exit_code == 1);
  CHECK_FALSE(fs::exists(out));
  auto w = run_mmca("compile " + kDoor + " -o /nonexistent/dir/door.ir.json");
  CHECK(w.exit_code == 2);
  CHECK(w.err.find("mmca compile: error:") != std::string::npos);
  auto j =
      run_mmca("compile --format json " + kDoor + " -o '" + (dir / "d.ir.json").string() + "'");
  CHECK(j.exit_code == 0);
  CHECK(nlohmann::json::parse(j.out)["output"] == (dir / "d.ir.json").string());
}

TEST_CASE("mmca graph: an unmapped fault event is an edge to the fault stop", "[e2e]") {
  // The oracle is the spec text: door.mmca maps neither of the library's fault events
  // (Visual_Servo's Out_Of_Reach, Follow_Arc's Stalled); door_verified.mmca maps both, so it has no
  // fault stop.
  auto d = run_mmca("graph " + kDoor);
  INFO(d.err);
  REQUIRE(d.exit_code == 0);
  CHECK(d.out.find("Fault [shape=octagon, label=\"fault\\nstop\"") != std::string::npos);
  CHECK(d.out.find("n0 -> Fault [label=\"Out_Of_Reach\", style=dashed") != std::string::npos);
  CHECK(d.out.find("n2 -> Fault [label=\"Stalled\", style=dashed") != std::string::npos);
  CHECK(d.out.find("n1 -> Fault") == std::string::npos);  // Grasp_Object has no fault event
  CHECK(d.out.find("End [shape=doublecircle") != std::string::npos);
  auto j = run_mmca("graph --format json " + kDoor);
  REQUIRE(j.exit_code == 0);
  const auto doc = nlohmann::json::parse(j.out);
  REQUIRE(doc["fault_stops"].size() == 2);
  CHECK(doc["fault_stops"][0]["node"] == "Approach");
  CHECK(doc["fault_stops"][0]["event"] == "Out_Of_Reach");
  CHECK(doc["fault_stops"][1]["message"] ==
        "node 'Pull' (type Follow_Arc): fault event 'Stalled' has no TRANSITION: safe stop");
  CHECK(doc["dot"].get<std::string>().find("-> Fault") != std::string::npos);

  const fs::path dir = test::scratch("graph_fault");
  auto s = run_mmca("graph " + kDoor + " -o '" + (dir / "door.svg").string() + "'");
  REQUIRE(s.exit_code == 0);
  const std::string svg = test::read_file(dir / "door.svg");
  CHECK(svg.find("Out_Of_Reach") != std::string::npos);
  CHECK(svg.find("#c0392b") != std::string::npos);

  auto v = run_mmca("graph --format json examples/door_opening/door_verified.mmca");
  REQUIRE(v.exit_code == 0);
  const auto vdoc = nlohmann::json::parse(v.out);
  CHECK(vdoc["fault_stops"].empty());
  CHECK(vdoc["dot"].get<std::string>().find("Fault") == std::string::npos);
}

TEST_CASE("mmca graph: Figure 5 as DOT and SVG", "[e2e]") {
  const fs::path dir = test::scratch("graph");
  auto d = run_mmca("graph " + kDoor + " -o '" + (dir / "door.dot").string() + "'");
  INFO(d.err);
  REQUIRE(d.exit_code == 0);
  const std::string dot = test::read_file(dir / "door.dot");
  CHECK(dot.find("digraph") == 0);
  CHECK(dot.find("<b>Approach</b><br/><i>Visual_Servo</i><br/>Object = Door_Handle") !=
        std::string::npos);
  CHECK(dot.find("<b>Pull</b><br/><i>Follow_Arc</i><br/>Radius = 0.8<br/>Angle = 90") !=
        std::string::npos);
  CHECK(dot.find("End [shape=doublecircle") != std::string::npos);
  CHECK(dot.find("n0 -> n1 [label=\"End_Position\"]") != std::string::npos);
  CHECK(dot.find("n1 -> n0 [label=\"Lost_Grip\"]") != std::string::npos);
  CHECK(dot.find("n2 -> End [label=\"Ready\"]") != std::string::npos);
  CHECK(dot.find("__start -> n0") != std::string::npos);

  auto s = run_mmca("graph " + kDoor + " -o '" + (dir / "door.svg").string() + "'");
  REQUIRE(s.exit_code == 0);
  const std::string svg = test::read_file(dir / "door.svg");
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(svg.find("Approach") != std::string::npos);
  CHECK(svg.find("End_Position") != std::string::npos);
  CHECK(svg.find("</svg>") != std::string::npos);

  CHECK(run_mmca("graph " + kDoor + " -o '" + (dir / "door.png").string() + "'").exit_code == 2);
  CHECK(run_mmca("graph " + kGolden + "node_errors.mmca -o '" + (dir / "x.dot").string() + "'")
            .exit_code == 1);
  CHECK_FALSE(fs::exists(dir / "x.dot"));
}
