// Nonlinear guards: an overlap whose witness is checked by evaluating both guards, disjoint
// pairs proved by interval branch-and-prune, and an undecidable question reported as unknown.
#include "mmca/analysis/nonlinear.hpp"
#include "specs.hpp"

using namespace mmca;
using namespace mmca::analysis;
using namespace mmca::analysis::test;

namespace {

std::string spec(const std::string& a, const std::string& b) {
  return R"(
INTERFACE Sim
  CHANNEL s[1] : m RATE 100 Hz;
END
INTERFACE = Sim;
INITNODE = N;
PRIMITIVE Curved
  VAR x : 1 IN [-2, 2];
  VAR y : 1 IN [-2, 2];
  EVENT A WHEN )" +
         a + R"(;
  EVENT B WHEN )" +
         b + R"(;
END
BEGIN  NAME = N;  TYPE = Curved;  TRANSITION[A] = End;  TRANSITION[B] = End;  END
)";
}

}  // namespace

TEST_CASE("a nonlinear overlap: the witness satisfies both guards", "[nonlinear][overlap]") {
  // the unit disc and the region above the parabola y = x^2 overlap (e.g. near (0, 0.5))
  const ir::Program p = compile(spec("x*x + y*y <= 1", "y >= x*x"));
  const VerifyReport r = guards_only(p);
  INFO(dump(r));
  const auto ov = of_kind(r, FindingKind::Overlap);
  REQUIRE(ov.size() == 1);
  const std::vector<double> x = state_of(p, ov[0]);
  CHECK(holds(*event(p, "N", "A").guard, x));
  CHECK(holds(*event(p, "N", "B").guard, x));
  CHECK(x[0] * x[0] + x[1] * x[1] <= 1.0);  // and by hand
  CHECK(x[1] >= x[0] * x[0]);
  CHECK(of_kind(r, FindingKind::Unknown).empty());
}

TEST_CASE("nonlinear disjoint pairs are proved, not guessed", "[nonlinear][overlap]") {
  // two concentric circles' inside and outside
  const VerifyReport r1 = guards_only(compile(spec("x*x + y*y <= 1", "x*x + y*y >= 2")));
  INFO(dump(r1));
  CHECK(of_kind(r1, FindingKind::Overlap).empty());
  CHECK(of_kind(r1, FindingKind::Unknown).empty());
  // x*y >= 1 needs x + y >= 2 in the positive quadrant (AM-GM); x + y <= 1 excludes it; and
  // in the negative quadrant x*y >= 1 needs x + y <= -2, excluded by x + y >= -1
  const VerifyReport r2 = guards_only(compile(spec("x*y >= 1", "x + y <= 1 AND x + y >= -1")));
  INFO(dump(r2));
  CHECK(of_kind(r2, FindingKind::Overlap).empty());
  CHECK(of_kind(r2, FindingKind::Unknown).empty());
}

TEST_CASE("what neither procedure decides is unknown", "[nonlinear][unknown]") {
  // x*x == 2 has only irrational solutions: no double satisfies it, and intervals cannot prune
  // around sqrt(2): whether the guard can hold is not decided.
  const VerifyReport r = guards_only(compile(spec("x*x == 2", "x <= -3")));
  INFO(dump(r));
  const auto u = of_kind(r, FindingKind::Unknown);
  REQUIRE_FALSE(u.empty());
  CHECK(u[0].check == "dead_guard");
  // Its code says what happened, not that the code is unknown (`warning: ... [undecided]`).
  CHECK(std::string(kind_name(FindingKind::Unknown)) == "undecided");
  CHECK(kind_from_name("undecided") == FindingKind::Unknown);
  CHECK(of_kind(r, FindingKind::DeadGuard).size() == 1);  // B: x <= -3 is outside [-2, 2]
  // Near case: x*x == 1 holds at x = -1 exactly: decided (alive), nothing unknown
  const VerifyReport s = guards_only(compile(spec("x*x == 1", "x <= -3")));
  INFO(dump(s));
  CHECK(of_kind(s, FindingKind::Unknown).empty());
  CHECK(of_kind(s, FindingKind::DeadGuard).size() == 1);
}

TEST_CASE("the branch-and-prune core on boxes", "[nonlinear]") {
  using ir::Op;
  const ir::Expr x = ir::make_var(0, {}), y = ir::make_var(1, {});
  auto sq = [](const ir::Expr& e) { return ir::make_op(Op::Mul, {e, e}); };
  NonlinearQuery q;
  q.num_vars = 2;
  q.box = {{-2, 2}, {-2, 2}};
  // inside the unit disc and outside the disc of radius 1.5 at the same time: empty
  q.predicates = {
      ir::make_op(Op::Le, {ir::make_op(Op::Add, {sq(x), sq(y)}), ir::make_const(1)}),
      ir::make_op(Op::Ge, {ir::make_op(Op::Add, {sq(x), sq(y)}), ir::make_const(2.25)})};
  const NonlinearResult r = solve_nonlinear(q, {});
  CHECK(r.status == NonlinearStatus::Empty);
  CHECK(r.boxes > 1);
  // an annulus 1 <= r^2 <= 2.25: a witness, checked
  q.predicates[0] =
      ir::make_op(Op::Le, {ir::make_op(Op::Add, {sq(x), sq(y)}), ir::make_const(2.25)});
  q.predicates[1] = ir::make_op(Op::Ge, {ir::make_op(Op::Add, {sq(x), sq(y)}), ir::make_const(1)});
  const NonlinearResult w = solve_nonlinear(q, {});
  REQUIRE(w.status == NonlinearStatus::Witness);
  const double r2 = w.point[0] * w.point[0] + w.point[1] * w.point[1];
  CHECK(r2 >= 1.0);
  CHECK(r2 <= 2.25);
}

TEST_CASE("Ipopt finds a point of a thin nonlinear set", "[nonlinear][ipopt]") {
  using ir::Op;
  // 1 <= x*y <= 1.000001 with x, y in [0.5, 2]: a thin band around a hyperbola
  const ir::Expr x = ir::make_var(0, {}), y = ir::make_var(1, {});
  const ir::Expr xy = ir::make_op(Op::Mul, {x, y});
  Cell cell;
  Atom lo;  // 1 - x*y <= 0
  lo.rel = Rel::Le;
  lo.f = ir::make_op(Op::Sub, {ir::make_const(1), xy});
  Atom hi;  // x*y - 1.000001 <= 0
  hi.rel = Rel::Le;
  hi.f = ir::make_op(Op::Sub, {xy, ir::make_const(1.000001)});
  cell.atoms = {lo, hi};
  const std::vector<ir::Interval> box{{0.5, 2}, {0.5, 2}};
  std::vector<double> p;
  REQUIRE(ipopt_find_point(cell, 2, 0, box, std::vector<double>{1.7, 1.7}, p));
  REQUIRE(p.size() == 2);
  CHECK(p[0] * p[1] >= 1.0);
  CHECK(p[0] * p[1] <= 1.000001);
}
