// The model variables in `mmca run`'s trace and plots against an analytic run (x' = -k x), and
// the report's sweep map and flowpipe polygons from real `mmca sweep` / `mmca reach` output,
// checked against the documents themselves and against simulated trajectories.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/report/page.hpp"
#include "support.hpp"

namespace {

const std::string kExamples = std::string(MMCA_SOURCE_DIR) + "/examples/simulation/";

// x' = -K x from x0 = 2 m until x <= 0.25 m, then held: the crossing is at ln(8) / K.
const char* kDecay = R"(INTERFACE = Puma560_XR4000;
INITNODE = Fall;
PRIMITIVE Decay
  PARAM K : 1/s IN [0.01, 10] = 0.5;
  VAR x : m;
  FLOW x' = -K * x;
  EVENT Low WHEN x <= 0.25;
END
PRIMITIVE Hold
  VAR x : m;
  FLOW x' = 0;
END
BEGIN
  NAME = Fall;
  TYPE = Decay;
  TRANSITION[Low] = Rest;
END
BEGIN
  NAME = Rest;
  TYPE = Hold;
END
)";

// The Gantt bars of a plot: (node, data-t0, data-t1).
struct Bar {
  std::string node;
  double t0, t1;
};
std::vector<Bar> bars(const std::string& svg) {
  std::vector<Bar> out;
  const std::regex re(R"lit(data-name="([^"]*)"[^>]*data-t0="([^"]*)" data-t1="([^"]*)")lit");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back({(*it)[1], std::stod((*it)[2]), std::stod((*it)[3])});
  return out;
}

// Point in a convex polygon (either orientation), with a tolerance in the cross products.
bool inside(const std::vector<std::pair<double, double>>& p, double x, double y, double eps) {
  int sign = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto [ax, ay] = p[k];
    const auto [bx, by] = p[(k + 1) % p.size()];
    const double c = (bx - ax) * (y - ay) - (by - ay) * (x - ax);
    const double scale = std::hypot(bx - ax, by - ay);
    if (std::abs(c) <= eps * std::max(scale, 1e-300)) continue;
    const int s = c > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("mmca run --trace records model variables: x' = -k x against exp(-k t)",
          "[report][trace]") {
  const mmca::test::TempDir tmp("report-decay");
  const auto& dir = tmp.path();
  const auto spec = dir / "decay.mmca", csv = dir / "t.csv", plots = dir / "p";
  std::ofstream(spec) << kDecay;
  const auto r = rt::sh(rt::mmca("run " + spec.string() + " --init x=2 --duration 6 --trace " +
                                 csv.string() + " --plot " + plots.string()));
  REQUIRE(r.code == 0);
  const mmca::report::Trace tr = mmca::report::parse_trace_csv(rt::slurp(csv));
  const int ct = tr.column("t"), cx = tr.column("model.x");
  REQUIRE(cx >= 0);
  CHECK(tr.column("model.t_node") < 0);  // the built-in clock is not a traced state
  const double k = 0.5, dt = 0.01;       // the spec's K; 100 Hz (the interface's rate)
  double first_rest = -1, worst = 0;
  for (std::size_t i = 0; i < tr.values.size(); ++i) {
    const double t = tr.values[i][static_cast<std::size_t>(ct)];
    const double x = tr.values[i][static_cast<std::size_t>(cx)];
    if (tr.node[i] == "Rest") {
      if (first_rest < 0) first_rest = t;
      continue;
    }
    // A cycle record holds the state at the end of its step: x(t + dt).
    worst = std::max(worst, std::abs(x - 2.0 * std::exp(-k * (t + dt))));
  }
  INFO("largest |x - 2 exp(-k (t + dt))| = " << worst);
  CHECK(worst < 1e-8);  // the CSV's 9 significant digits; RK4's own error is far below
  // The guard is seen at the first cycle after x(t) <= 0.25: t* = ln 8 / k rounded up.
  const double expected = std::ceil(std::log(8.0) / k / dt) * dt;
  CHECK_THAT(first_rest, Catch::Matchers::WithinAbs(expected, 1e-9));
  // The node time line's bars switch where the trace does.
  const auto b = bars(rt::slurp(plots / "nodes.svg"));
  REQUIRE(b.size() == 2);
  CHECK(b[0].node == "Fall");
  CHECK_THAT(b[0].t0, Catch::Matchers::WithinAbs(0.0, 1e-12));
  CHECK_THAT(b[0].t1, Catch::Matchers::WithinAbs(first_rest, 1e-9));
  CHECK(b[1].node == "Rest");
  CHECK_THAT(b[1].t0, Catch::Matchers::WithinAbs(first_rest, 1e-9));
  CHECK_THAT(b[1].t1,
             Catch::Matchers::WithinAbs(tr.values.back()[static_cast<std::size_t>(ct)], 1e-9));
  const std::string model = rt::slurp(plots / "model.svg");
  CHECK(model.find("data-name=\"x (m)\"") != std::string::npos);
}

TEST_CASE("mmca report --from a real mmca sweep: one cell per grid point in its class",
          "[report][sweep]") {
  const mmca::test::TempDir tmp("report-sweep");
  const auto& dir = tmp.path();
  const auto json = dir / "sweep.json", page = dir / "r.html";
  REQUIRE(rt::sh(rt::mmca("sweep " + kExamples +
                          "oscillator.mmca --axis Swing.C=-0.3:1:6 --axis Swing.K=0.5:4:4 -q "
                          "--format json > " +
                          json.string()))
              .code == 0);
  const auto doc = nlohmann::json::parse(rt::slurp(json));
  REQUIRE(doc["runs"].size() == 24);
  REQUIRE(rt::sh(rt::mmca("report " + kExamples + "oscillator.mmca -o " + page.string() +
                          " --from " + json.string()))
              .code == 0);
  const std::string html = rt::slurp(page);
  // The default run fails on this spec's interface (Sim has no runtime backend): a note.
  CHECK(html.find("run not computed: `mmca run` exit 1: mmca run: error: no interface") !=
        std::string::npos);
  // Every run is one cell whose hover names the run's point (4 digits) and class.
  const std::regex cell("<rect class=\"heat-cell\"[^>]*><title>([^<]*)</title>");
  std::vector<std::string> titles;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator();
       ++it)
    titles.push_back((*it)[1]);
  REQUIRE(titles.size() == 24);
  for (const auto& run : doc["runs"]) {
    char want[160];
    std::snprintf(want, sizeof want, "%.4g, %.4g: %s", run["point"]["Swing.C"].get<double>(),
                  run["point"]["Swing.K"].get<double>(), run["class"].get<std::string>().c_str());
    INFO(want);
    CHECK(std::count(titles.begin(), titles.end(), std::string(want)) == 1);
  }
}

TEST_CASE("mmca reach projections: filled polygons that contain a simulated run",
          "[report][reach]") {
  const mmca::test::TempDir tmp("report-reach");
  const auto& dir = tmp.path();
  const auto json = dir / "reach.json", csv = dir / "sim.csv", page = dir / "r.html";
  // The damped oscillator: one node, no jump, so the flowpipe covers (t, x) to the horizon.
  const std::string spec = kExamples + "oscillator.mmca";
  REQUIRE(rt::sh(rt::mmca("reach " + spec + " --format json > " + json.string())).code == 0);
  REQUIRE(rt::sh(rt::mmca("simulate " + spec + " --trace " + csv.string())).code == 0);
  const auto doc = nlohmann::json::parse(rt::slurp(json));
  REQUIRE(doc["stats"]["complete"] == true);
  REQUIRE(doc["projections"].size() == 1);
  const auto& pr = doc["projections"][0];
  REQUIRE(pr["x"] == "t");
  REQUIRE(pr["y"] == "x");
  CHECK(pr["y_unit"] == "m");
  std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> polys;
  for (const auto& p : pr["polygons"]) {
    std::vector<std::pair<double, double>> pts;
    for (const auto& q : p["points"]) pts.emplace_back(q[0].get<double>(), q[1].get<double>());
    polys.emplace_back(p["node"].get<std::string>(), std::move(pts));
  }
  // The simulation starts inside INIT (its midpoint): each of its samples up to the horizon
  // lies in a polygon of its node (the polygons over-approximate every run from INIT), and the
  // same samples moved by 0.5 m mostly do not (the check can fail).
  const mmca::report::Trace tr = mmca::report::parse_trace_csv(rt::slurp(csv));
  const int ct = tr.column("t"), cx = tr.column("x");
  std::size_t outside = 0, moved_outside = 0, checked = 0;
  for (std::size_t i = 0; i < tr.values.size(); ++i) {
    const double t = tr.values[i][static_cast<std::size_t>(ct)];
    const double x = tr.values[i][static_cast<std::size_t>(cx)];
    if (t > doc["settings"]["horizon"].get<double>()) break;
    ++checked;
    auto covered = [&](double y) {
      return std::any_of(polys.begin(), polys.end(), [&](const auto& p) {
        return p.first == tr.node[i] && inside(p.second, t, y, 1e-9);
      });
    };
    outside += covered(x) ? 0 : 1;
    moved_outside += covered(x + 0.5) ? 0 : 1;
  }
  INFO(outside << " of " << checked << " simulated samples outside the projections");
  CHECK(checked > 100);
  CHECK(outside == 0);
  CHECK(moved_outside > checked / 2);
  // The report draws each of them, with the honest caption, and no box hulls.
  REQUIRE(rt::sh(rt::mmca("report " + spec + " -o " + page.string() + " --from " + json.string()))
              .code == 0);
  const std::string html = rt::slurp(page);
  const std::regex poly(R"(<polygon class="polygon" data-name="Swing")");
  const auto drawn = static_cast<std::size_t>(
      std::distance(std::sregex_iterator(html.begin(), html.end(), poly), std::sregex_iterator()));
  CHECK(drawn == polys.size());
  CHECK(html.find("an over-approximation") != std::string::npos);
  CHECK(html.find("Reach set per node: box hull") == std::string::npos);
}
