// Soundness of the guard pass: no emptiness turns into "nothing to report". A node the pass could
// not check is a finding; an entry state outside an invariant is a state a run can be in; an
// event that the runtime ignores does not count as a way out. Each case has its near case, and
// witnesses are checked by evaluating the IR's own predicates.
#include "specs.hpp"

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

const std::string kHeader =
    "INTERFACE Sim\n  CHANNEL s[1] : m RATE 100 Hz;\nEND\nINTERFACE = Sim;\nINITNODE = A;\n";

std::vector<Finding> not_checked(const VerifyReport& r) {
  std::vector<Finding> out;
  for (const Finding& f : of_kind(r, FindingKind::Unknown))
    if (f.check == "node") out.push_back(f);
  return out;
}

std::string guard_summary(const VerifyReport& r) {
  for (const PassOutcome& o : r.passes)
    if (o.name == "guards" && !o.result.summary.empty()) return o.result.summary.front();
  return "";
}

const PropertyOutcome& only_property(const VerifyReport& r) {
  REQUIRE(r.properties.size() == 1);
  return r.properties.front();
}

}  // namespace

TEST_CASE("an entry reset of the initial node outside its invariant is an error, not a skip",
          "[soundness][entry_invariant]") {
  // x has no VERIFY INIT, so the run is assumed to start inside the invariant; the reset x = 7
  // leaves no such state: every run starts outside it.
  auto spec = [](const std::string& reset) {
    return kHeader + R"(
PRIMITIVE Hold
  VAR x : m IN [0, 10];
  ENTRY x = )" +
           reset +
           R"(;
  FLOW x' = -1 m/s;
  INVARIANT x <= 5 m;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Hold;  TRANSITION[Done] = End;  END
)";
  };
  const ir::Program p = compile(spec("7 m"));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryInvariant);
  REQUIRE(e.size() == 1);
  CHECK(e[0].severity == dsl::Severity::Error);
  CHECK(e[0].node == "A");
  const std::vector<double> x = state_of(p, e[0]);
  CHECK(x[0] == 7.0);
  CHECK_FALSE(holds(*p.nodes[0].invariant, x));
  CHECK(gate_fails(r));
  CHECK(guard_summary(r).find("0 of 1 nodes checked (1 not checked") != std::string::npos);

  // Near case: the reset lands inside the invariant; the node is checked, nothing to report.
  const VerifyReport s = guards_only(compile(spec("3 m")));
  INFO(dump(s));
  CHECK(s.findings.empty());
  CHECK(guard_summary(s).find("1 of 1 nodes checked,") != std::string::npos);
}

TEST_CASE("an INIT range that leaves the invariant is reported whatever the other variables are",
          "[soundness][entry_invariant]") {
  // y has no INIT (assumed inside the invariant), x has one: x in (5, 6] violates x <= 5 for
  // every y, so the assumption about y cannot hide it.
  auto spec = [](const std::string& hi) {
    return kHeader + R"(
PRIMITIVE Two
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 10];
  FLOW x' = -1 m/s;
  INVARIANT x <= 5 m AND y <= 8 m;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Two;  TRANSITION[Done] = End;  END
VERIFY
  INIT x IN [0, )" +
           hi +
           R"(];
END
)";
  };
  const ir::Program p = compile(spec("6 m"));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryInvariant);
  REQUIRE(e.size() == 1);
  std::vector<double> x = state_of(p, e[0]);
  CHECK(x[0] > 5.0);
  CHECK(x[0] <= 6.0);
  for (double y : {0.0, 4.0, 8.0}) {  // outside the invariant at any y
    x[1] = y;
    CHECK_FALSE(holds(*p.nodes[0].invariant, x));
  }

  const VerifyReport s = guards_only(compile(spec("5 m")));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::EntryInvariant).empty());
  CHECK(not_checked(s).empty());
}

TEST_CASE("SAFE passes only over every state a run can be in", "[soundness][verify]") {
  // A runs x up to 1 m, then B is entered with x reset to R. With R = 7 m the run is at x = 7
  // in B (outside B's invariant x <= 5): SAFE x <= 5 must not pass.
  auto spec = [](const std::string& reset) {
    return kHeader + R"(
PRIMITIVE Go
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT x <= 1 m;
  EVENT Next WHEN x >= 1 m;
END
PRIMITIVE Hold
  VAR x : m IN [0, 10];
  ENTRY x = )" +
           reset +
           R"(;
  FLOW x' = -1 m/s;
  INVARIANT x <= 5 m;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
VERIFY
  INIT x IN [0, 1];
  SAFE x <= 5 m;
END
)";
  };
  const VerifyReport r = analyze(compile(spec("7 m")));
  INFO(dump(r));
  CHECK(of_kind(r, FindingKind::EntryInvariant).size() == 1);
  CHECK(only_property(r).status != PropertyStatus::Passed);
  CHECK(gate_fails(r));

  const VerifyReport s = analyze(compile(spec("4 m")));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::EntryInvariant).empty());
  CHECK(only_property(s).status == PropertyStatus::Passed);
}

TEST_CASE("an initial entry state outside the invariant that violates SAFE fails it at time 0",
          "[soundness][verify]") {
  auto spec = [](const std::string& reset) {
    return kHeader + R"(
PRIMITIVE Hold
  VAR x : m IN [0, 10];
  ENTRY x = )" +
           reset +
           R"(;
  FLOW x' = -1 m/s;
  INVARIANT x <= 5 m;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Hold;  TRANSITION[Done] = End;  END
VERIFY
  SAFE x <= 5 m;
END
)";
  };
  const VerifyReport r = analyze(compile(spec("7 m")));
  INFO(dump(r));
  const PropertyOutcome& p = only_property(r);
  CHECK(p.status == PropertyStatus::Failed);
  REQUIRE(p.witness.size() == 1);
  CHECK(p.witness[0].value == 7.0);

  // Near case: entered at x = 3 inside the invariant x <= 5, which every later state keeps.
  const VerifyReport s = analyze(compile(spec("3 m")));
  INFO(dump(s));
  CHECK(only_property(s).status == PropertyStatus::Passed);
}

TEST_CASE("a node no transition can enter is a finding, counted in the summary",
          "[soundness][node]") {
  // A's invariant x <= 5 makes Next (x >= G) dead for G = 6: B is never entered.
  auto spec = [](const std::string& g) {
    return kHeader + R"(
PRIMITIVE Go
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT x <= 5 m;
  EVENT Stop WHEN x >= 5 m;
  EVENT Next WHEN x >= )" +
           g +
           R"(;
END
PRIMITIVE Rest
  VAR x : m IN [0, 10];
  EVENT Done WHEN x >= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Stop] = End;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Rest;  TRANSITION[Done] = End;  END
VERIFY
  INIT x IN [0, 1];
END
)";
  };
  const VerifyReport r = guards_only(compile(spec("6 m")));
  INFO(dump(r));
  const auto u = not_checked(r);
  REQUIRE(u.size() == 1);
  CHECK(u[0].node == "B");
  CHECK(u[0].severity == dsl::Severity::Warning);
  CHECK(u[0].message.find("no transition into it can fire") != std::string::npos);
  CHECK(guard_summary(r).find("1 of 2 nodes checked (1 not checked") != std::string::npos);
  // with --werror the gate fails on it
  VerifyReport strict = r;
  promote_warnings(strict.findings);
  CHECK(gate_fails(strict));

  const VerifyReport s = guards_only(compile(spec("4 m")));
  INFO(dump(s));
  CHECK(not_checked(s).empty());
  CHECK(guard_summary(s).find("2 of 2 nodes checked,") != std::string::npos);
}

TEST_CASE("an unmapped event that has priority does not count as a way out",
          "[soundness][blocking]") {
  // At x = 5 both guards hold; the runtime takes the first declared one. When that is the
  // unmapped Early, the node stays while x keeps growing past its invariant: blocking.
  auto spec = [](bool early_first) {
    const std::string early = "  EVENT Early WHEN x >= 5 m;\n";
    const std::string leave = "  EVENT Leave WHEN x >= 5 m;\n";
    return kHeader + "PRIMITIVE Go\n  VAR x : m IN [0, 10];\n  FLOW x' = 1 m/s;\n" +
           "  INVARIANT x <= 5 m;\n" + (early_first ? early + leave : leave + early) +
           "END\nBEGIN  NAME = A;  TYPE = Go;  TRANSITION[Leave] = End;  END\n"
           "VERIFY\n  INIT x IN [0, 1];\nEND\n";
  };
  const ir::Program p = compile(spec(true));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto b = of_kind(r, FindingKind::Blocking);
  REQUIRE(b.size() == 1);
  const std::vector<double> x = state_of(p, b[0]);
  CHECK(x[0] == 5.0);  // on the boundary, where Early (first) holds
  CHECK(holds(*event(p, "A", "Early").guard, x));

  const VerifyReport s = guards_only(compile(spec(false)));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::Blocking).empty());
}

TEST_CASE(
    "arrive, or time out: the clock t_node is a model variable, priority resolves the overlap",
    "[soundness][clock][priority]") {
  // Arrived is declared first: where both guards hold it is taken, so the overlap is a note and
  // a --werror gate passes. t_node is a real IR variable: flow 1, reset 0 in every node.
  const std::string spec = kHeader + R"(
PRIMITIVE Reach_Or_Give_Up
  PARAM MaxTime : s = 5;
  VAR e : m IN [-1, 1];
  FLOW e' = -e / (1 s);
  EVENT Arrived WHEN abs(e) <= 0.001 m;
  EVENT Timeout WHEN t_node >= MaxTime;
END
BEGIN  NAME = A;  TYPE = Reach_Or_Give_Up;  TRANSITION[Arrived] = End;  TRANSITION[Timeout] = End;  END
VERIFY
  INIT e IN [-1, 1];
END
)";
  const ir::Program p = compile(spec);
  REQUIRE(p.variables.size() == 2);
  CHECK(p.variables[0].name == "e");
  CHECK(p.variables[1].name == "t_node");
  CHECK(p.variables[1].builtin);
  CHECK(p.variables[1].dim == ir::Dim::time());
  // the clock's flow is 1 and its reset 0 (evaluated, not compared as text)
  bool flow = false, reset = false;
  const double at[] = {0.3, 2.0};
  const ir::EvalPoint pt{at, {}, 0};
  for (const ir::Flow& f : p.nodes[0].flows)
    if (f.var == 1) flow = ir::CompiledExpr(f.rhs).eval(pt) == 1.0;
  for (const ir::Reset& r : p.nodes[0].entry)
    if (r.var == 1) reset = ir::CompiledExpr(r.value).eval(pt) == 0.0;
  CHECK(flow);
  CHECK(reset);

  const VerifyReport r = analyze(p);
  INFO(dump(r));
  const auto ov = of_kind(r, FindingKind::Overlap);
  REQUIRE(ov.size() == 1);
  CHECK(ov[0].severity == dsl::Severity::Note);
  const std::vector<double> x = state_of(p, ov[0]);
  CHECK(holds(*event(p, "A", "Arrived").guard, x));
  CHECK(holds(*event(p, "A", "Timeout").guard, x));
  CHECK(x[1] >= 5.0);                                // the clock part of the witness
  CHECK(of_kind(r, FindingKind::Shadowed).empty());  // Timeout holds alone where |e| > 1 mm
  VerifyReport strict = r;
  promote_warnings(strict.findings);
  CHECK_FALSE(gate_fails(strict));

  // Near case: a spec that never reads t_node has no clock variable at all.
  std::string plain = spec;
  plain.replace(plain.find("t_node >= MaxTime"), 17, "e >= 0.5 m");
  const ir::Program q = compile(plain);
  REQUIRE(q.variables.size() == 1);
  CHECK(q.variables[0].name == "e");
}
