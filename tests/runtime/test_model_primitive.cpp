// The generic model primitive against analytic solutions: exponential decay, linear growth,
// guard-crossing times of a sampled runtime, ENTRY resets in the pre-state, held inputs.
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/model_primitive.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

namespace {
BindContext bind_ctx(const ir::Program& p, int node, std::vector<double>& x, double dt, int sub) {
  const InterfaceInfo* none = nullptr;
  (void)none;
  return BindContext{p, node, {}, {}, std::span<double>(x), dt, sub, nullptr};
}

/// First cycle index j >= 1 at which the sampled guard holds for a monotone quantity that
/// reaches the threshold at t*: j = ceil(t* / dt).
double sampled_crossing(double t_star, double dt) {
  return std::ceil(t_star / dt) * dt;
}

struct Transition {
  int from, event, to;
  double t;
};

std::vector<Transition> run_and_collect(Engine& e, double duration) {
  std::vector<Transition> out;
  e.set_trace_sink([&](const TraceRecord& r) {
    if (r.kind == TraceKind::Transition || r.kind == TraceKind::End) {
      out.push_back({r.node, r.event, r.target, static_cast<double>(r.t_ns) * 1e-9});
    }
  });
  e.run_for(duration);
  return out;
}
}  // namespace

TEST_CASE("model primitive: ex' = -k ex integrates to x0 exp(-k t)", "[model]") {
  auto p = decay_program(2.0, 0.3, 1e-9);
  std::vector<double> x = {0.3};
  ModelPrimitive m(bind_ctx(*p, 0, x, 0.01, 4));
  Context ctx;
  ctx.dt = 0.01;
  State d;
  m.enter(ctx);
  for (int i = 0; i < 100; ++i) m.desired_state(ctx, d);
  // RK4 with h = 2.5 ms: local error ~ (k h)^5 / 120, far below 1e-10 relative.
  CHECK(x[0] == Approx(0.3 * std::exp(-2.0)).epsilon(1e-10));
  for (int i = 0; i < 200; ++i) m.desired_state(ctx, d);
  CHECK(x[0] == Approx(0.3 * std::exp(-6.0)).epsilon(1e-9));
}

TEST_CASE("model primitive: the guard fires at the first cycle after the analytic crossing",
          "[model]") {
  // ex(t) = 0.3 exp(-2 t) reaches 0.005 at t* = ln(60) / 2 = 2.0472 s; sampled at 100 Hz the
  // event is seen at ceil(t* / 0.01) * 0.01 = 2.05 s.
  auto p = decay_program(2.0, 0.3, 0.005);
  FakeInterface iface;
  Engine e(iface);
  PrimitiveRegistry none;
  e.add(p, {}, none);
  auto tr = run_and_collect(e, 10.0);
  REQUIRE(tr.size() == 1);
  CHECK(tr[0].to == ir::kEndNode);
  CHECK_THAT(tr[0].t,
             Catch::Matchers::WithinAbs(sampled_crossing(std::log(60.0) / 2.0, 0.01), 1e-9));
  const auto st = e.status(0);
  CHECK(st.ended);
  CHECK(st.node_name == "End");
  CHECK(st.last_event_name == "Done");
}

TEST_CASE("model primitive: the door automaton runs to End at the analytic times", "[model]") {
  DoorNumbers d;
  d.close_rate = 0.7;  // 1 / 0.7 = 1.4286 s: away from a sampling instant
  auto p = door_program(d);
  FakeInterface iface;
  Engine e(iface);
  PrimitiveRegistry none;
  e.add(p, {}, none);
  auto tr = run_and_collect(e, 20.0);
  REQUIRE(tr.size() == 3);
  const double t_grasp = sampled_crossing(std::log(d.ex0 / d.tol) / d.gain, 0.01);
  const double t_pull = t_grasp + sampled_crossing(1.0 / d.close_rate, 0.01);
  const double t_end = t_pull + sampled_crossing(d.angle / d.speed, 0.01);
  CHECK(tr[0].from == 0);
  CHECK(tr[0].to == 1);
  CHECK_THAT(tr[0].t, Catch::Matchers::WithinAbs(t_grasp, 1e-9));
  CHECK(tr[1].from == 1);
  CHECK(tr[1].event == 0);
  CHECK(tr[1].to == 2);
  CHECK_THAT(tr[1].t, Catch::Matchers::WithinAbs(t_pull, 1e-9));
  CHECK(tr[2].to == ir::kEndNode);
  CHECK_THAT(tr[2].t, Catch::Matchers::WithinAbs(t_end, 1e-9));
  CHECK_THAT(tr[2].t, Catch::Matchers::WithinAbs(6.63, 1e-9));
}

TEST_CASE("model primitive: rate and substeps change the sampling, not the solution", "[model]") {
  // phi' = 0.5 to pi/2 at 1 kHz: the crossing is seen at ceil(pi / 0.001) ms.
  DoorNumbers d;
  d.close_rate = 0.7;
  auto p = door_program(d);
  FakeInterface iface;
  Engine e(iface);
  PrimitiveRegistry none;
  AutomatonOptions o;
  o.rate_hz = 1000.0;
  o.model_substeps = 1;
  e.add(p, o, none);
  auto tr = run_and_collect(e, 20.0);
  REQUIRE(tr.size() == 3);
  const double t_grasp = sampled_crossing(std::log(d.ex0 / d.tol) / d.gain, 0.001);
  // One RK4 step per ms on exp(-2t): relative error ~ 1e-14; the crossing is not near a sample.
  CHECK_THAT(tr[0].t, Catch::Matchers::WithinAbs(t_grasp, 1e-9));
  CHECK_THAT(tr[2].t - tr[1].t,
             Catch::Matchers::WithinAbs(sampled_crossing(d.angle / d.speed, 0.001), 1e-9));
}

TEST_CASE("model primitive: ENTRY resets see the pre-state, inputs are held", "[model]") {
  auto p = std::make_shared<ir::Program>(skeleton());
  const int t = add_type(*p, "Twin", {}, true);
  const int a = add_var(*p, "a", ir::Dim::length());
  const int b = add_var(*p, "b", ir::Dim::length());
  auto& n = add_node(*p, "N", t);
  ir::Input in;
  in.name = "w";
  in.dim = ir::Dim::length() / ir::Dim::time();
  in.range = {0.1, 0.2};  // 0 is outside: held at the midpoint 0.15
  n.inputs.push_back(in);
  add_reset(n, a, op(Op::Add, {var(a), num(1.0, ir::Dim::length())}));
  add_reset(n, b, var(a));  // pre-state a, not the reset one
  add_flow(n, b, ir::make_input(0, in.dim));
  p->initial_node = 0;
  std::vector<double> x = {2.0, 0.0};
  ModelPrimitive m(bind_ctx(*p, 0, x, 0.01, 4));
  Context ctx;
  ctx.dt = 0.5;
  State d;
  m.enter(ctx);
  CHECK(x[0] == 3.0);
  CHECK(x[1] == 2.0);
  m.desired_state(ctx, d);
  CHECK(x[0] == 3.0);  // no flow: keeps its value
  CHECK(x[1] == Approx(2.0 + 0.15 * 0.5).epsilon(1e-14));
  CHECK_THAT(m.inputs()[0], Catch::Matchers::WithinRel(0.15, 1e-12));
  CHECK(m.jump(ctx) == kNoEvent);
}

TEST_CASE("model primitive: a type without a model and without C++ cannot be bound", "[model]") {
  auto p = single_node_program("Nothing", {"Done"});
  FakeInterface iface;
  Engine e(iface);
  PrimitiveRegistry none;
  try {
    e.add(p, {}, none);
    FAIL("expected BindError");
  } catch (const BindError& err) {
    CHECK_THAT(err.what(), Catch::Contains("no registered C++ implementation and no model"));
    CHECK_THAT(err.what(), Catch::Contains("Nothing"));
  }
}
