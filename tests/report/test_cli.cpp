// `mmca report` end to end on the door sample (graph ids and source links, verify computed,
// the run read back with --from), its errors (nothing written), and headless Chromium
// rendering the page: the DOM has the graph's nodes, the findings and the plots.
#include <catch2/catch.hpp>

#include "support.hpp"

namespace {

const std::string kDoor =
    std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door_verified.mmca";

}  // namespace

TEST_CASE("mmca report on the door sample: graph linked to the source - findings - verdicts",
          "[report][cli]") {
  const mmca::test::TempDir tmp("report-door");
  const auto& dir = tmp.path();
  const auto page = dir / "report.html";
  const auto r = rt::sh(rt::mmca("report " + kDoor + " -o " + page.string()));
  REQUIRE(r.code == 0);
  const std::string html = rt::slurp(page);
  for (const char* n : {"Approach", "Grasp", "Pull", "End"})  // Graphviz writes "-" as &#45;
    CHECK(html.find(std::string("id=\"node&#45;") + n + "\"") != std::string::npos);
  // Approach's BEGIN is line 3 of the spec: its box links to that line of the listing.
  CHECK(html.find("xlink:href=\"#src-0-3\"") != std::string::npos);
  CHECK(html.find("id=\"src-0-3\"") != std::string::npos);
  CHECK(html.find("data-kind=\"zeno\"") != std::string::npos);
  CHECK(html.find("<span class=\"verdict passed\">passed</span>") != std::string::npos);
  CHECK(html.find("verify computed by `mmca verify` (exit 0)") != std::string::npos);
  // The plain command runs the spec too (simulated time): the node time line and the model
  // variables the door primitives expose, beside the robot's plots.
  CHECK(html.find("run computed by `mmca run` (exit 0)") != std::string::npos);
  CHECK(html.find(">Active node<") != std::string::npos);
  CHECK(html.find("data-name=\"model.g\"") != std::string::npos);
  CHECK(html.find(">Joint angles<") != std::string::npos);
  CHECK(html.find("mmca reach " + kDoor + " --format json") != std::string::npos);
  CHECK(html.find(" src=") == std::string::npos);
  CHECK(html.find("href=\"http") == std::string::npos);
}

TEST_CASE("mmca report --from a run's JSON and trace: the time line", "[report][cli]") {
  const mmca::test::TempDir tmp("report-from");
  const auto& dir = tmp.path();
  const auto run = dir / "run.json", trace = dir / "trace.csv", page = dir / "r.html";
  REQUIRE(rt::sh(rt::mmca("run " + kDoor + " --world none --format json --trace " + trace.string() +
                          " > " + run.string()))
              .code == 0);
  const auto r = rt::sh(rt::mmca("report " + kDoor + " -o " + page.string() + " --from " +
                                 run.string() + "," + trace.string()));
  REQUIRE(r.code == 0);
  const std::string html = rt::slurp(page);
  CHECK(html.find("run read from " + run.string()) != std::string::npos);
  // The model run's first switch: Visual_Servo's model run (inputs at 0) approaches at
  // ex' = -Min_Approach = -0.18 m/s per axis, so from the INIT midpoint (0.4, 0.4, 0.4) m (inside
  // the ENTRY range [0, 0.8] m: the clamp keeps it) End_Position holds once 0.4 - 0.18 t <=
  // 0.005, t >= 2.194 s: at the cycle instant 2.20 s.
  CHECK(html.find("Approach: 0 s to 2.2 s") != std::string::npos);
  CHECK(html.find("data-name=\"q1\"") != std::string::npos);
  CHECK(html.find(">Joint angles<") != std::string::npos);
}

TEST_CASE("mmca report: bad input is an error and writes nothing", "[report][cli]") {
  const mmca::test::TempDir tmp("report-bad");
  const auto& dir = tmp.path();
  const auto page = dir / "r.html";
  CHECK(rt::sh(rt::mmca("report " + kDoor + " -o " + (dir / "r.txt").string())).code == 2);
  CHECK(rt::sh(rt::mmca("report " + kDoor + " -o " + page.string() + " --from " +
                        (dir / "none.json").string()))
            .code == 2);
  {
    std::ofstream(dir / "bad.json") << R"({"command": "verify", )";
    std::ofstream(dir / "other.json") << R"({"command": "check"})";
    std::ofstream(dir / "bad.csv") << "t,node\n0\n";
  }
  const auto err = dir / "err.txt";
  CHECK(rt::sh(rt::mmca("report " + kDoor + " -o " + page.string() + " --from " +
                        (dir / "bad.json").string()),
               err.string())
            .code == 1);
  CHECK(rt::slurp(err).find("bad.json") != std::string::npos);
  CHECK(rt::sh(rt::mmca("report " + kDoor + " -o " + page.string() + " --from " +
                        (dir / "other.json").string()))
            .code == 1);
  CHECK(rt::sh(rt::mmca("report " + kDoor + " -o " + page.string() + " --from " +
                        (dir / "bad.csv").string()),
               err.string())
            .code == 1);
  CHECK(rt::slurp(err).find("line 2") != std::string::npos);
  CHECK(
      rt::sh(rt::mmca("report " + (dir / "missing.mmca").string() + " -o " + page.string())).code ==
      2);
  CHECK(!rt::fs::exists(page));
}

TEST_CASE("headless Chromium renders the report: graph nodes - findings - plots",
          "[report][browser]") {
  if (!rt::have_chromium()) {
    WARN("skipped: /usr/bin/chromium is missing (scripts/bootstrap.sh installs it)");
    return;
  }
  const mmca::test::TempDir tmp("report-browser");
  const auto& dir = tmp.path();
  const auto page = dir / "report.html";
  REQUIRE(rt::sh(rt::mmca("report " + kDoor + " -o " + page.string() + " --run")).code == 0);
  const auto dom = rt::sh(rt::chromium(dir / "profile", 60) + "--dump-dom file://" + page.string());
  REQUIRE(dom.code == 0);
  for (const char* n : {"node-Approach", "node-Grasp", "node-Pull", "node-End"})
    CHECK(dom.out.find(std::string("id=\"") + n + "\"") != std::string::npos);
  // A Zeno cycle through a sensor-driven event is a note (docs/language.md, section 5.6).
  CHECK(dom.out.find(R"(class="finding note" data-kind="zeno")") != std::string::npos);
  CHECK(dom.out.find("class=\"zoomable mmca-plot\"") != std::string::npos);
  CHECK(dom.out.find(">Active node<") != std::string::npos);
  // The screenshot through the docs' script (scripts/report_screenshots.sh shot).
  const auto shot = dir / "report.png";
  const auto s =
      rt::sh(std::string(MMCA_SOURCE_DIR) + "/scripts/report_screenshots.sh shot file://" +
             page.string() + " " + shot.string() + " 1200,1800");
  REQUIRE(s.code == 0);
  CHECK(rt::fs::file_size(shot) > 20000);
  CHECK(rt::slurp(shot).substr(1, 3) == "PNG");
  // Kept for docs/img (scripts/report_screenshots.sh docs copies it there).
  rt::fs::copy_file(shot, rt::fs::path(MMCA_BINARY_DIR) / "report.png",
                    rt::fs::copy_options::overwrite_existing);
}
