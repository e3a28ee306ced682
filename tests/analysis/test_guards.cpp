// The guard pass: for every finding kind a small automaton that has it (answer known by hand)
// and a near one that must not. Witnesses are checked by evaluating the IR's own guards.
#include <cmath>

#include "mmca/ir/cycle.hpp"
#include "specs.hpp"

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

// One node moving x at 1 m/s until the guard x >= 4 m, the bound of its invariant, up to the
// open VERIFY block (INIT x IN [0, 1]); the cases add their property and END.
constexpr const char* kGoToFourMetres = R"(
PRIMITIVE Go
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT x <= 4 m;
  EVENT Next WHEN x >= 4 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = End;  END
VERIFY
  INIT x IN [0, 1];
)";

std::string header(double rate_hz) {
  return "INTERFACE Sim\n  CHANNEL s[1] : m RATE " + std::to_string(rate_hz) +
         " Hz;\nEND\nINTERFACE = Sim;\nINITNODE = A;\n";
}

// One node A of a type with two variables x, y in [0, 10] m, the given body, and the events
// mapped to End.
std::string one_node(const std::string& body, const std::vector<std::string>& events,
                     double rate_hz = 100) {
  std::string s = header(rate_hz) +
                  "PRIMITIVE T\n  VAR x : m IN [0, 10];\n  VAR y : m IN [0, 10];\n" + body +
                  "END\nBEGIN\n  NAME = A;\n  TYPE = T;\n";
  for (const std::string& e : events) s += "  TRANSITION[" + e + "] = End;\n";
  return s + "END\n";
}

}  // namespace

TEST_CASE("overlapping half-planes: a witness that satisfies both guards", "[guards][overlap]") {
  const ir::Program p = compile(one_node(
      "  FLOW x' = 1 m/s;\n  EVENT Left WHEN x + y <= 4 m;\n  EVENT Right WHEN x - y >= 1 m;\n",
      {"Left", "Right"}));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto ov = of_kind(r, FindingKind::Overlap);
  REQUIRE(ov.size() == 1);
  CHECK(ov[0].events == std::vector<std::string>{"Left", "Right"});
  CHECK(ov[0].severity == dsl::Severity::Note);  // Left, declared first, is taken there
  CHECK(ov[0].message.find("'Left' is taken there") != std::string::npos);
  CHECK(of_kind(r, FindingKind::Shadowed).empty());  // Right holds alone at x = y = 5
  const std::vector<double> x = state_of(p, ov[0]);
  CHECK(holds(*event(p, "A", "Left").guard, x));
  CHECK(holds(*event(p, "A", "Right").guard, x));
  CHECK(x[0] >= 0);  // inside the declared ranges
  CHECK(x[1] >= 0);

  // Near case: x + y <= 4 and x + y >= 4.5 are disjoint.
  const ir::Program q = compile(one_node(
      "  FLOW x' = 1 m/s;\n  EVENT Left WHEN x + y <= 4 m;\n  EVENT Right WHEN x + y >= 4.5 m;\n",
      {"Left", "Right"}));
  const VerifyReport s = guards_only(q);
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::Overlap).empty());
  CHECK(of_kind(s, FindingKind::Unknown).empty());
}

TEST_CASE("guards touching in exactly one point overlap there", "[guards][overlap]") {
  const ir::Program p = compile(one_node(
      "  EVENT Low WHEN x <= 1 m AND y <= 1 m;\n  EVENT High WHEN x >= 1 m AND y >= 1 m;\n",
      {"Low", "High"}));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto ov = of_kind(r, FindingKind::Overlap);
  REQUIRE(ov.size() == 1);
  const std::vector<double> x = state_of(p, ov[0]);
  CHECK(x[0] == 1.0);  // the only common point, exactly
  CHECK(x[1] == 1.0);
  for (const WitnessValue& w : ov[0].witness) CHECK(w.exact == "1");
  CHECK(holds(*event(p, "A", "Low").guard, x));
  CHECK(holds(*event(p, "A", "High").guard, x));

  // Near case: y > 1 strictly removes the common point.
  const ir::Program q = compile(
      one_node("  EVENT Low WHEN x <= 1 m AND y <= 1 m;\n  EVENT High WHEN x >= 1 m AND y > 1 m;\n",
               {"Low", "High"}));
  const VerifyReport s = guards_only(q);
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::Overlap).empty());

  // A slanted touch: x + y <= 2 and x - y >= 0 and y >= 1 meet only at (1, 1).
  const ir::Program t = compile(
      one_node("  EVENT Low WHEN x + y <= 2 m;\n  EVENT High WHEN x - y >= 0 m AND y >= 1 m;\n",
               {"Low", "High"}));
  const auto tv = of_kind(guards_only(t), FindingKind::Overlap);
  REQUIRE(tv.size() == 1);
  CHECK(state_of(t, tv[0]) == std::vector<double>{1.0, 1.0});
}

TEST_CASE("a guard dead within the invariant", "[guards][dead_guard]") {
  const ir::Program p = compile(one_node(
      "  FLOW x' = 1 m/s;\n  INVARIANT x <= 5 m;\n  EVENT Late WHEN x >= 6 m;\n", {"Late"}));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto dead = of_kind(r, FindingKind::DeadGuard);
  REQUIRE(dead.size() == 1);
  CHECK(dead[0].events == std::vector<std::string>{"Late"});
  CHECK(dead[0].node == "A");

  // Near case: x >= 5 touches the invariant's boundary: alive (and then nothing blocks).
  const ir::Program q = compile(one_node(
      "  FLOW x' = 1 m/s;\n  INVARIANT x <= 5 m;\n  EVENT Late WHEN x >= 5 m;\n", {"Late"}));
  const VerifyReport s = guards_only(q);
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::DeadGuard).empty());
  CHECK(of_kind(s, FindingKind::Blocking).empty());
  CHECK(s.findings.empty());
}

TEST_CASE("a blocking invariant: outward flow on the boundary, no guard", "[guards][blocking]") {
  const ir::Program p = compile(one_node(
      "  FLOW x' = 1 m/s;\n  INVARIANT x <= 5 m;\n  EVENT Out WHEN x >= 5 m AND y >= 3 m;\n",
      {"Out"}));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto b = of_kind(r, FindingKind::Blocking);
  REQUIRE(b.size() == 1);
  CHECK(b[0].severity == dsl::Severity::Error);
  const std::vector<double> x = state_of(p, b[0]);
  CHECK(x[0] == 5.0);                                  // on the boundary
  CHECK(holds(*p.nodes[0].invariant, x));              // ... of the invariant
  CHECK_FALSE(holds(*event(p, "A", "Out").guard, x));  // and no guard holds
  CHECK(gate_fails(r));

  // Near case 1: the guard covers the whole boundary.
  const VerifyReport s = guards_only(compile(one_node(
      "  FLOW x' = 1 m/s;\n  INVARIANT x <= 5 m;\n  EVENT Out WHEN x >= 5 m;\n", {"Out"})));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::Blocking).empty());
  // Near case 2: the flow points inward at x = 5.
  const VerifyReport t = guards_only(compile(one_node(
      "  FLOW x' = -1 m/s;\n  INVARIANT x <= 5 m;\n  EVENT Out WHEN x >= 5 m AND y >= 3 m;\n",
      {"Out"})));
  INFO(dump(t));
  CHECK(of_kind(t, FindingKind::Blocking).empty());
}

TEST_CASE("an entry reset outside the invariant", "[guards][entry_invariant]") {
  auto spec = [](double reset) {
    return header(100) + R"(
PRIMITIVE Go
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  EVENT Next WHEN x >= 1 m;
END
PRIMITIVE Hold
  VAR x : m IN [0, 10];
  ENTRY x = )" +
           std::to_string(reset) +
           R"( m;
  FLOW x' = -1 m/s;
  INVARIANT x <= 5 m;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
)";
  };
  const ir::Program p = compile(spec(7));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryInvariant);
  REQUIRE(e.size() == 1);
  CHECK(e[0].node == "B");
  CHECK(e[0].severity == dsl::Severity::Error);
  CHECK(e[0].events == std::vector<std::string>{"Next"});
  const std::vector<double> x = state_of(p, e[0]);
  CHECK(x[0] == 7.0);
  CHECK_FALSE(holds(*p.nodes[1].invariant, x));

  const VerifyReport s = guards_only(compile(spec(3)));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::EntryInvariant).empty());
}

TEST_CASE("a 1 cm guard band crossed at 5 m/s: skipped at 200 Hz, not at 1 kHz",
          "[guards][sample_skip]") {
  auto spec = [](double rate) {
    return header(rate) + R"(
PRIMITIVE Sweep
  VAR x : m IN [0, 2];
  FLOW x' = 5 m/s;
  EVENT Hit WHEN abs(x - 1 m) <= 0.005 m;
END
BEGIN  NAME = A;  TYPE = Sweep;  TRANSITION[Hit] = End;  END
)";
  };
  const VerifyReport r = guards_only(compile(spec(200)));
  INFO(dump(r));
  const auto s = of_kind(r, FindingKind::SampleSkip);
  REQUIRE(s.size() == 1);
  // the numbers: 0.01 m band, 5 m/s, a 5 ms period covers 0.025 m > 0.01 m
  CHECK(s[0].message.find("0.01 m wide") != std::string::npos);
  CHECK(s[0].message.find("5 m/s") != std::string::npos);
  CHECK(s[0].message.find("200 Hz") != std::string::npos);
  CHECK(s[0].message.find("0.005 s") != std::string::npos);
  CHECK(s[0].message.find("0.025 m") != std::string::npos);
  CHECK(r.findings.size() == 1);

  const VerifyReport k = guards_only(compile(spec(1000)));
  INFO(dump(k));
  CHECK(of_kind(k, FindingKind::SampleSkip).empty());
  // the rate can be overridden: 1 kHz data, checked at 200 Hz
  AnalysisOptions slow;
  slow.rate_hz = 200;
  CHECK(of_kind(guards_only(compile(spec(1000)), slow), FindingKind::SampleSkip).size() == 1);
}

TEST_CASE("SAFE in the sampled cycle: the overshoot past the invariant, a counterexample at t = 0",
          "[guards][verify]") {
  // x' = 1 m/s until the guard x >= 4 m is seen, at 100 Hz: every run passes the invariant
  // x <= 4 m by up to one period's motion (1 m/s x 0.01 s) before it jumps (language.md 5.6).
  const std::string base = header(100) + kGoToFourMetres;
  const ir::Program at_bound = compile(base + "  SAFE x <= 4 m;\nEND\n");
  // The guard pass alone no longer passes it over the domain: the domain assumes the invariant.
  const VerifyReport domain = guards_only(at_bound);
  REQUIRE(domain.properties.size() == 1);
  CHECK(domain.properties[0].status == PropertyStatus::NotChecked);
  CHECK_THAT(domain.properties[0].reason,
             Catch::Contains("crosses the invariant between two cycle instants"));
  // Reachability finds the overshoot, with a checked counterexample in (4, 4.01] m.
  const VerifyReport ok = analyze(at_bound);
  REQUIRE(ok.properties.size() == 1);
  CHECK(ok.properties[0].status == PropertyStatus::Failed);
  REQUIRE(ok.properties[0].witness.size() == 1);
  CHECK(ok.properties[0].witness[0].value > 4.0);
  CHECK(ok.properties[0].witness[0].value <= 4.01 + 1e-9);
  const VerifyReport bad = analyze(compile(base + "  SAFE \"small\": x <= 0.5 m;\nEND\n"));
  REQUIRE(bad.properties.size() == 1);
  CHECK(bad.properties[0].status == PropertyStatus::Failed);
  REQUIRE(bad.properties[0].witness.size() == 1);
  CHECK(bad.properties[0].witness[0].value > 0.5);
  CHECK(gate_fails(bad));
  // Violated later in time: failed too, never "passed".
  const VerifyReport later = analyze(compile(base + "  SAFE x <= 2 m;\nEND\n"));
  CHECK(later.properties[0].status == PropertyStatus::Failed);
}

TEST_CASE("a spec without a channel rate is decided at the runtime's 100 Hz", "[guards][verify]") {
  // An interface without channels: the runtime cycles at ir::kDefaultCycleRateHz, so the analyses
  // see the same instants (language.md 5.6). x' = 1 m/s passes x <= 4 m by up to 1 m/s x 0.01 s =
  // 0.01 m.
  CHECK(ir::cycle_rate_hz(ir::Program{}) == 100.0);
  CHECK(ir::cycle_rate_hz(ir::Program{}, 250.0) == 250.0);
  CHECK(ir::cycle_period_s(30.0) == 33333333e-9);  // whole nanoseconds, as the runtime counts
  const ir::Program p =
      compile(std::string("INTERFACE Sim\nEND\nINTERFACE = Sim;\nINITNODE = A;\n") +
              kGoToFourMetres + "  SAFE x <= 4 m;\nEND\n");
  REQUIRE(p.interface.max_rate_hz() == 0.0);
  const VerifyReport sampled = analyze(p);
  INFO(dump(sampled));
  REQUIRE(sampled.properties.size() == 1);
  CHECK(sampled.properties[0].status == PropertyStatus::Failed);
  REQUIRE(sampled.properties[0].witness.size() == 1);
  CHECK(sampled.properties[0].witness[0].value > 4.0);
  CHECK(sampled.properties[0].witness[0].value <= 4.01 + 1e-9);
  // Asked for continuous time explicitly (rate 0), there is no overshoot: the guard is taken
  // on the boundary, so no "failed" — and a sampled simulation is not a counterexample there.
  AnalysisOptions continuous;
  continuous.rate_hz = 0.0;
  const VerifyReport ideal = analyze(p, continuous);
  INFO(dump(ideal));
  REQUIRE(ideal.properties.size() == 1);
  CHECK(ideal.properties[0].status != PropertyStatus::Failed);
  if (ideal.properties[0].status == PropertyStatus::NotChecked)
    CHECK_THAT(ideal.properties[0].reason, Catch::Contains("in continuous time no simulated run"));
}

TEST_CASE("the door sample has exactly three findings: notes", "[guards][door]") {
  compiler::CompileResult c = compiler::compile_file(std::string(MMCA_SOURCE_DIR) +
                                                     "/examples/door_opening/door_verified.mmca");
  REQUIRE(c.program);
  const VerifyReport r = analyze(*c.program);
  INFO(dump(r));
  REQUIRE(r.findings.size() == 3);
  CHECK(of_kind(r, FindingKind::Zeno).size() == 1);
  // Each primitive's first event and its fault event overlap late in the node, the first one
  // wins (declared first): Visual_Servo's End_Position (every ex, ey, ez <= Tolerance) and
  // Out_Of_Reach (ex + ey + ez > e0 - Min_Approach (t_node - Grace)) in Approach, Follow_Arc's
  // Ready (phi >= Angle) and Stalled (phi < Min_Speed (t_node - Grace)) in Pull. Both guards
  // hold at each witness.
  const auto overlap = of_kind(r, FindingKind::Overlap);
  REQUIRE(overlap.size() == 2);
  const std::pair<const char*, const char*> events[] = {{"End_Position", "Out_Of_Reach"},
                                                        {"Ready", "Stalled"}};
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(overlap[k].node == (k == 0 ? "Approach" : "Pull"));
    std::vector<double> x(c.program->variables.size(), 0.0);
    for (const WitnessValue& w : overlap[k].witness)
      if (auto v = c.program->find_variable(w.name)) x[static_cast<std::size_t>(*v)] = w.value;
    CHECK(holds(*event(*c.program, overlap[k].node, events[k].first).guard, x));
    CHECK(holds(*event(*c.program, overlap[k].node, events[k].second).guard, x));
  }
  REQUIRE(r.properties.size() == 3);
  CHECK(r.properties[0].status == PropertyStatus::Passed);  // never pull before the grip
  CHECK(r.properties[1].status == PropertyStatus::Passed);  // REACH End WITHIN 30 s
  CHECK(r.properties[1].decided_by == "reach");
  CHECK(r.properties[2].status == PropertyStatus::NotChecked);  // SWEEP
  CHECK_FALSE(gate_fails(r));
}
