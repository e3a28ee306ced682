// Fault events in the analyses (language.md 5.6): an unmapped FAULT EVENT is a terminal that is
// not End. The discrete pass lists it as a fault stop (no unmapped_event finding), the guard
// pass counts it as a way out of the node (no blocking), reach decides SAFE over the states
// before it and does not prove REACH End while it may be taken. The expectations are worked out
// by hand from x' = 1, x(0) = 0 at 100 Hz.
#include "specs.hpp"

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

const std::string kHeader = std::string(kSimInterface) + "INITNODE = Wait;\n";

const PropertyOutcome& property(const VerifyReport& r, PropertyKind kind) {
  for (const PropertyOutcome& p : r.properties)
    if (p.kind == kind) return p;
  FAIL("no such property");
  return r.properties.front();
}

// One node waiting on a clock x: Done (mapped to End) at x >= done_at, the unmapped fault event
// Give_Up at x >= give_up_at, declared after it; `safe` is an extra VERIFY line (or empty).
std::string wait_or_give_up(const std::string& done_at, const std::string& give_up_at,
                            const std::string& safe) {
  return std::string(kHeader) + "PRIMITIVE Wait_Or_Give_Up\n  VAR x : s;\n  ENTRY x = 0;\n" +
         "  FLOW x' = 1;\n  EVENT Done WHEN x >= " + done_at + ";\n" +
         "  FAULT EVENT Give_Up WHEN x >= " + give_up_at + ";\nEND\n" +
         "BEGIN  NAME = Wait;  TYPE = Wait_Or_Give_Up;  TRANSITION[Done] = End;  END\n" +
         "VERIFY\n  INIT x = 0;\n  HORIZON = 5 s;\n  " + safe + "\n  REACH End WITHIN 5 s;\nEND\n";
}

}  // namespace

TEST_CASE("discrete: an unmapped fault event is a fault stop and no unmapped_event",
          "[discrete][fault_event]") {
  const ir::Program p = compile(std::string(kHeader) + R"(
PRIMITIVE Wait_Or_Give_Up
  VAR x : s;
  ENTRY x = 0;
  FLOW x' = 1;
  EVENT Done WHEN x >= 2 s;
  FAULT EVENT Give_Up WHEN x >= 1 s;
  EVENT Poke;
END
BEGIN  NAME = Wait;  TYPE = Wait_Or_Give_Up;  TRANSITION[Done] = End;  END
)");
  REQUIRE(p.types[0].fault_events == std::vector<std::string>{"Give_Up"});
  REQUIRE(p.nodes[0].events[1].fault);
  CHECK_FALSE(p.nodes[0].events[0].fault);
  const ir::Structure s = ir::compute_structure(p);
  REQUIRE(s.unmapped.size() == 1);
  CHECK(s.unmapped[0].event == 2);  // Poke
  REQUIRE(s.fault_stops.size() == 1);
  CHECK(s.fault_stops[0].event == 1);  // Give_Up
  CHECK(s.reaches_end == std::vector<bool>{true});

  const VerifyReport r = analyze(p);
  INFO(dump(r));
  const auto unmapped = of_kind(r, FindingKind::UnmappedEvent);
  REQUIRE(unmapped.size() == 1);
  CHECK(unmapped[0].events == std::vector<std::string>{"Poke"});
  const PassOutcome* discrete = pass_named(r, "discrete");
  REQUIRE(discrete);
  CHECK(discrete->result.details["nodes"][0]["fault_stops"] == nlohmann::json::array({"Give_Up"}));
  bool line = false;
  for (const std::string& l : discrete->result.summary)
    line = line || l == "  fault stop: node 'Wait' (type Wait_Or_Give_Up): fault event 'Give_Up' "
                        "has no TRANSITION: safe stop";
  CHECK(line);
}

TEST_CASE("discrete: a node left only by a fault stop has no path to End and says so",
          "[discrete][fault_event]") {
  const ir::Program p = compile(std::string(kHeader) + R"(
PRIMITIVE Hold
  VAR x : s;
  FLOW x' = 1;
  FAULT EVENT Give_Up WHEN x >= 1 s;
END
BEGIN  NAME = Wait;  TYPE = Hold;  END
)");
  const auto none = of_kind(analyze(p), FindingKind::UnmappedEvent);
  CHECK(none.empty());
  const auto no_end = of_kind(analyze(p), FindingKind::NoPathToEnd);
  REQUIRE(no_end.size() == 1);
  CHECK(no_end[0].message ==
        "End cannot be reached from node 'Wait': once it is there the automaton stops only on a "
        "fault ('Give_Up')");
}

TEST_CASE("guards: an unmapped fault event is a way out of the node, an ordinary one is not",
          "[guards][fault_event]") {
  // x' = 1 runs into INVARIANT x <= 1 s; the only guard at the boundary is Give_Up.
  auto spec = [](const char* keyword) {
    return std::string(kHeader) + R"(
PRIMITIVE Hold
  VAR x : s IN [0, 5];
  ENTRY x = 0;
  FLOW x' = 1;
  INVARIANT x <= 1 s;
  EVENT Done WHEN x >= 3 s;
  )" + keyword +
           R"( Give_Up WHEN x >= 1 s;
END
BEGIN  NAME = Wait;  TYPE = Hold;  TRANSITION[Done] = End;  END
)";
  };
  const VerifyReport fault = analyze(compile(spec("FAULT EVENT")));
  INFO(dump(fault));
  CHECK(of_kind(fault, FindingKind::Blocking).empty());
  const VerifyReport ordinary = analyze(compile(spec("EVENT")));
  INFO(dump(ordinary));
  CHECK(of_kind(ordinary, FindingKind::Blocking).size() == 1);
}

TEST_CASE("reach: SAFE holds before a fault stop and REACH End fails with the run that takes it",
          "[reach][fault_event]") {
  // Give_Up at x >= 0.995 s (at t = 1 s, the first instant after), Done at x >= 2 s is never
  // reached: the automaton stops at t = 1 s with x = 1 s. So x <= 1.5 s holds on every reachable
  // state, and End is never entered — a simulated run (the runtime's semantics) shows it.
  const ir::Program p = compile(wait_or_give_up("2 s", "0.995 s", "SAFE x <= 1.5 s;"));
  const VerifyReport r = analyze(p);
  INFO(dump(r));
  const PropertyOutcome& safe = property(r, PropertyKind::Safe);
  CHECK(safe.status == PropertyStatus::Passed);
  const PropertyOutcome& reach = property(r, PropertyKind::Reach);
  CHECK(reach.status == PropertyStatus::Failed);
  CHECK(reach.decided_by == "reach");
  CHECK_THAT(reach.reason, Catch::Contains("takes the fault stop Wait.Give_Up at t = 1 s"));
}

TEST_CASE("reach: a fault stop the over-approximation cannot exclude leaves REACH unknown",
          "[reach][fault_event]") {
  // Done (declared first) and Give_Up hold from x >= 1 s on: the runtime always takes Done, so
  // End is reached at t = 1 s and no run faults. Reach ignores priority (may-semantics), so it
  // cannot exclude the fault stop: not proved, and no counterexample — unknown, with the reason.
  const ir::Program p = compile(wait_or_give_up("1 s", "1 s", ""));
  const VerifyReport r = analyze(p);
  INFO(dump(r));
  const PropertyOutcome& reach = property(r, PropertyKind::Reach);
  CHECK(reach.status == PropertyStatus::NotChecked);
  CHECK_THAT(reach.reason, Catch::Contains("the fault stop Wait.Give_Up") &&
                               Catch::Contains("may be taken first"));
}
