// Cross-check of the two analyses that read the same hybrid automaton: every state of every
// simulated run of a sweep lies inside the reachable set that analysis::reach computes from the
// same initial box, in the same node, in a flowpipe segment whose time interval covers the
// sample's time. Both sides use one semantics: continuous-time events (rate 0), or the runtime's
// sampled cycle at the interface's rate (the simulator's Options::cycle_s, reach's rate_hz).
#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "mmca/analysis/reach/reach.hpp"
#include "mmca/simulation/sweep.hpp"
#include "models.hpp"

using namespace mmca;
using simulation::test::TempDir;

namespace {

const char* kDecayBox = R"(
INITNODE = Decay;
PRIMITIVE Relax
  PARAM K : 1/s = 0.8;
  VAR x : m;
  VAR y : m;
  FLOW x' = -K * x + K * y;
  FLOW y' = -K * y;
  EVENT Done WHEN x <= 0.05;
END
BEGIN
  NAME = Decay;
  TYPE = Relax;
  TRANSITION[Done] = End;
END
VERIFY
  INIT x IN [1, 2];
  INIT y IN [-0.5, 0.5];
  HORIZON = 4 s;
END
)";

// Every sample of every sweep run inside a segment of its node covering its time. Returns the
// number of samples checked.
std::size_t check_inside(const std::string& path, bool sampled) {
  auto c = compiler::compile_file(path);
  REQUIRE(c.program);
  const ir::Program& p = *c.program;
  analysis::reach::ReachSettings rs;
  rs.rate_hz = sampled ? p.interface.max_rate_hz() : 0.0;
  rs.max_splits = 0;  // the segments are what is compared; no property needs proving here
  const auto reach = analysis::reach::analyze(p, rs, true);
  REQUIRE(!reach.segments.empty());
  simulation::SweepOptions so;
  so.sim.cycle_s = sampled ? simulation::runtime_period_s(p) : 0.0;
  const simulation::SweepRunner runner(path, {}, p, simulation::spec_axes(p, 5), so);
  const auto points = simulation::sample(runner.axes(), simulation::Sampling::Grid, 0);
  const auto nv = static_cast<Eigen::Index>(p.variables.size());
  const double tol = 1e-6;  // the simulator's error (rtol 1e-8) and the event location
  std::size_t checked = 0, outside = 0;
  std::string first_outside;
  for (const auto& point : points) {
    ir::Program q = runner.base_program();
    std::vector<double> x0;
    runner.instantiate(point, q, x0);
    simulation::Options o = runner.sim_options();
    o.trace = true;
    o.trace_dt_s = 0.05;  // the dense output on a grid (whatever the integrator's steps)
    simulation::Simulator sim(q, o);
    const auto r = sim.run(x0);
    const auto& tr = r.trace;
    for (std::size_t k = 0; k < tr.time.size(); ++k) {
      Eigen::VectorXd s(nv + 2);
      for (Eigen::Index v = 0; v < nv; ++v)
        s[v] = tr.x[k * static_cast<std::size_t>(nv) + static_cast<std::size_t>(v)];
      s[nv] = tr.time[k];
      s[nv + 1] = 1.0;
      bool inside = false;
      for (const auto& seg : reach.segments) {
        if (seg.node != tr.node[k]) continue;
        const Eigen::VectorXd margin = Eigen::VectorXd::Constant(nv + 2, tol);
        if (seg.box.enlarged(margin).contains(s)) {
          inside = true;
          break;
        }
      }
      if (!inside && first_outside.empty()) {
        std::ostringstream m;
        m << "point " << point[0] << ", t = " << tr.time[k] << ", state " << s.transpose();
        first_outside = m.str();
      }
      outside += inside ? 0 : 1;
      ++checked;
    }
  }
  INFO("first sample outside: " << first_outside);
  CHECK(outside == 0);
  return checked;
}

}  // namespace

TEST_CASE("every simulated run of a sweep lies inside the reach set: linear decay",
          "[simulation][reach]") {
  TempDir dir;
  std::ofstream(dir / "decay.mmca") << simulation::test::kHeader << kDecayBox;
  CHECK(check_inside(dir / "decay.mmca", false) > 100);
  CHECK(check_inside(dir / "decay.mmca", true) > 100);  // 100 Hz
}

TEST_CASE("every simulated run of a sweep lies inside the reach set: bouncing ball",
          "[simulation][reach]") {
  TempDir dir;
  // E = 0.7 from h in [0.8, 1.2]: two or three bounces within 1.5 s.
  std::ofstream(dir / "ball.mmca") << simulation::test::ball_spec(1.0, 1.5, 0.7, "IN [0.8, 1.2]");
  CHECK(check_inside(dir / "ball.mmca", false) > 100);
}

TEST_CASE("every simulated run of a sweep lies inside the reach set: the sampled ball",
          "[simulation][reach][sampled]") {
  TempDir dir;
  // At 100 Hz the floor is seen at the first instant below it; the reach set models that cycle.
  // One bounce (at 0.40 to 0.50 s) within 0.8 s.
  std::ofstream(dir / "ball.mmca") << simulation::test::ball_spec(1.0, 0.8, 0.7, "IN [0.8, 1.2]");
  CHECK(check_inside(dir / "ball.mmca", true) > 100);
}
