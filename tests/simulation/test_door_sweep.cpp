// door_verified.mmca's SWEEP over Pull.Speed, simulated with the models' inputs at 0 (the
// nominal of every rate set): the runs must go through Pull, and the sweep must then decide
// properties of Pull. The expectations come from the library's models
// (robots/lib/Puma560_XR4000.mmca), solved by hand, not from an earlier run:
//  - Visual_Servo, ENTRY ex, ey, ez IN [0, Max_Error = 0.8 m] (a run takes its held value, the
//    INIT grid point, clamped into the range: the grid lies inside it), then ex' = -Min_Approach
//    + wx (per axis, Min_Approach = 0.18 m/s): every axis shrinks at 0.18 m/s, so End_Position
//    (all three <= Tolerance = 0.005 m) holds from max(0, (max(ex, ey, ez) - 0.005) / 0.18) (at
//    the grid point 0, 0, 0 on entry; events are taken from the next cycle on); Out_Of_Reach (one
//    axis above e0 - 0.18 (t_node - 1 s), e0 = ex + ey + ez >= max) never holds on the way: the
//    largest axis stays 0.18 m below it.
//  - Grasp_Object, g' = 1/s from 0: Got_Grip (g >= 1) after 1 s.
//  - Follow_Arc, phi' = Speed from 0: Ready (phi >= 90 deg) after (pi/2) / Speed; Stalled (phi <
//    0.15 (t_node - 2 s)) never for Speed >= 0.2 rad/s > Min_Speed = 0.15 rad/s.
// Events fall on the 100 Hz cycle instants (one transition per cycle), so each of the three
// nodes ends up to one cycle after its analytic time.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "mmca/analysis/verify.hpp"
#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/verify_pass.hpp"
#include "verify_sweep.hpp"

using namespace mmca;
using analysis::PropertyStatus;
using simulation::test::TempDir;
using simulation::test::verify_with_sweep;

namespace {

const std::string kDoorVerified =
    std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door_verified.mmca";
constexpr double kCycle = 0.01;  // s: the interface's fastest channel, 100 Hz
const char* const kThroughPull =
    "Approach -[End_Position]-> Grasp -[Got_Grip]-> Pull -[Ready]-> End";

// End's analytic entry time from the sweep point (before the cycle rounding).
double end_time(const nlohmann::json& point) {
  const double largest =
      std::max({point["ex"].get<double>(), point["ey"].get<double>(), point["ez"].get<double>()});
  return std::max(0.0, (largest - 0.005) / 0.18) + 1.0 +
         (M_PI / 2) / point["Pull.Speed"].get<double>();
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("door_verified: every sweep run goes through Pull at the times the models give",
          "[simulation][verify][door]") {
  const auto r = verify_with_sweep(kDoorVerified);
  const auto& details = r.passes.back().result.details;
  // 9 Pull.Speed steps times 5 points (0, 0.2, 0.4, 0.6, 0.8 m) on each of the INIT ranges.
  REQUIRE(details["runs"].get<int>() == 9 * 5 * 5 * 5);
  const auto& paths = details["summary"]["paths"];
  INFO(paths.dump());
  REQUIRE(paths.size() == 1);
  CHECK(paths.value(kThroughPull, 0) == 1125);
  CHECK(details["summary"]["classes"]["converged"].get<int>() == 1125);
  for (const auto& p : r.properties) {
    INFO(p.text << ": " << p.reason);
    if (p.kind == analysis::PropertyKind::Sweep) CHECK(p.status == PropertyStatus::Passed);
    CHECK(p.status != PropertyStatus::Failed);
  }
}

TEST_CASE("door_verified: the sweep's end times follow Pull.Speed as the models give",
          "[simulation][verify][door]") {
  // The runs themselves, from mmca sweep -o (each run's point, path and End time).
  TempDir dir;
  const std::string out = dir / "sweep.json";
  const auto s = simulation::test::run_mmca(dir, "sweep " + kDoorVerified + " -o " + out);
  REQUIRE(s.exit_code == 0);
  CHECK(s.out.find(std::string("path: 1125 runs ") + kThroughPull) != std::string::npos);
  const auto doc = nlohmann::json::parse(read(out));
  REQUIRE(doc["runs"].size() == 1125);
  double slowest = 0.0;
  for (const auto& run : doc["runs"]) {
    INFO(run["point"].dump());
    CHECK(run["path"] == kThroughPull);
    const double t = run["t_end"].get<double>(), analytic = end_time(run["point"]);
    // each of the three nodes ends on the first cycle instant at or after its analytic time
    CHECK(t >= analytic - 1e-9);
    CHECK(t <= analytic + 3 * kCycle + 1e-9);
    slowest = std::max(slowest, t);
  }
  // The slowest: the largest error (0.8 m) at the slowest pull (0.2 rad/s), 13.27 s.
  CHECK_THAT(slowest,
             Catch::Matchers::WithinAbs((0.8 - 0.005) / 0.18 + 1.0 + M_PI / 2 / 0.2, 3 * kCycle));
}

TEST_CASE("door_verified: a REACH deadline Pull misses at 0.2 rad/s fails with the sweep point",
          "[simulation][verify][door]") {
  // REACH End WITHIN 11 s: End at (max - 0.005)/0.18 + 1 + (pi/2)/Speed (up to 3 cycles later),
  // which passes 11 s only at Speed = 0.2 rad/s ((pi/2)/0.2 = 7.854 s) with max(ex, ey, ez)
  // above 0.005 + 0.18 (11 - 8.854) = 0.391 m: every point of that step but the 2 x 2 x 2 with
  // every axis in {0, 0.2} m (End by 9.94 s + 3 cycles); the next value, 0.4 m, ends at 11.05 s.
  // At 0.3 rad/s the slowest point (0.8 m) ends at 10.65 s + 3 cycles < 11 s. Before Pull was
  // reached (every run ending in Out_Of_Reach by 4.34 s) this passed in every run.
  TempDir dir;
  std::string spec = read(kDoorVerified);
  const std::string from = "REACH End WITHIN 75 s;";
  REQUIRE(spec.find(from) != std::string::npos);
  spec.replace(spec.find(from), from.size(), "REACH End WITHIN 11 s;");
  const std::string path = dir / "door_11s.mmca";
  std::ofstream(path) << spec;
  const auto r = verify_with_sweep(path);
  const auto& reach = r.properties[1];
  INFO(reach.reason);
  REQUIRE(reach.kind == analysis::PropertyKind::Reach);
  REQUIRE(reach.status == PropertyStatus::Failed);
  CHECK(reach.decided_by == "simulation");
  CHECK(reach.node == "Pull");  // still pulling at the deadline
  CHECK(reach.reason.find("Pull.Speed = 0.2") != std::string::npos);
  const auto& details = r.passes.back().result.details;
  const auto& miss = details["summary"]["reach"][0];
  CHECK(miss["missed_runs"].get<int>() == 125 - 8);
  // The counterexample's trajectory is the models' run: phi = 0.2 rad/s (t_node in Pull) at
  // the deadline, below 90 deg.
  REQUIRE_FALSE(details["counterexamples"].empty());
  const auto& cx = details["counterexamples"][0];
  CHECK_THAT(cx["point"]["Pull.Speed"].get<double>(), Catch::Matchers::WithinAbs(0.2, 1e-12));
  const auto& last = cx["trajectory"].back();
  CHECK(last["node"] == "Pull");
  const double t_pull = end_time(cx["point"]) - M_PI / 2 / 0.2;  // Pull's entry, analytic
  CHECK_THAT(
      last["state"]["phi"].get<double>(),
      Catch::Matchers::WithinAbs(0.2 * (last["t"].get<double>() - t_pull), 0.2 * 2 * kCycle));
  CHECK(last["state"]["phi"].get<double>() < M_PI / 2);
}
