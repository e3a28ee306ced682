// Robot sweeps: `mmca sweep examples/stay/stay.mmca --axis run.*` runs the closed-loop Stay
// experiment per point. The physical expectation of the seed paper's Figures 6-7: without an
// estimator the arm compensates for where the base was one odometry age ago, so the peak
// deviation grows by the base speed times the added delay; an estimator that predicts the
// base pose removes most of it, whatever the delay.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "cli.hpp"

using mmca::simulation::test::run_mmca;
using mmca::simulation::test::slurp;
using mmca::simulation::test::TempDir;

TEST_CASE("robot sweep: deviation grows with odometry delay, the estimator removes it",
          "[simulation][sweep][robot]") {
  TempDir dir;
  const std::string base =
      "sweep examples/stay/stay.mmca -q --axis run.speed=0.2:0.2:1 "
      "--axis run.odometry_delay=0:0.2:2 --axis run.estimator=none,kalman -o ";
  const auto r =
      run_mmca(dir, base + "'" + dir / "j2.json" + "' --jobs 2 --plot '" + dir / "plot" + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(slurp(dir / "j2.json"));
  REQUIRE(j["runs"].size() == 4);  // delay 0, 0.2 (slow) x estimator none, kalman (fast)
  auto peak = [&](int k) { return j["runs"][k]["peak_deviation_mm"].get<double>(); };
  CHECK(j["runs"][0]["point"]["run.estimator"] == "none");
  CHECK(j["runs"][2]["point"]["run.odometry_delay"] == 0.2);
  const double none0 = peak(0), kalman0 = peak(1), none2 = peak(2), kalman2 = peak(3);
  // Lag: 0.2 m/s x 0.2 s = 40 mm more peak deviation (within 20 %).
  CHECK(none2 - none0 == Approx(40.0).epsilon(0.2));
  // The estimator: at least 5x less, and almost independent of the delay.
  CHECK(kalman0 < none0 / 5.0);
  CHECK(kalman2 < none2 / 5.0);
  CHECK(std::abs(kalman2 - kalman0) < 1.0);
  CHECK(j["summary"]["worst"]["index"] == 2);
  CHECK(j["summary"]["levels"]["run.estimator"]["none"]["worst_peak_mm"] == none2);
  const std::string svg = slurp(dir / "plot/deviation.svg");
  CHECK(svg.find("worst case") != std::string::npos);
  CHECK(svg.find("estimator = kalman") != std::string::npos);
  // Threads do not change the output.
  REQUIRE(run_mmca(dir, base + "'" + dir / "j1.json" + "' --jobs 1").exit_code == 0);
  CHECK(slurp(dir / "j1.json") == slurp(dir / "j2.json"));
}

TEST_CASE("robot sweep: bad robot axes exit 2 with the reason", "[simulation][sweep][robot]") {
  TempDir dir;
  auto r = run_mmca(dir, "sweep examples/stay/stay.mmca --axis run.estimator=none,magic");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("'magic' is not one of none, predict, kalman") != std::string::npos);
  r = run_mmca(dir, "sweep examples/stay/stay.mmca --axis run.warp=0:1:2");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("no robot axis 'run.warp'") != std::string::npos);
  r = run_mmca(dir, "sweep examples/stay/stay.mmca --axis run.speed=0:0.2:2");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("must be positive") != std::string::npos);
  r = run_mmca(dir,
               "sweep examples/simulation/oscillator.mmca --axis run.speed=0.1:0.2:2 "
               "--axis x=0:1:2");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("cannot be mixed") != std::string::npos);
}
