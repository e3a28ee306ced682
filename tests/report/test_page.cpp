// The report page from hand-made inputs: every section's "not computed" note, findings with
// their source excerpt and witness, verdict badges, reach boxes at the given bounds, the Gantt
// bar of a run, the trace reader, escaping, and no external request anywhere.
#include <catch2/catch.hpp>

#include <regex>

#include "mmca/report/page.hpp"
#include "xml.hpp"

namespace {

using mmca::report::PageInput;
using nlohmann::json;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

// The inline <svg class="zoomable mmca-plot" ...> figures of a page, parsed.
std::vector<std::unique_ptr<xmltest::Element>> plots(const std::string& html) {
  std::vector<std::unique_ptr<xmltest::Element>> out;
  for (auto at = html.find("<svg xmlns"); at != std::string::npos;
       at = html.find("<svg xmlns", at + 1)) {
    const auto end = html.find("</svg>\n</div>", at);
    const std::string tag = html.substr(at, html.find('>', at) - at);
    if (tag.find("mmca-plot") == std::string::npos) continue;
    out.push_back(xmltest::parse(html.substr(at, end + 6 - at)));
  }
  return out;
}

// No attribute or style of the page can make the browser fetch anything.
void check_self_contained(const std::string& html) {
  CHECK(html.find(" src=") == std::string::npos);
  CHECK(html.find("<link") == std::string::npos);
  CHECK(html.find("href=\"http") == std::string::npos);
  CHECK(html.find("url(") == std::string::npos);
  CHECK(html.find("@import") == std::string::npos);
}

PageInput door_input() {
  PageInput in;
  in.title = "door<script>.mmca";
  in.spec = "door.mmca";
  in.files = {{"door.mmca", "INTERFACE = X;\nINITNODE = A;\nBEGIN\n  NAME = A;\nEND\n"}};
  in.nodes = {"Approach", "Grasp", "Pull"};
  in.generator = "mmca test";
  return in;
}

}  // namespace

TEST_CASE("a page with nothing computed says - per section - how to get it", "[report]") {
  PageInput in = door_input();
  in.graph_error = "the spec does not compile (see the findings).";
  const std::string html = mmca::report::render_page(in);
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  // graph, findings, properties, reach, sweep, time line
  CHECK(count(html, "class=\"missing\"") == 6);
  CHECK(html.find("mmca verify door.mmca --format json &gt; verify.json") != std::string::npos);
  CHECK(html.find("mmca reach door.mmca --format json &gt; reach.json") != std::string::npos);
  CHECK(html.find("mmca sweep door.mmca --format json &gt; sweep.json") != std::string::npos);
  CHECK(html.find("mmca run door.mmca --format json --trace trace.csv &gt; run.json") !=
        std::string::npos);
  CHECK(html.find("door&lt;script&gt;.mmca") != std::string::npos);
  CHECK(html.find("door<script>") == std::string::npos);
  // The source listing: one anchor per line.
  for (int n = 1; n <= 5; ++n)
    CHECK(html.find("id=\"src-0-" + std::to_string(n) + "\"") != std::string::npos);
  check_self_contained(html);
}

TEST_CASE("findings show their excerpt and witness - properties their verdicts", "[report]") {
  PageInput in = door_input();
  in.verify = json::parse(R"J({"command": "verify", "gate": "passed", "errors": 0, "warnings": 1,
    "findings": [{"kind": "zeno", "severity": "warning", "message": "zero-time cycle",
                  "file": "door.mmca", "line": 3, "end_line": 4,
                  "witness": {"ex": 0.0025, "g": 0.5},
                  "notes": [{"message": "A -[e]-> B", "file": "door.mmca", "line": 4}]}],
    "properties": [{"property": "SAFE", "index": 0, "text": "SAFE \"grip\": NOT (Pull AND g < 1)",
                    "status": "passed", "reason": "holds in every state"
},
                   {"property": "REACH", "index": 0, "text": "REACH End WITHIN 30 s",
                    "status": "not_checked", "reason": "bounded time"}]
})J");
  in.reach = json::parse(R"J({"command": "reach", "properties": [
      {"kind": "REACH", "index": 0, "label": "", "verdict": "reached", "reason": "", "time": 6.3}],
    "stats": {"segments": 12, "jumps": 3, "seconds": 0.1, "complete": true},
    "nodes": {"Approach": {"segments": 5, "bounds": {"ex": [-0.3, 0.3], "ey": [-0.2, 0.1], "t": [0, 2]}},
              "Grasp": {"segments": 7, "bounds": {"ex": [0.0, 0.01], "ey": [0.0, 0.02], "t": [2, 3]}}}})J");
  const std::string html = mmca::report::render_page(in);
  // The excerpt: lines 3..4 of the file with their numbers, linked to the listing.
  CHECK(html.find("<a href=\"#src-0-3\">door.mmca:3</a>\n<span class=\"ln\">3</span>BEGIN\n"
                  "<span class=\"ln\">4</span>  NAME = A;\n") != std::string::npos);
  CHECK(html.find("<td>ex</td><td>0.0025</td>") != std::string::npos);
  CHECK(html.find("note: A -[e]-&gt; B") != std::string::npos);
  CHECK(html.find(R"(class="line flagged" id="src-0-3")") != std::string::npos);
  CHECK(html.find("<span class=\"verdict passed\">passed</span> holds in every state") !=
        std::string::npos);
  CHECK(html.find("<span class=\"verdict reached\">reached</span>  (t = 6.3 s)") !=
        std::string::npos);
  // The reach boxes: one per node, at the bounds given, read back through the ticks.
  const auto figs = plots(html);
  REQUIRE(figs.size() == 1);
  const auto polys = figs[0]->by_class("polygon");
  REQUIRE(polys.size() == 2);
  CHECK(polys[0]->attr("data-name") == "Approach");
  CHECK(polys[1]->by_name("title").at(0)->text.find("ey in [0.000000, 0.020000]") !=
        std::string::npos);
  check_self_contained(html);
}

TEST_CASE("a run's transitions become the Gantt bar - a trace its state plots", "[report]") {
  PageInput in = door_input();
  in.run = json::parse(R"J({"command": "run", "mode": "simulated", "cycles": 629, "rate_hz": 100,
    "stop_reason": "all_ended", "end_time_s": 6.28, "final_node": "End", "transitions": [
      {"t": 2.13, "from": "Approach", "event": "End_Position", "to": "Grasp", "kind": "transition"},
      {"t": 2.5, "from": "Grasp", "event": "Noise", "to": "", "kind": "ignored"},
      {"t": 3.13, "from": "Grasp", "event": "Got_Grip", "to": "Pull", "kind": "transition"},
      {"t": 6.28, "from": "Pull", "event": "Ready", "to": "End", "kind": "end"}]})J");
  in.trace = mmca::report::parse_trace_csv(
      "t,node,q1,q2,q3,q4,q5,q6,base_x,base_y,base_th,dev_x_mm,dev_y_mm,dev_z_mm\n"
      "0,Approach,0,1,2,3,4,5,0,0,0,0,0,0\n"
      "1,Approach,0.5,1,2,3,4,5,0,0,0,1,0,0\n"
      "2.2,Grasp,1,1,2,3,4,5,0,0,0,2,0,0\n");
  const std::string html = mmca::report::render_page(in);
  const auto figs = plots(html);
  REQUIRE(figs.size() == 4);  // Gantt, joints, base, deviation
  const auto bars = figs[0]->by_class("polygon");
  REQUIRE(bars.size() == 3);
  CHECK(bars[0]->by_name("title").at(0)->text == "Approach: 0 s to 2.13 s");
  CHECK(bars[1]->by_name("title").at(0)->text == "Grasp: 2.13 s to 3.13 s");
  CHECK(bars[2]->by_name("title").at(0)->text == "Pull: 3.13 s to 6.28 s");
  CHECK(figs[1]->by_class("series").size() == 6);
  CHECK(figs[1]->by_class("series")[0]->attr("data-name") == "q1");
  CHECK(figs[3]->by_class("title").at(0)->all_text() == "End-effector deviation from its start");
}

TEST_CASE("the trace reader: columns - nodes - numbers - malformed rows by line", "[report]") {
  const auto t = mmca::report::parse_trace_csv("t,node,x\r\n0,A,1.5\r\n0.5,B,nan\r\n");
  CHECK(t.columns == std::vector<std::string>{"t", "x"});
  CHECK(t.node == std::vector<std::string>{"A", "B"});
  CHECK(t.values[0][1] == 1.5);
  CHECK(std::isnan(t.values[1][1]));
  CHECK(t.column("x") == 1);
  CHECK(t.column("y") == -1);
  CHECK_THROWS_WITH(mmca::report::parse_trace_csv("t,node,x\n0,A,1\n1,B\n"),
                    Catch::Contains("line 3: 2 fields, the header has 3"));
  CHECK_THROWS_WITH(mmca::report::parse_trace_csv("t,x\n0,abc\n"),
                    Catch::Contains("line 2: 'abc' is not a number"));
  CHECK_THROWS_WITH(mmca::report::parse_trace_csv("a,b\n"), Catch::Contains("no column 't'"));
  CHECK_THROWS_WITH(mmca::report::parse_trace_csv(""), Catch::Contains("empty trace"));
}

TEST_CASE("a sweep map is drawn cell by cell with its categories", "[report]") {
  PageInput in = door_input();
  // The schema of `mmca sweep --format json` (docs/simulation.md), cut to what the map reads.
  in.sweep = json::parse(R"J({"command": "sweep", "sampling": "grid",
      "axes": [{"name": "Pull.Speed", "kind": "parameter", "lo": 0.2, "hi": 1.0, "steps": 3}],
      "runs": [{"index": 0, "point": {"Pull.Speed": 0.2}, "class": "converged"},
               {"index": 1, "point": {"Pull.Speed": 0.6}, "class": "converged"},
               {"index": 2, "point": {"Pull.Speed": 1.0}, "class": "diverged"}]})J");
  std::string html = mmca::report::render_page(in);
  auto figs = plots(html);
  REQUIRE(figs.size() == 1);
  const auto cells = figs[0]->by_class("heat-cell");
  REQUIRE(cells.size() == 3);
  CHECK(cells[2]->by_name("title").at(0)->text == "1, 0: diverged");
  CHECK(cells[0]->by_name("title").at(0)->text == "0.2, 0: converged");
  CHECK(figs[0]->by_class("x-title").at(0)->all_text() == "Pull.Speed");
  // Not a grid (a repeated point, as sampled sweeps may give): dots, one series per class.
  in.sweep->at("runs")[1]["point"]["Pull.Speed"] = 0.2;
  html = mmca::report::render_page(in);
  figs = plots(html);
  REQUIRE(figs.size() == 1);
  CHECK(figs[0]->by_class("heat-cell").empty());
  CHECK(figs[0]->by_class("series").size() == 2);
  // A robot sweep: levels as named ticks, the worst peak per cell.
  in.sweep = json::parse(R"J({"command": "sweep", "kind": "robot",
      "axes": [{"name": "run.estimator", "kind": "levels", "levels": ["none", "kalman"]},
               {"name": "run.speed", "kind": "run", "values": [0.1, 0.2]}],
      "runs": [{"point": {"run.estimator": "none", "run.speed": 0.1}, "peak_deviation_mm": 4},
               {"point": {"run.estimator": "none", "run.speed": 0.2}, "peak_deviation_mm": 9},
               {"point": {"run.estimator": "kalman", "run.speed": 0.1}, "peak_deviation_mm": 1},
               {"point": {"run.estimator": "kalman", "run.speed": 0.2}, "peak_deviation_mm": 2}]})J");
  html = mmca::report::render_page(in);
  figs = plots(html);
  REQUIRE(figs.size() == 1);
  const auto robot = figs[0]->by_class("heat-cell");
  REQUIRE(robot.size() == 4);
  CHECK(robot[1]->attr("data-value") == "1");  // (kalman, 0.1): row 0, column 1
  CHECK(robot[3]->attr("data-value") == "2");
  CHECK(figs[0]->by_class("x-tick").at(1)->all_text() == "kalman");
}
