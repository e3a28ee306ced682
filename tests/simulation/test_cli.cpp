// `mmca simulate` end to end: the JSON document against analytic solutions, the trace and plot
// files, and bad input (exit 1 for spec errors, 2 for usage, nothing half-written).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli.hpp"

using mmca::simulation::test::run_mmca;
using mmca::simulation::test::TempDir;
using nlohmann::json;

TEST_CASE("mmca simulate: the ball's bounces and End in JSON", "[simulation][cli]") {
  TempDir dir;
  const auto r = run_mmca(dir,
                          "simulate examples/simulation/bouncing_ball.mmca --rate 0 --format json "
                          "--rtol 1e-10 --atol 1e-12 --init h=2 --trace '" +
                              dir / "t.csv" + "'");
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  CHECK(j["command"] == "simulate");
  CHECK(j["result"] == "end");
  const double t1 = std::sqrt(2.0 * 2.0 / 9.81);
  const auto& ev = j["events"];
  REQUIRE(ev.size() >= 5);
  double t = t1, flight = 1.5 * t1;
  for (std::size_t k = 0; k < 5; ++k) {
    CHECK_THAT(ev[k]["time"].get<double>(), Catch::Matchers::WithinAbs(t, 1e-6));
    CHECK(ev[k]["event"] == "Bounce");
    CHECK(ev[k]["from"] == "Fall");
    CHECK(ev[k]["to"] == "Fall");
    t += flight;
    flight *= 0.75;
  }
  // Stop once the impact speed g t1 0.75^k is below 0.5 m/s.
  CHECK(ev.back()["event"] == "Stop");
  CHECK(ev.back()["to"] == "End");
  CHECK(j["final"]["node"] == "End");
  CHECK(j["t_end"].get<double>() == ev.back()["time"].get<double>());
  CHECK(j["stats"]["steps"].get<long>() > 0);
  CHECK(j["stats"]["jumps"].get<long>() == static_cast<long>(ev.size()));
  CHECK(j["safe"][0]["label"] == "above the floor");
  CHECK(j["safe"][0]["first_violation"].is_null());
  const std::string csv = mmca::simulation::test::slurp(dir / "t.csv");
  CHECK(csv.rfind("t,node,h,v\n", 0) == 0);
}

TEST_CASE("mmca simulate: the thermostat's period with a changed parameter", "[simulation][cli]") {
  TempDir dir;
  const auto r =
      run_mmca(dir,
               "simulate examples/simulation/thermostat.mmca --rate 0 --format json "
               "--init T=18 --param Heat.K=0.4 --param Cool.K=0.1 --horizon 40 --plot '" +
                   dir / "plot" + "'");
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  const double heat = std::log(12.0 / 8.0) / 0.4, cool = std::log(12.0 / 8.0) / 0.1;
  const auto& ev = j["events"];
  REQUIRE(ev.size() >= 4);
  CHECK_THAT(ev[0]["time"].get<double>(), Catch::Matchers::WithinAbs(heat, 1e-6));
  CHECK_THAT(ev[1]["time"].get<double>(), Catch::Matchers::WithinAbs(heat + cool, 1e-6));
  CHECK_THAT(ev[3]["time"].get<double>() - ev[1]["time"].get<double>(),
             Catch::Matchers::WithinAbs(heat + cool, 1e-6));
  CHECK(j["result"] == "horizon");
  CHECK(std::filesystem::exists(dir / "plot/trace.svg"));
}

TEST_CASE("mmca simulate: the runtime's cycle by default at the analytic instants",
          "[simulation][cli][sampled]") {
  // T' = 0.2 (30 - T) from 18 reaches 22 at ln(12 / 8) / 0.2 = 2.027 s, seen at the next
  // instant; cooling T' = -0.2 (T - 10) from there reaches 18 after ln((T1 - 10) / 8) / 0.2.
  for (const double rate : {100.0, 50.0}) {
    TempDir dir;
    const std::string opt = rate == 100.0 ? "" : " --rate 50";
    const auto r = run_mmca(
        dir, "simulate examples/simulation/thermostat.mmca --format json --horizon 8" + opt);
    REQUIRE(r.exit_code == 0);
    const json j = json::parse(r.out);
    const double T = 1.0 / rate;
    CHECK_THAT(j["options"]["cycle"].get<double>(), Catch::Matchers::WithinAbs(T, 1e-15));
    const auto& ev = j["events"];
    REQUIRE(ev.size() >= 2);
    const double t1 = std::ceil(std::log(1.5) / 0.2 / T) * T;
    const double T1 = 30.0 - 12.0 * std::exp(-0.2 * t1);
    const double t2 = t1 + std::ceil(std::log((T1 - 10.0) / 8.0) / 0.2 / T) * T;
    CHECK_THAT(ev[0]["time"].get<double>(), Catch::Matchers::WithinAbs(t1, 1e-9));
    CHECK_THAT(ev[1]["time"].get<double>(), Catch::Matchers::WithinAbs(t2, 1e-9));
  }
  TempDir dir;
  CHECK(run_mmca(dir, "simulate examples/simulation/thermostat.mmca --rate 0.0001").exit_code == 2);
  CHECK(run_mmca(dir, "simulate examples/simulation/thermostat.mmca --rate -3").exit_code == 2);
}

TEST_CASE("mmca simulate: bad input is reported with exit 1 or 2", "[simulation][cli]") {
  TempDir dir;
  const std::string ball = "examples/simulation/bouncing_ball.mmca";
  auto r = run_mmca(dir, "simulate " + ball + " --init nope=1");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("no model variable 'nope'") != std::string::npos);
  r = run_mmca(dir, "simulate " + ball + " --init h=nan");
  CHECK(r.exit_code == 2);
  r = run_mmca(dir, "simulate " + ball + " --param Fall.E=2");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("outside its declared range") != std::string::npos);
  r = run_mmca(dir, "simulate " + ball + " --event Stop@x");
  CHECK(r.exit_code == 2);
  r = run_mmca(dir, "simulate '" + dir / "missing.mmca" + "'");
  CHECK(r.exit_code == 2);
  {
    std::ofstream bad(dir / "bad.mmca");
    bad << "INTERFACE = Sim;\nINITNODE = X;\n";
  }
  r = run_mmca(dir, "simulate '" + dir / "bad.mmca" + "' --trace '" + dir / "t.csv" + "'");
  CHECK(r.exit_code == 1);
  CHECK_FALSE(std::filesystem::exists(dir / "t.csv"));
  r = run_mmca(dir, "simulate " + ball + " --trace /nonexistent/dir/t.csv");
  CHECK(r.exit_code == 2);
  r = run_mmca(dir, "simulate " + ball + " --method rk4");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--method") != std::string::npos);
}

TEST_CASE("mmca simulate: every --method gives the analytic first bounce", "[simulation][cli]") {
  TempDir dir;
  const double t1 = std::sqrt(2.0 / 9.81);  // from h = 1 m
  for (const char* m : {"auto", "dopri5", "bdf", "adams", "rodas", "ros4"}) {
    const auto r = run_mmca(dir, std::string("simulate examples/simulation/bouncing_ball.mmca ") +
                                     "--rate 0 --init h=1 --format json --method " + m);
    INFO("method " << m);
    REQUIRE(r.exit_code == 0);
    const json j = json::parse(r.out);
    CHECK(j["options"]["method"] == m);
    CHECK_THAT(j["events"][0]["time"].get<double>(), Catch::Matchers::WithinAbs(t1, 1e-6));
    CHECK(j["stats"]["stiff_switch"].is_null());
  }
}

TEST_CASE("mmca simulate: an unmapped fault event ends the text output in the fault result",
          "[simulation][cli][fault_event]") {
  TempDir dir;
  const std::string spec = dir / "fault.mmca";
  std::ofstream(spec)
      << "INTERFACE Sim\n  CHANNEL s[1] : m RATE 100 Hz;\nEND\nINTERFACE = Sim;\n"
         "INITNODE = Wait;\nPRIMITIVE Wait_Or_Give_Up\n  VAR x : s;\n  ENTRY x = 0;\n"
         "  FLOW x' = 1;\n  EVENT Done WHEN x >= 2 s;\n"
         "  FAULT EVENT Give_Up WHEN x >= 0.495 s;\nEND\nBEGIN\n  NAME = Wait;\n"
         "  TYPE = Wait_Or_Give_Up;\n  TRANSITION[Done] = End;\nEND\n";
  const auto r = run_mmca(dir, "simulate '" + spec + "' --rate 0");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  // x' = 1 from 0: the fault guard x >= 0.495 s holds first at t = 0.495 s
  CHECK(r.out.find("t=0.495 s  Wait --Give_Up--> (fault stop)\n") != std::string::npos);
  CHECK(r.out.find("result: fault at t=0.495 s") != std::string::npos);
}

TEST_CASE("mmca simulate --help shows the tolerances a run without them uses",
          "[simulation][cli]") {
  // the help's default is the option variable's value; the JSON echoes what the run used
  TempDir dir;
  const auto help = run_mmca(dir, "simulate --help");
  REQUIRE(help.exit_code == 0);
  const auto r = run_mmca(
      dir, "simulate examples/simulation/bouncing_ball.mmca --rate 0 --format json --init h=2");
  REQUIRE(r.exit_code == 0);
  const json options = json::parse(r.out)["options"];
  for (const char* name : {"rtol", "atol"}) {
    const std::string line_start = std::string("--") + name;
    const auto at = help.out.find(line_start);
    REQUIRE(at != std::string::npos);
    const std::string line = help.out.substr(at, help.out.find('\n', at) - at);
    INFO(line);
    // CLI11 2.3 prints "--rtol FLOAT:[1e-15, 1]=1e-08": the default follows the last '='
    const auto eq = line.rfind('=');
    REQUIRE(eq != std::string::npos);
    const std::string shown = line.substr(eq + 1, line.find(' ', eq) - eq - 1);
    CHECK(std::stod(shown) == options[name].get<double>());
  }
}
