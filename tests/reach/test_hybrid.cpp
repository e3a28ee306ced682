// The hybrid reachability against analytic trajectories (the oracle is independent of the
// analysis: closed-form solutions, piecewise-constant random inputs, the bounces at the cycle
// instants of docs/language.md §5.6). Every sample of every run must lie in a segment's box
// (variables and time). MMCA_REACH_RUNS sets the runs per model (default 1000; the issue's
// full harness is MMCA_REACH_RUNS=10000).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <random>

#include "mmca/analysis/reach/reach.hpp"
#include "mmca/compiler/compiler.hpp"

using namespace mmca;
using namespace mmca::analysis::reach;

namespace {

ir::Program compile(const std::string& text) {
  compiler::CompileResult r = compiler::compile_source("test.mmca", text);
  if (!r.program) {
    std::string msg;
    for (const auto& d : r.diagnostics) msg += d.message + "\n";
    FAIL("spec does not compile:\n" << msg);
  }
  return std::move(*r.program);
}

int runs() {
  const char* s = std::getenv("MMCA_REACH_RUNS");
  return s ? std::max(1, std::atoi(s)) : 1000;
}

const std::string kHeader =
    "INTERFACE Sim\n  CHANNEL s[1] : m RATE 1000 Hz;\nEND\nINTERFACE = Sim;\n";

// Segments bucketed by time for the membership test of samples.
struct Index {
  std::vector<std::vector<const Segment*>> buckets;
  double width = 0.01;
  int n = 0;
  Index(const ReachResult& r, int num_vars, double horizon) : n(num_vars) {
    buckets.resize(static_cast<std::size_t>(horizon / width) + 2);
    for (const Segment& s : r.segments) {
      const int a = std::max(0, static_cast<int>(s.box.lo()[n] / width));
      const int b =
          std::min(static_cast<int>(buckets.size()) - 1, static_cast<int>(s.box.hi()[n] / width));
      for (int k = a; k <= b; ++k) buckets[static_cast<std::size_t>(k)].push_back(&s);
    }
  }
  bool covers(double t, const std::vector<double>& x) const {
    const auto k = static_cast<std::size_t>(t / width);
    if (k >= buckets.size()) return false;
    for (const Segment* s : buckets[k]) {
      if (!(s->box.lo()[n] <= t && t <= s->box.hi()[n])) continue;
      bool in = true;
      for (int i = 0; i < n && in; ++i)
        in = s->box.lo()[i] <= x[static_cast<std::size_t>(i)] &&
             x[static_cast<std::size_t>(i)] <= s->box.hi()[i];
      if (in) return true;
    }
    return false;
  }
};

std::string state_text(double t, const std::vector<double>& x) {
  std::string s = "t = " + std::to_string(t) + ":";
  for (double v : x) s += " " + std::to_string(v);
  return s;
}

}  // namespace

TEST_CASE("1-D decay with a bounded input: every random run stays inside, bounds are tight",
          "[hybrid][harness]") {
  const ir::Program p = compile(kHeader + R"(INITNODE = A;
PRIMITIVE Decay
  PARAM k : 1/s = 1;
  VAR x : m;
  INPUT u : m/s IN [-0.1, 0.1];
  FLOW x' = -k*x + u;
END
BEGIN NAME = A; TYPE = Decay; END
VERIFY INIT x IN [1, 1.2]; HORIZON = 3 s; SAFE x <= 1.21 m; SAFE x >= 0.1 m; END
)");
  ReachSettings s;
  s.step_s = 0.005;
  const ReachResult r = analyze(p, s, true);
  REQUIRE(r.properties.size() == 2);
  CHECK(r.properties[0].verdict == Verdict::Safe);
  // the exact minimum over [0, 3]: 1 e^-3 - 0.1 (1 - e^-3) = 0.00506 < 0.1: violated
  CHECK(r.properties[1].verdict == Verdict::Unsafe);
  REQUIRE(r.properties[1].counterexample);
  CHECK(r.properties[1].counterexample->state[0] < 0.1);
  const double exact_lo = std::exp(-3.0) - 0.1 * (1 - std::exp(-3.0));
  CHECK(r.bounds.lo()[0] <= exact_lo);
  CHECK(r.bounds.lo()[0] >= exact_lo - 0.01);
  CHECK(r.bounds.hi()[0] <= 1.2 + 0.002);  // the exact maximum is x0 = 1.2 at t = 0
  const Index idx(r, 1, 3.0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 1);
  for (int run = 0; run < runs(); ++run) {
    double x = run % 2 ? 1.0 + 0.2 * U(rng) : (run % 4 == 0 ? 1.0 : 1.2);
    double t = 0;
    while (t < 2.999) {
      const double u = run % 3 == 0 ? (U(rng) < 0.5 ? -0.1 : 0.1) : -0.1 + 0.2 * U(rng);
      for (int k = 0; k < 10; ++k) {  // input held 0.1 s, sampled every 0.01 s
        x = u + (x - u) * std::exp(-0.01);
        t += 0.01;
        INFO("run " << run << " " << state_text(t, {x}));
        REQUIRE(idx.covers(std::min(t, 3.0), {x}));
      }
    }
  }
}

TEST_CASE("rotation: the reach set hugs the disc swept by the initial box", "[hybrid][harness]") {
  const ir::Program p = compile(kHeader + R"(INITNODE = A;
PRIMITIVE Rot
  PARAM w : 1/s = 1;
  VAR x : m;  VAR y : m;
  FLOW x' = w*y;  FLOW y' = -w*x;
END
BEGIN NAME = A; TYPE = Rot; END
VERIFY INIT x IN [0.9, 1.1]; INIT y IN [-0.1, 0.1]; HORIZON = 6.3 s; SAFE x <= 1.12 m; END
)");
  ReachSettings s;
  s.step_s = 0.01;
  const ReachResult r = analyze(p, s, true);
  // exact: the largest radius of the box is sqrt(1.1^2 + 0.1^2) = 1.10454
  const double rmax = std::hypot(1.1, 0.1);
  CHECK(r.bounds.hi()[0] >= rmax);
  CHECK(r.bounds.hi()[0] <= rmax + 0.01);
  CHECK(r.bounds.lo()[1] <= -rmax);
  CHECK(r.bounds.lo()[1] >= -rmax - 0.01);
  CHECK(r.properties[0].verdict == Verdict::Safe);
  const Index idx(r, 2, 6.3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(0, 1);
  for (int run = 0; run < runs(); ++run) {
    const double x0 = 0.9 + 0.2 * (run % 5 == 0 ? std::round(U(rng)) : U(rng));
    const double y0 = -0.1 + 0.2 * (run % 5 == 0 ? std::round(U(rng)) : U(rng));
    for (int k = 0; k <= 62; ++k) {
      const double t = 0.1 * k;
      const double x = x0 * std::cos(t) + y0 * std::sin(t),
                   y = -x0 * std::sin(t) + y0 * std::cos(t);
      INFO("run " << run << " " << state_text(t, {x, y}));
      REQUIRE(idx.covers(t, {x, y}));
    }
  }
}

namespace {

const std::string kBall = kHeader + R"(INITNODE = Fall;
PRIMITIVE Drop
  VAR x : m;  VAR v : m/s;
  FLOW x' = v;  FLOW v' = -9.81 m/s^2;
  EVENT Bounce WHEN x <= 0 m AND v < 0 m/s;
END
PRIMITIVE Ball
  VAR x : m;  VAR v : m/s;
  FLOW x' = v;  FLOW v' = -9.81 m/s^2;
  ENTRY v = -0.75 * v;
  EVENT Bounce WHEN x <= 0 m AND v < 0 m/s;
END
BEGIN NAME = Fall; TYPE = Drop; TRANSITION[Bounce] = Up; END
BEGIN NAME = Up; TYPE = Ball; TRANSITION[Bounce] = Up; END
)";

}  // namespace

TEST_CASE("bouncing ball: v < 10.7 is proved safe, every sampled run stays inside",
          "[hybrid][harness][ball]") {
  const ir::Program p = compile(kBall + R"(VERIFY INIT x IN [10, 10.2]; INIT v = 0; HORIZON = 4 s;
  SAFE "rebound": v < 10.7; REACH Up WITHIN 2 s; END
)");
  const ReachResult r = analyze(p, {}, true);
  REQUIRE(r.properties.size() == 2);
  INFO(r.properties[0].reason);
  CHECK(r.properties[0].verdict == Verdict::Safe);
  // first rebound 0.75 sqrt(2 g x0) <= 10.61 (plus one 1 ms cycle of fall): the bound is tight
  CHECK(r.bounds.hi()[1] >= 0.75 * std::sqrt(2 * 9.81 * 10.2));
  CHECK(r.bounds.hi()[1] < 10.7);
  INFO(r.properties[1].reason);
  CHECK(r.properties[1].verdict == Verdict::Reached);  // falls in sqrt(2 x0 / g) <= 1.442 s
  REQUIRE(r.properties[1].time);
  CHECK(*r.properties[1].time <= 2.0);
  CHECK(*r.properties[1].time >= std::sqrt(2 * 10.2 / 9.81));

  const Index idx(r, 2, 4.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  const double T = 0.001, g = 9.81;
  for (int run = 0; run < runs(); ++run) {
    double x = run % 3 == 0 ? (run % 2 ? 10.0 : 10.2) : 10.0 + 0.2 * U(rng), v = 0;
    long since_entry = 0;
    for (long k = 1; k <= 4000; ++k) {
      // the exact parabola over one cycle, then the guard at the cycle instant
      x += v * T - 0.5 * g * T * T;
      v -= g * T;
      ++since_entry;
      if (since_entry >= 1 && x <= 0 && v < 0 && k < 4000) {
        // event taken on this cycle: the node is entered, its flow runs over the next cycle
        v = -0.75 * v;
        since_entry = -1;  // no event on the cycle of entry
      }
      INFO("run " << run << " " << state_text(k * T, {x, v}));
      REQUIRE(idx.covers(k * T, {x, v}));
    }
  }
}

TEST_CASE(
    "bouncing ball: a violated bound is unsafe with a checked counterexample, an early "
    "deadline is unreached",
    "[hybrid][ball]") {
  const ir::Program p = compile(kBall + R"(VERIFY INIT x IN [10, 10.2]; INIT v = 0; HORIZON = 3 s;
  SAFE v < 10.5 m/s; REACH Up WITHIN 1 s; END
)");
  ReachSettings s;
  s.max_splits = 0;
  const ReachResult r = analyze(p, s);
  REQUIRE(r.properties.size() == 2);
  CHECK(r.properties[0].verdict == Verdict::Unsafe);
  REQUIRE(r.properties[0].counterexample);
  const Counterexample& c = *r.properties[0].counterexample;
  CHECK(c.state[1] >= 10.5);  // the predicate is false at the reported state
  CHECK(c.initial[0] >= 10.0);
  CHECK(c.initial[0] <= 10.2);
  CHECK(c.node == "Up");
  CHECK(c.time > 1.4);
  CHECK(r.properties[1].verdict == Verdict::Unreached);
  REQUIRE(r.properties[1].counterexample);
  CHECK(r.properties[1].counterexample->node == "Fall");
}

namespace {

// Van der Pol, mu = 1 (ARCH-COMP): x' = y, y' = (1 - x^2) y - x.
std::string vdp_spec(double x0, double x1, double y0, double y1) {
  return "INTERFACE Sim\n  CHANNEL s[1] : 1 RATE 100 Hz;\nEND\nINTERFACE = Sim;\nINITNODE = A;\n"
         "PRIMITIVE Osc\n  PARAM One : 1/s = 1;\n  VAR x : 1;  VAR y : 1;\n"
         "  FLOW x' = One*y;  FLOW y' = One*((1 - x^2)*y - x);\nEND\n"
         "BEGIN NAME = A; TYPE = Osc; END\nVERIFY INIT x IN [" +
         std::to_string(x0) + ", " + std::to_string(x1) + "]; INIT y IN [" + std::to_string(y0) +
         ", " + std::to_string(y1) + "]; HORIZON = 7 s; SAFE y < 2.75; END\n";
}

void vdp_rk4(double& x, double& y, double h) {
  auto f = [](double a, double b, double& da, double& db) {
    da = b;
    db = (1 - a * a) * b - a;
  };
  double k1x, k1y, k2x, k2y, k3x, k3y, k4x, k4y;
  f(x, y, k1x, k1y);
  f(x + 0.5 * h * k1x, y + 0.5 * h * k1y, k2x, k2y);
  f(x + 0.5 * h * k2x, y + 0.5 * h * k2y, k3x, k3y);
  f(x + h * k3x, y + h * k3y, k4x, k4y);
  x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
  y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
}

}  // namespace

TEST_CASE("Van der Pol: y < 2.75 is proved safe over 7 s, every sampled run stays inside",
          "[hybrid][harness][vdp]") {
  ReachSettings s;
  s.step_s = 0.005;
  const ReachResult whole = analyze(compile(vdp_spec(1.25, 1.55, 2.35, 2.45)), s);
  REQUIRE(whole.properties.size() == 1);
  INFO(whole.properties[0].reason);
  CHECK(whole.properties[0].verdict == Verdict::Safe);

  // the harness on a 4 x 2 grid of the initial box (each part's flowpipe kept): RK4 at 1e-4 s
  // (an independent integrator), sampled every 0.05 s
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  double ymax = -1e9, ybound = -1e9;
  const int per = std::max(1, runs() / 8);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 2; ++b) {
      const double x0 = 1.25 + 0.075 * a, y0 = 2.35 + 0.05 * b;
      const ReachResult r = analyze(compile(vdp_spec(x0, x0 + 0.075, y0, y0 + 0.05)), s, true);
      INFO("part x0 = " << x0 << ", y0 = " << y0);
      REQUIRE(r.complete);
      ybound = std::max(ybound, r.bounds.hi()[1]);
      const Index idx(r, 2, 7.0);
      for (int run = 0; run < per; ++run) {
        const bool corner = run % 5 == 0;
        double x = x0 + 0.075 * (corner ? std::round(U(rng)) : U(rng));
        double y = y0 + 0.05 * (corner ? std::round(U(rng)) : U(rng));
        for (int k = 0; k <= 70000; ++k) {
          if (k % 500 == 0) {
            const double t = 1e-4 * k;
            ymax = std::max(ymax, y);
            INFO("run " << run << " " << state_text(t, {x, y}));
            REQUIRE(idx.covers(t, {x, y}));
          }
          vdp_rk4(x, y, 1e-4);
        }
      }
    }
  // tightness: the bound is above every sampled run and below the property's 2.75
  CHECK(ybound >= ymax);
  CHECK(ybound < 2.75);
}

TEST_CASE("a range reset: the reach set is the projection times [lo, hi], by hand",
          "[hybrid][entry_range]") {
  // A: x from 0 at 1 m/s until x >= 1 (the 1 kHz instant t = 1 s, or one cycle later). B is
  // entered with x somewhere in [2, 3] and y := x + 1, so in B: y in [3, 4] (no flow), x falls
  // from at most 3 to 0 at 1 m/s, and End is reached by 1.001 + 3 + 0.001 s at the latest and
  // not before 1 + 3 s for the run entered at x = 3. y <= 3.9 fails only for runs the range allows
  // but the counterexample simulator (held value 1 clamped to 2: y = 3) does not take: unknown.
  const ir::Program p = compile(kHeader + R"(INITNODE = A;
PRIMITIVE Go
  VAR x : m;
  FLOW x' = 1 m/s;
  EVENT Next WHEN x >= 1 m;
END
PRIMITIVE Hold
  VAR x : m;
  VAR y : m;
  ENTRY x IN [2, 3];
  ENTRY y = x + 1 m;
  FLOW x' = -1 m/s;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
VERIFY INIT x = 0; INIT y = 0; HORIZON = 5 s;
  SAFE y <= 4.001 m; SAFE y <= 3.9 m; REACH End WITHIN 4.1 s; END
)");
  const ReachResult r = analyze(p);
  const Box& b = r.nodes[1].box;
  REQUIRE_FALSE(b.is_empty());
  CHECK_THAT(b.lo()[1],
             Catch::Matchers::WithinAbs(3.0, 1e-6));  // y = x + 1 over the fresh x in [2, 3]
  CHECK_THAT(b.hi()[1], Catch::Matchers::WithinAbs(4.0, 1e-6));
  CHECK_THAT(b.hi()[0],
             Catch::Matchers::WithinAbs(3.0, 1e-6));  // x's projection replaced by [2, 3]
  // x falls below 0: the set entered at [2, 3] flows on until its last part meets x <= 0, so the
  // part entered at 2 is carried 1 s further (a sound over-approximation), one cycle more
  CHECK(b.lo()[0] >= -1.0016);
  CHECK(b.lo()[0] <= -0.999);
  CHECK_THAT(r.nodes[0].box.hi()[1], Catch::Matchers::WithinAbs(0.0, 1e-9));  // y is 0 in A
  REQUIRE(r.properties.size() == 3);
  CHECK(r.properties[0].verdict == Verdict::Safe);
  INFO(r.properties[1].reason);
  CHECK(r.properties[1].verdict != Verdict::Safe);  // y = 4 is reachable (x entered at 3)
  INFO(r.properties[2].reason);
  CHECK(r.properties[2].verdict == Verdict::Reached);
  REQUIRE(r.properties[2].time);
  CHECK(*r.properties[2].time >= 4.0);
  CHECK(*r.properties[2].time <= 4.01);
}

TEST_CASE("a range reset whose bounds may cross is a possible fault stop, never reached",
          "[hybrid][entry_range]") {
  // B's range [y, 2] is empty where y > 2: the runtime faults there, so End is not proved.
  const auto spec = [](const std::string& y_init) {
    return kHeader + R"(INITNODE = A;
PRIMITIVE Go
  VAR x : m;
  VAR y : m;
  FLOW x' = 1 m/s;
  EVENT Next WHEN x >= 1 m;
END
PRIMITIVE Hold
  VAR x : m;
  VAR y : m;
  ENTRY x IN [y, 2];
  FLOW x' = -1 m/s;
  EVENT Done WHEN x <= 0 m;
END
BEGIN  NAME = A;  TYPE = Go;  TRANSITION[Next] = B;  END
BEGIN  NAME = B;  TYPE = Hold;  TRANSITION[Done] = End;  END
VERIFY INIT x = 0; INIT y IN )" +
           y_init + R"(; HORIZON = 5 s; REACH End WITHIN 4 s; END
)";
  };
  const ReachResult bad = analyze(compile(spec("[1, 3]")));
  REQUIRE(bad.properties.size() == 1);
  INFO(bad.properties[0].reason);
  CHECK(bad.properties[0].verdict != Verdict::Reached);
  CHECK_THAT(bad.properties[0].reason, Catch::Contains("B.(empty ENTRY range)"));
  // Near case: y in [1, 1.5] keeps the range non-empty; x enters in [1, 2], End by 1.001 + 2.
  const ReachResult good = analyze(compile(spec("[1, 1.5]")));
  INFO(good.properties[0].reason);
  CHECK(good.properties[0].verdict == Verdict::Reached);
}
