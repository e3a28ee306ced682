// The discrete pass on automata whose answers are known by hand.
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
  CHECK(format_path(p, reach.path[1]) == "A -[Done]-> B");
  CHECK(format_path(p, reach.end_path) == "A -[Extra]-> End");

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
