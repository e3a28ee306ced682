// Runtime monitors: a node invariant left at the analytically known time, a measured binding,
// atoms with inputs left out; verified reach bounds (a real reachability analysis' bounds contain
// the run, narrowed bounds are left at the analytic time, the horizon ends them, an unreachable
// node); swapped-in programs monitored with their own invariants and bounds.
#include <catch2/catch.hpp>

#include <cmath>

#include "alloc_counter.hpp"
#include "mmca/analysis/reach/reach.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/monitor.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

TEST_CASE("monitor: ex' = -ex from 0.3 leaves `ex >= 0.1` at t = ln 3", "[monitor]") {
  // ex(t) = 0.3 e^{-t} < 0.1  <=>  t > ln 3 = 1.0986 s: at 100 Hz the first instant that sees it
  // is 1.10 s (the monitor checks the state at each instant, language.md 5.6).
  auto p = decay_program(1.0, 0.3, 0.005);
  p->nodes[0].invariant = op(Op::And, {op(Op::Le, {var(0), num(0.5, Dim::length())}),
                                       op(Op::Ge, {var(0), num(0.1, Dim::length())})});
  FakeInterface iface;
  EngineOptions eo;
  eo.monitors = true;
  Engine engine(iface, eo);
  engine.add(p);
  const RunResult r = engine.run_for(5.0);
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == FaultKind::MonitorViolation);
  const double t_cross = std::log(3.0);
  CHECK(r.fault->t_s > t_cross - 0.011);
  CHECK(r.fault->t_s < t_cross + 0.011);
  CHECK_THAT(r.fault->message, Catch::Contains("node Servo") && Catch::Contains("ex >= 0.1") &&
                                   Catch::Contains("ex = 0.09") && Catch::Contains("bound 0.1"));
  CHECK(iface.stopped);  // the safe stop was taken

  // Without monitors the same program runs to End (the guard |ex| <= 0.005 at ln 60 = 4.09 s).
  FakeInterface iface2;
  Engine plain(iface2);
  plain.add(p);
  const RunResult r2 = plain.run_for(5.0);
  CHECK_FALSE(r2.fault.has_value());
  CHECK(r2.reason == StopReason::AllEnded);
}

TEST_CASE("monitor: a VAR named channel_i is the measured element", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  const int q = add_var(*p, "arm_2", Dim::angle());
  p->nodes[0].invariant = op(Op::Le, {var(q, Dim::angle()), num(0.5, Dim::angle())});
  FakeInterface iface;
  const Monitor m(*p, iface.info().sensors);
  REQUIRE(m.bindings() == std::vector<std::string>{"arm_2 <- arm[2]"});
  CHECK(m.monitored_atoms() == 1);

  iface.arm[2] = 0.7;  // the model's arm_2 stays 0: only the measurement can break the bound
  EngineOptions eo;
  eo.monitors = true;
  Engine engine(iface, eo);
  engine.add(p);
  const RunResult r = engine.run_for(1.0);
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == FaultKind::MonitorViolation);
  CHECK(r.fault->t_s == 0.0);
  CHECK_THAT(r.fault->message, Catch::Contains("arm_2 = 0.7") && Catch::Contains("bound 0.5"));
}

TEST_CASE("monitor: atoms over node inputs are not monitored, and say so", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  ir::Input in;
  in.name = "w";
  in.dim = Dim::length();
  in.range = {-1.0, 1.0};
  p->nodes[0].inputs.push_back(in);
  p->nodes[0].invariant =
      op(Op::And, {op(Op::Le, {ir::make_input(0, Dim::length()), num(2.0, Dim::length())}),
                   op(Op::Le, {var(0), num(1.0, Dim::length())})});
  FakeInterface iface;
  const Monitor m(*p, iface.info().sensors);
  CHECK(m.monitored_atoms() == 1);
  CHECK(m.skipped_atoms() == 1);
  State measured(iface.info().sensors);
  std::array<char, 256> msg{};
  const std::array<double, 1> x{0.5};
  CHECK(m.check(0, x, measured, msg));
  const std::array<double, 1> y{1.5};
  CHECK_FALSE(m.check(0, y, measured, msg));
  CHECK_THAT(std::string(msg.data()), Catch::Contains("ex <= 1"));
  CHECK(m.check(ir::kEndNode, y, measured, msg));  // End has no invariant
}

namespace {

// ex in [lo, hi] in node Servo, valid up to `horizon` s, at 100 Hz (the engine's default rate).
std::shared_ptr<const VerifiedBounds> servo_bounds(double lo, double hi, double horizon) {
  auto b = std::make_shared<VerifiedBounds>();
  b->horizon_s = horizon;
  b->rate_hz = 100.0;
  b->nodes.push_back({true, {{0, lo, hi}}});
  return b;
}

// An engine with the runtime monitors on, over a fake interface.
struct MonitoredEngine {
  FakeInterface iface;
  Engine engine{iface, [] {
                  EngineOptions eo;
                  eo.monitors = true;
                  return eo;
                }()};
  void add(std::shared_ptr<const ir::Program> p, std::shared_ptr<const VerifiedBounds> bounds) {
    AutomatonOptions ao;
    ao.verified_bounds = std::move(bounds);
    engine.add(std::move(p), ao);
  }
};

RunResult run_monitored(std::shared_ptr<const ir::Program> p,
                        std::shared_ptr<const VerifiedBounds> bounds, double duration = 5.0) {
  MonitoredEngine m;
  m.add(std::move(p), std::move(bounds));
  return m.engine.run_for(duration);
}

}  // namespace

TEST_CASE("monitor: the bounds of a real reach analysis contain the sampled run", "[monitor]") {
  // Reachability (zonotopes, sampled cycle at 100 Hz) and the engine (RK4 per cycle) are two
  // independent computations of the same semantics: the run must stay inside the flowpipe's
  // node bounds, and it ends at the first cycle where |ex| <= 0.005, i.e. after ln 60 = 4.094 s.
  auto p = decay_program(1.0, 0.3, 0.005);
  analysis::reach::ReachSettings rs;
  rs.rate_hz = 100.0;
  rs.horizon_s = 6.0;
  const auto r = analysis::reach::analyze(*p, rs);
  REQUIRE(r.complete);
  auto b = std::make_shared<VerifiedBounds>();
  b->horizon_s = r.horizon_s;
  b->rate_hz = r.rate_hz;
  const auto& box = r.nodes[0].box;
  REQUIRE_FALSE(box.is_empty());
  b->nodes.push_back({true, {{0, box.lo()[0], box.hi()[0]}}});
  CHECK(box.hi()[0] >= 0.3);
  CHECK(box.lo()[0] < 0.005);
  const RunResult run = run_monitored(p, b, 6.0);
  CHECK_FALSE(run.fault.has_value());
  CHECK(run.reason == StopReason::AllEnded);
  CHECK_THAT(run.t_end_s, Catch::Matchers::WithinAbs(std::log(60.0), 0.011));
}

TEST_CASE("monitor: narrowed bounds are left at the analytic time and end at the horizon",
          "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  // ex(t) = 0.3 e^{-t} leaves [0.1, 0.3] after ln 3 = 1.0986 s
  const RunResult r = run_monitored(p, servo_bounds(0.1, 0.3, 5.0));
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == FaultKind::MonitorViolation);
  CHECK_THAT(r.fault->t_s, Catch::Matchers::WithinAbs(std::log(3.0), 0.011));
  CHECK_THAT(r.fault->message, Catch::Contains("node Servo left its verified bounds") &&
                                   Catch::Contains("ex = 0.09") &&
                                   Catch::Contains("bound [0.1, 0.3]"));
  // Bounds proved only up to 1 s prove nothing at ln 3: the run goes on to End.
  const RunResult short_horizon = run_monitored(p, servo_bounds(0.1, 0.3, 1.0));
  CHECK_FALSE(short_horizon.fault.has_value());
  CHECK(short_horizon.reason == StopReason::AllEnded);
}

TEST_CASE("monitor: a node proved unreachable is a violation when entered", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  auto b = std::make_shared<VerifiedBounds>();
  b->horizon_s = 5.0;
  b->rate_hz = 100.0;
  b->nodes.push_back({false, {}});
  const RunResult r = run_monitored(p, b);
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->t_s == 0.0);
  CHECK_THAT(r.fault->message, Catch::Contains("proved unreachable"));
}

TEST_CASE("monitor: bounds that do not fit the program are refused", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  MonitoredEngine m;
  auto b = std::make_shared<VerifiedBounds>(*servo_bounds(0.1, 0.3, 5.0));
  b->nodes.push_back({true, {}});  // two nodes for a one-node program
  CHECK_THROWS_AS(m.add(p, b), BindError);
  b->nodes.pop_back();
  b->nodes[0].bounds[0] = {0, 0.3, 0.1};  // lo > hi
  CHECK_THROWS_WITH(m.add(p, b), Catch::Contains("lo <= hi"));
}

TEST_CASE("monitor: a swapped-in program is monitored with its own invariant and bounds",
          "[monitor]") {
  auto first = decay_program(1.0, 0.3, 0.005);  // no invariant: never a violation
  auto second = decay_program(1.0, 0.3, 0.005);
  MonitoredEngine m;
  m.add(first, servo_bounds(0.0, 0.3, 10.0));  // the first program's bounds: they hold
  REQUIRE_FALSE(m.engine.run_for(0.5).fault.has_value());
  // The second program's bounds: ex leaves [0.2, 0.3] ln 1.5 = 0.405 s after it starts.
  m.engine.swap_program(0, second, servo_bounds(0.2, 0.3, 10.0));
  const RunResult r = m.engine.run_for(2.0);
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == FaultKind::MonitorViolation);
  CHECK_THAT(r.fault->t_s, Catch::Matchers::WithinAbs(0.5 + std::log(1.5), 0.021));
  CHECK_THAT(r.fault->message, Catch::Contains("bound [0.2, 0.3]"));

  // Swapped in without bounds, its invariant still is checked (x <= 0.25 fails at once).
  auto third = decay_program(1.0, 0.3, 0.005);
  third->nodes[0].invariant = op(Op::Le, {var(0), num(0.25, Dim::length())});
  MonitoredEngine m2;
  m2.add(first, nullptr);
  REQUIRE_FALSE(m2.engine.run_for(0.5).fault.has_value());
  m2.engine.swap_program(0, third);
  const RunResult r2 = m2.engine.run_for(1.0);
  REQUIRE(r2.fault.has_value());
  CHECK_THAT(r2.fault->message, Catch::Contains("ex <= 0.25"));
}

TEST_CASE("monitor: checking invariants and verified bounds does not allocate", "[monitor]") {
  auto p = decay_program(1.0, 0.3, 0.005);
  p->nodes[0].invariant = op(Op::Le, {var(0), num(0.5, Dim::length())});
  FakeInterface iface;
  const auto bounds = servo_bounds(0.1, 0.3, 5.0);
  const Monitor m(*p, iface.info().sensors, bounds.get());
  CHECK(m.bounded_variables() == 1);
  State measured(iface.info().sensors);
  std::array<char, 256> msg{};
  std::array<double, 1> x{0.2};
  int held = 0;
  const long before = mmca::test::thread_allocation_count();
  for (int k = 0; k < 1000; ++k) {
    x[0] = 0.05 + 0.3 * (k % 10) / 10.0;  // in and out of [0.1, 0.3]
    held += m.check(0, x, measured, msg, 0.001 * k) ? 1 : 0;
  }
  CHECK(mmca::test::thread_allocation_count() - before == 0);
  CHECK(held == 700);  // x = 0.05, 0.08 and 0.32 leave [0.1, 0.3]
}
