// The discrete pass on automata whose answers are known by hand.
#include <algorithm>
#include <random>

#include "specs.hpp"

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

const char* const kHeader = kSimInterface;

// A reaches B and End; B loops on itself (no path to End) and never maps Extra; C is unreachable.
// Extra is declared first: where both guards hold (t >= 2) it is taken, so neither shadows the
// other (with Done first, Extra could never be taken: see the test below).
const char* kGraph = R"(
INITNODE = A;
PRIMITIVE Step
  VAR t : s;
  ENTRY t = 0 s;
  FLOW t' = 1;
  EVENT Extra WHEN t >= 2 s;
  EVENT Done WHEN t >= 1 s;
END
BEGIN
  NAME = A;  TYPE = Step;
  TRANSITION[Done] = B;
  TRANSITION[Extra] = End;
END
BEGIN
  NAME = B;  TYPE = Step;
  TRANSITION[Done] = B;
END
BEGIN
  NAME = C;  TYPE = Step;
  TRANSITION[Done] = End;
  TRANSITION[Extra] = End;
END
VERIFY
  REACH C WITHIN 5 s;
  REACH End WITHIN 5 s;
END
)";

std::vector<std::string> nodes_of(const std::vector<Finding>& fs) {
  std::vector<std::string> n;
  n.reserve(fs.size());
  for (const Finding& f : fs) n.push_back(f.node);
  std::sort(n.begin(), n.end());
  return n;
}

}  // namespace

TEST_CASE("reachability, paths to End and unmapped events", "[discrete]") {
  const ir::Program p = compile(std::string(kHeader) + kGraph);
  const VerifyReport r = analyze(p);
  INFO(dump(r));
  CHECK(nodes_of(of_kind(r, FindingKind::Unreachable)) == std::vector<std::string>{"C"});
  CHECK(nodes_of(of_kind(r, FindingKind::NoPathToEnd)) == std::vector<std::string>{"B"});
  const auto unmapped = of_kind(r, FindingKind::UnmappedEvent);
  REQUIRE(unmapped.size() == 1);
  CHECK(unmapped[0].node == "B");
  CHECK(unmapped[0].events == std::vector<std::string>{"Extra"});
  // B's self-loop resets t to 0 and needs t >= 1: time must pass, so no Zeno candidate
  CHECK(of_kind(r, FindingKind::Zeno).empty());

  const Reachability reach = compute_reachability(p);
  CHECK(reach.reachable == std::vector<bool>{true, true, false});
  CHECK(reach.reaches_end == std::vector<bool>{true, false, true});
  CHECK(format_path(p, reach.path_to(1)) == "A -[Done]-> B");
  CHECK(reach.path_to(0).empty());  // INITNODE
  CHECK(reach.path_to(2).empty());  // unreachable
  CHECK(format_path(p, reach.end_path) == "A -[Extra]-> End");

  // The details: per node the last step of a shortest path and its length (not the whole path:
  // that is O(n^2) on a chain), null where there is none.
  const PassOutcome* discrete = pass_named(r, "discrete");
  REQUIRE(discrete);
  const nlohmann::json& nodes = discrete->result.details["nodes"];
  CHECK(nodes[0]["parent"].is_null());
  CHECK(nodes[0]["depth"] == 0);
  CHECK(nodes[1]["parent"] == nlohmann::json({{"from", "A"}, {"event", "Done"}, {"to", "B"}}));
  CHECK(nodes[1]["depth"] == 1);
  CHECK(nodes[2]["parent"].is_null());
  CHECK(nodes[2]["depth"].is_null());
  CHECK(discrete->result.details["end_path"].size() == 1);

  // REACH C fails (no path). REACH End is a bounded-time question the graph cannot decide; the
  // reach pass refutes it: every run takes Done at t = 1 s (Extra needs t >= 2 s) into B,
  // which loops forever — its counterexample run is in B at the deadline.
  REQUIRE(r.properties.size() == 2);
  CHECK(r.properties[0].status == PropertyStatus::Failed);
  CHECK(r.properties[0].decided_by == "discrete");
  CHECK(r.properties[1].status == PropertyStatus::Failed);
  CHECK(r.properties[1].decided_by == "reach");
  CHECK(r.properties[1].node == "B");
}

TEST_CASE("a two-node zero-time loop is a Zeno candidate, a timed loop is not", "[discrete]") {
  const std::string loop = R"(
INITNODE = A;
PRIMITIVE Flip
  VAR x : m IN [0, 1];
  EVENT Go WHEN x >= 0 m;
END
BEGIN  NAME = A;  TYPE = Flip;  TRANSITION[Go] = B;  END
BEGIN  NAME = B;  TYPE = Flip;  TRANSITION[Go] = A;  END
)";
  const ir::Program p = compile(std::string(kHeader) + loop);
  const VerifyReport r = analyze(p);
  INFO(dump(r));
  const auto zeno = of_kind(r, FindingKind::Zeno);
  REQUIRE(zeno.size() == 1);
  CHECK(zeno[0].cycle == std::vector<std::string>{"A", "B", "A"});
  CHECK(zeno[0].events == std::vector<std::string>{"Go", "Go"});
  CHECK(zeno[0].message.find("A -[Go]-> B -[Go]-> A") != std::string::npos);
  // the witness enables the first guard (checked by evaluation)
  const std::vector<double> x = state_of(p, zeno[0]);
  CHECK(holds(*event(p, "A", "Go").guard, x));

  // Near case 1: the same loop, but each node needs 0.1 s before its event.
  const std::string timed = R"(
INITNODE = A;
PRIMITIVE Wait
  VAR c : s;
  ENTRY c = 0 s;
  FLOW c' = 1;
  EVENT Go WHEN c >= 0.1 s;
END
BEGIN  NAME = A;  TYPE = Wait;  TRANSITION[Go] = B;  END
BEGIN  NAME = B;  TYPE = Wait;  TRANSITION[Go] = A;  END
)";
  const VerifyReport t = analyze(compile(std::string(kHeader) + timed));
  INFO(dump(t));
  CHECK(of_kind(t, FindingKind::Zeno).empty());
  CHECK(of_kind(t, FindingKind::Unknown).empty());

  // Near case 2: an entry reset that disables the next guard (x := 0, guard x >= 0.5).
  const std::string reset = R"(
INITNODE = A;
PRIMITIVE Flip
  VAR x : m IN [0, 1];
  ENTRY x = 0 m;
  FLOW x' = 1 m/s;
  EVENT Go WHEN x >= 0.5 m;
END
BEGIN  NAME = A;  TYPE = Flip;  TRANSITION[Go] = B;  END
BEGIN  NAME = B;  TYPE = Flip;  TRANSITION[Go] = A;  END
)";
  const VerifyReport n = analyze(compile(std::string(kHeader) + reset));
  INFO(dump(n));
  CHECK(of_kind(n, FindingKind::Zeno).empty());
}

TEST_CASE("a sensor-driven event closes a zero-time loop (the door sample)", "[discrete]") {
  const std::string door = std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door.mmca";
  compiler::CompileResult c = compiler::compile_file(door);
  REQUIRE(c.program);
  const VerifyReport r = analyze(*c.program);
  INFO(dump(r));
  const auto zeno = of_kind(r, FindingKind::Zeno);
  REQUIRE(zeno.size() == 1);
  CHECK(zeno[0].cycle == std::vector<std::string>{"Approach", "Grasp", "Approach"});
  CHECK(zeno[0].events == std::vector<std::string>{"End_Position", "Lost_Grip"});
  const std::vector<double> x = state_of(*c.program, zeno[0]);
  CHECK(holds(*event(*c.program, "Approach", "End_Position").guard, x));
  CHECK(of_kind(r, FindingKind::Unreachable).empty());
  CHECK(of_kind(r, FindingKind::NoPathToEnd).empty());
  CHECK(of_kind(r, FindingKind::UnmappedEvent).empty());
}

TEST_CASE("an event that priority never lets fire makes a REACH fail", "[discrete][priority]") {
  // Done (t >= 1) declared before Extra (t >= 2): whenever Extra's guard holds Done's does, and
  // the runtime takes the first enabled event, so A never takes Extra: End is never reached.
  std::string spec = std::string(kHeader) + kGraph;
  const std::string extra = "  EVENT Extra WHEN t >= 2 s;\n";
  const std::size_t at = spec.find(extra);
  REQUIRE(at != std::string::npos);
  spec.erase(at, extra.size());
  spec.insert(spec.find("END", spec.find("  EVENT Done")), extra);
  const ir::Program p = compile(spec);
  const VerifyReport r = analyze(p);
  INFO(dump(r));
  std::vector<std::string> shadowed;
  for (const Finding& f : of_kind(r, FindingKind::Shadowed)) shadowed.push_back(f.node);
  std::sort(shadowed.begin(), shadowed.end());
  CHECK(shadowed == std::vector<std::string>{"A", "B"});  // C is never entered
  REQUIRE(r.properties.size() == 2);
  CHECK(r.properties[1].status == PropertyStatus::Failed);  // REACH End
  CHECK(r.properties[1].decided_by == "guards");
}

namespace {

// n nodes and End (index n in the distance table); each node gets 0..3 transitions to random
// targets (End among them), some usable only per a filter.
ir::Program random_graph(std::mt19937& rng, int n) {
  ir::Program p;
  std::uniform_int_distribution<int> fanout(0, 3), target(-1, n - 1);
  for (int k = 0; k < n; ++k) {
    ir::Node node;
    node.name = "N" + std::to_string(k);
    const int f = fanout(rng);
    for (int t = 0; t < f; ++t) node.transitions.push_back({t, target(rng), {}});
    p.nodes.push_back(std::move(node));
  }
  p.initial_node = 0;
  return p;
}

}  // namespace

TEST_CASE("the structure's searches agree with Floyd-Warshall distances on random graphs",
          "[discrete]") {
  // The oracle: all-pairs shortest distances (Floyd-Warshall) over the usable transitions,
  // End as node n. reachable = finite distance from INITNODE, reaches_end = finite distance to
  // End, path_to(k) has exactly that many steps and each is a usable transition in sequence.
  std::mt19937 rng(20261217);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 23;
    const ir::Program p = random_graph(rng, n);
    const auto usable = [](int m, int t) { return (m + t) % 5 != 0; };
    const int inf = 1 << 20;
    std::vector<std::vector<int>> d(n + 1, std::vector<int>(n + 1, inf));
    for (int k = 0; k <= n; ++k) d[k][k] = 0;
    for (int m = 0; m < n; ++m)
      for (std::size_t t = 0; t < p.nodes[m].transitions.size(); ++t) {
        if (!usable(m, static_cast<int>(t))) continue;
        const int to = p.nodes[m].transitions[t].target;
        d[m][to == ir::kEndNode ? n : to] = std::min(d[m][to == ir::kEndNode ? n : to], 1);
      }
    for (int k = 0; k <= n; ++k)
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) d[i][j] = std::min(d[i][j], d[i][k] + d[k][j]);
    const ir::Structure s = ir::compute_structure(p, usable);
    INFO("trial " << trial << " with " << n << " nodes");
    for (int k = 0; k < n; ++k) {
      CHECK(s.reachable[k] == (d[0][k] < inf));
      CHECK(s.reaches_end[k] == (d[k][n] < inf));
      const std::vector<ir::Step> path = s.path_to(k);
      CHECK(static_cast<int>(path.size()) == (d[0][k] < inf ? d[0][k] : 0));
      int at = 0;
      for (const ir::Step& st : path) {
        CHECK(st.from == at);
        CHECK(usable(st.from, st.event));  // the generator's event index is its transition's
        CHECK(p.nodes[st.from].transitions[st.event].target == st.to);
        at = st.to;
      }
      if (!path.empty()) CHECK(at == k);
    }
    CHECK(s.end_reachable == (d[0][n] < inf));
    CHECK(static_cast<int>(s.end_path.size()) == (d[0][n] < inf ? d[0][n] : 0));
  }
}

TEST_CASE("a chain of 20000 nodes: every node reaches End and its path has all the steps",
          "[discrete]") {
  // Node k -> k+1 (the last -> End) and k -> k-1: the backward search must climb the whole
  // chain, the forward one must keep one parent per node (whole paths would be 2e8 steps).
  const int n = 20000;
  ir::Program p;
  for (int k = 0; k < n; ++k) {
    ir::Node node;
    node.name = "N" + std::to_string(k);
    node.transitions.push_back({0, k + 1 < n ? k + 1 : ir::kEndNode, {}});
    if (k > 0) node.transitions.push_back({1, k - 1, {}});
    p.nodes.push_back(std::move(node));
  }
  p.initial_node = 0;
  const ir::Structure s = ir::compute_structure(p);
  CHECK(std::count(s.reachable.begin(), s.reachable.end(), true) == n);
  CHECK(std::count(s.reaches_end.begin(), s.reaches_end.end(), true) == n);
  const std::vector<ir::Step> last = s.path_to(n - 1);
  REQUIRE(last.size() == static_cast<std::size_t>(n - 1));
  CHECK(last.front().from == 0);
  CHECK(last.back().to == n - 1);
  CHECK(s.end_path.size() == static_cast<std::size_t>(n));
  CHECK(s.end_path.back().to == ir::kEndNode);
}

TEST_CASE("the summary prints a path of up to 8 steps and the length and last step of a longer one",
          "[discrete]") {
  // Chain N0 -> N1 -> ... -> N11 -> End: N8 is 8 steps from N0 (printed whole), N9 is 9.
  std::string spec =
      std::string(kHeader) + "INITNODE = N0;\nPRIMITIVE Go\n  EVENT Next WHEN TRUE;\nEND\n";
  for (int k = 0; k < 12; ++k)
    spec += "BEGIN\n  NAME = N" + std::to_string(k) + "; TYPE = Go;\n  TRANSITION[Next] = " +
            (k < 11 ? "N" + std::to_string(k + 1) : std::string("End")) + ";\nEND\n";
  const VerifyReport r = analyze(compile(spec));
  const PassOutcome* discrete = pass_named(r, "discrete");
  REQUIRE(discrete);
  const auto& lines = discrete->result.summary;
  const auto has = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) != lines.end();
  };
  INFO(dump(r));
  std::string eight = "  N8: by N0";
  for (int k = 1; k <= 8; ++k) eight += " -[Next]-> N" + std::to_string(k);
  CHECK(has(eight));
  CHECK(has("  N9: by 9 steps from INITNODE, the last N8 -[Next]-> N9"));
  CHECK(has("  End: by 12 steps from INITNODE, the last N11 -[Next]-> End"));
  CHECK(discrete->result.details["nodes"][9]["depth"] == 9);
  CHECK(discrete->result.details["end_path"].size() == 12);
}
