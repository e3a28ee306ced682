// ENTRY x IN [lo, hi] in the guard pass (language.md 5.6): the entry set takes every value of the
// range, the `=` resets read the fresh value, and the initial set goes through the resets
// before the invariant (issue 8, item 1). The oracles are the hand-computed ranges; witnesses
// are checked by evaluating the IR's own invariant.
#include "specs.hpp"

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

// A moves x up to 1 m; B is entered with x somewhere in [lo, hi] and y := x + 1 (the fresh x),
// and holds the invariant `inv`.
std::string two_nodes(const std::string& lo, const std::string& hi, const std::string& inv,
                      const std::string& init_node = "A") {
  return std::string(kSimInterface) + "INITNODE = " + init_node + ";\n" + R"(
PRIMITIVE Go
  VAR x : m IN [0, 10];
  FLOW x' = 1 m/s;
  EVENT Next WHEN x >= 1 m;
END
PRIMITIVE Hold
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 20];
  ENTRY x IN [)" +
         lo + ", " + hi + R"(];
  ENTRY y = x + 1 m;
  FLOW x' = -1 m/s;
  INVARIANT )" +
         inv + R"(;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
VERIFY
  INIT x IN [0, 1];
  INIT y = 0;
END
)";
}

}  // namespace

TEST_CASE("a range reset that leaves the invariant is an entry_invariant finding",
          "[guards][entry_range]") {
  const ir::Program p = compile(two_nodes("2 m", "7 m", "x <= 5 m"));
  REQUIRE(p.nodes[1].entry_ranges.size() == 1);
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryInvariant);
  REQUIRE(e.size() == 1);
  CHECK(e[0].node == "B");
  CHECK(e[0].events == std::vector<std::string>{"Next"});
  const std::vector<double> x = state_of(p, e[0]);
  CHECK(x[0] > 5.0);  // a value the range allows and the invariant does not: (5, 7]
  CHECK(x[0] <= 7.0);
  CHECK_FALSE(holds(*p.nodes[1].invariant, x));

  // Near case: the whole range [2, 4] lies inside the invariant.
  const VerifyReport s = guards_only(compile(two_nodes("2 m", "4 m", "x <= 5 m")));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::EntryInvariant).empty());
}

TEST_CASE("an = reset reads the value its range reset chose", "[guards][entry_range]") {
  // y = x + 1 with the fresh x in [2, 4]: y in [3, 5]. Read on the pre-state (x >= 1 up to its
  // range 10 at the Next jump) y could reach 11, so y <= 5 holds only under the two-step rule.
  const VerifyReport near = guards_only(compile(two_nodes("2 m", "4 m", "y <= 5 m")));
  INFO(dump(near));
  CHECK(of_kind(near, FindingKind::EntryInvariant).empty());

  const ir::Program p = compile(two_nodes("2 m", "4 m", "y <= 4.5 m"));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryInvariant);
  REQUIRE(e.size() == 1);
  const std::vector<double> x = state_of(p, e[0]);
  CHECK(x[1] > 4.5);
  CHECK(x[1] <= 5.0);
  CHECK_THAT(x[1], Catch::Matchers::WithinAbs(x[0] + 1.0,
                                              1e-12));  // the witness is a state the resets produce
  CHECK(x[0] >= 2.0);
  CHECK(x[0] <= 4.0);
}

TEST_CASE("the initial set goes through the initial node's range reset before its invariant",
          "[guards][entry_range]") {
  // INIT x IN [0, 1] lies inside x <= 5, but the run enters B with x in [6, 8].
  const ir::Program p = compile(two_nodes("6 m", "8 m", "x <= 5 m", "B"));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryInvariant);
  REQUIRE(!e.empty());
  const std::vector<double> x = state_of(p, e[0]);
  CHECK(x[0] >= 6.0);
  CHECK(x[0] <= 8.0);
  CHECK(gate_fails(r));

  // Near case: INIT x IN [0, 1] would leave x >= 2 m, the range [2, 4] does not.
  const VerifyReport s = guards_only(compile(two_nodes("2 m", "4 m", "x >= 2 m", "B")));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::EntryInvariant).empty());
}

TEST_CASE("a range that can be empty on entry is an entry_range finding", "[guards][entry_range]") {
  // B's range [y, 2 m] is empty where y > 2 m; the states from which B is entered are those of
  // A's invariant at its Next guard.
  const auto spec = [](const std::string& a_invariant) {
    return std::string(kSimInterface) + "INITNODE = A;\n" + R"(
PRIMITIVE Go
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 10];
  FLOW x' = 1 m/s;
  INVARIANT )" +
           a_invariant + R"(;
  EVENT Next WHEN x >= 1 m;
END
PRIMITIVE Hold
  VAR x : m IN [0, 10];
  VAR y : m IN [0, 10];
  ENTRY x IN [y, 2 m];
  FLOW x' = -1 m/s;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
VERIFY
  INIT x = 0;
  INIT y IN [0, 1];
END
)";
  };
  const ir::Program p = compile(spec("y <= 10 m"));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto e = of_kind(r, FindingKind::EntryRange);
  REQUIRE(e.size() == 1);
  CHECK(e[0].node == "B");
  CHECK(e[0].severity == dsl::Severity::Error);
  const std::vector<double> x = state_of(p, e[0]);
  CHECK(x[1] > 2.0);  // the pre-state's y exceeds the upper bound 2 m
  CHECK(gate_fails(r));

  // Near case: A keeps y <= 1.5 m, so every pre-state has y <= 2 m.
  const VerifyReport s = guards_only(compile(spec("y <= 1.5 m")));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::EntryRange).empty());
}
