// The simulation pass of `mmca verify`: counterexamples to SAFE and REACH from the spec's sweep,
// checked against the analytic solution of the model (x' = -K x: x(t) = x0 exp(-K t)), and the
// SWEEP lines decided by the run classes; a sweep never marks SAFE or REACH passed.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "mmca/analysis/verify.hpp"
#include "mmca/simulation/verify_pass.hpp"
#include "models.hpp"
#include "verify_sweep.hpp"

using namespace mmca;
using analysis::PropertyKind;
using analysis::PropertyStatus;
using simulation::test::run_mmca;
using simulation::test::TempDir;
using simulation::test::verify_with_sweep;

namespace {

double witness(const analysis::PropertyOutcome& p, const std::string& name) {
  for (const auto& w : p.witness)
    if (w.name == name) return w.value;
  FAIL("no witness value " << name);
  return NAN;
}

}  // namespace

TEST_CASE("verify sweep: SAFE and REACH counterexamples agree with x0 exp(-K t)",
          "[simulation][verify]") {
  TempDir dir;
  // x' = -K x from x0 = 2 until x <= 0.1 (End at ln(20)/K); K swept over [0.1, 1.5].
  std::ofstream(dir / "decay.mmca") << simulation::test::decay_spec(
      " IN [0.05, 2]",
      "  SAFE \"stays above half a metre\": x >= 0.5 m;\n  REACH End WITHIN 5 s;\n"
      "  SWEEP Decay.K IN [0.1, 1.5] STEPS 3;");
  const auto r = verify_with_sweep(dir / "decay.mmca");
  REQUIRE(r.properties.size() == 3);
  const auto& safe = r.properties[0];
  INFO(safe.reason);
  REQUIRE(safe.status == PropertyStatus::Failed);
  CHECK(safe.decided_by == "simulation");
  CHECK(safe.node == "Decay");
  // Every K leaves x >= 0.5 at ln(4)/K; the witness is a state past that crossing.
  const double x = witness(safe, "x");
  CHECK(x < 0.5);
  CHECK(x > 0.1 - 1e-6);  // still before Done (x <= 0.1)
  // REACH End WITHIN 5 s: K = 0.1 ends at ln(20)/0.1 = 30 s. At the deadline x = 2 exp(-0.5).
  const auto& reach = r.properties[1];
  INFO(reach.reason);
  REQUIRE(reach.status == PropertyStatus::Failed);
  CHECK(reach.reason.find("Decay.K = 0.1") != std::string::npos);
  CHECK(witness(reach, "x") == Approx(2.0 * std::exp(-0.1 * 5.0)).epsilon(0.02));
  // SWEEP: K = 0.1 is still decaying at the horizon (x = 2 exp(-1)): drifting, not settled, so
  // no verdict; the other points converge.
  const auto& sweep = r.properties[2];
  INFO(sweep.reason);
  CHECK(sweep.status == PropertyStatus::NotChecked);
  CHECK(sweep.reason.find("drifting") != std::string::npos);
  // The trajectory of the SAFE counterexample ends at the witness and follows the solution.
  const auto& details = r.passes.back().result.details;
  REQUIRE(details["counterexamples"].size() == 2);
  const auto& cx = details["counterexamples"][0];
  const double k = cx["point"]["Decay.K"].get<double>();
  for (const auto& row : cx["trajectory"])
    CHECK(row["state"]["x"].get<double>() ==
          Approx(2.0 * std::exp(-k * row["t"].get<double>())).epsilon(1e-5));
  CHECK(cx["trajectory"].back()["state"]["x"].get<double>() == x);
}

TEST_CASE("verify sweep: the sampled ball falls through the floor tolerance and its SWEEP passes",
          "[simulation][verify]") {
  // Sampled at 100 Hz (the interface's rate) the ball is seen at the floor only at the first
  // instant after the impact at sqrt(2 h0 / G): up to 10 ms later, when it is already up to
  // G t 0.01 s (4 cm for h0 = 1 m) below h = 0, past the 1 mm of SAFE. The reach analysis reports
  // the same (analysis.md, "Reachability").
  const auto r =
      verify_with_sweep(std::string(MMCA_SOURCE_DIR) + "/examples/simulation/bouncing_ball.mmca");
  REQUIRE(r.properties.size() == 3);
  for (const auto& p : r.properties) INFO(p.text << ": " << p.reason);
  const auto& safe = r.properties[0];
  CHECK(safe.status == PropertyStatus::Failed);
  const double h = witness(safe, "h");
  CHECK(h < -0.001);
  CHECK(h > -9.81 * std::sqrt(2.0 * 1.5 / 9.81) * 0.01 - 1e-6);  // one cycle of the fastest fall
  CHECK(r.properties[1].status == PropertyStatus::NotChecked);   // REACH: reached in every run
  CHECK(r.properties[2].kind == PropertyKind::Sweep);
  CHECK(r.properties[2].status == PropertyStatus::Passed);
  CHECK(r.properties[2].decided_by == "simulation");
}

TEST_CASE("mmca verify: the oscillator's SWEEP fails at a point that diverges",
          "[simulation][verify][cli]") {
  TempDir dir;
  const auto r = run_mmca(dir, "verify examples/simulation/oscillator.mmca --format json");
  CHECK(r.exit_code == 1);
  const auto j = nlohmann::json::parse(r.out);
  bool sweep_failed = false, safe_failed = false;
  for (const auto& p : j["properties"]) {
    if (p["property"] == "SWEEP" && p["status"] == "failed") {
      sweep_failed = p["decided_by"] == "simulation";
      // C = -0.3 spirals out past the invariant |x| <= 10
      CHECK(p["reason"].get<std::string>().find("Swing.C = -0.3") != std::string::npos);
      CHECK(p["reason"].get<std::string>().find("invariant_violation") != std::string::npos);
    }
    if (p["property"] == "SAFE" && p["status"] == "failed") safe_failed = true;
  }
  CHECK(sweep_failed);
  CHECK(safe_failed);  // |x| <= 5 is left on the way out
}
