// bench/sweep/ir_model.py, the benchmark's peer, against mmca's simulator: a second
// implementation of docs/simulation.md's continuous-time rules (scipy's solve_ivp with terminal
// events, written in Python from the IR), so the two must give the same initial state, the same
// events and the same final state, whatever the door sample's model is today. A spec with range
// resets checks ir::range_reset_choice's rule on both sides.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "mmca/compiler/compiler.hpp"
#include "mmca/ir/ir_json.hpp"
#include "mmca/simulation/simulator.hpp"
#include "temp_dir.hpp"

using namespace mmca;

namespace {
std::string capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  pclose(p);
  return out;
}

// The script's run of `program` (RK45, rtol 1e-8, atol 1e-10) against mmca's dopri5 run.
void same_run(const ir::Program& program, const std::string& tag) {
  test::TempDir dir("scipy_door");
  const std::string ir_path = (dir.path() / "model.ir.json").string();
  ir::write_ir_file(program, ir_path);
  const std::string out =
      capture("/usr/bin/python3 " + std::string(MMCA_SOURCE_DIR) +
              "/bench/sweep/scipy_models.py 1e-8 1e-10 1 --ir door=" + ir_path + " door:RK45");
  INFO(tag << ": " << out);
  const auto py = nlohmann::json::parse(out).at("door:RK45");
  simulation::Options o;
  o.method = simulation::Method::Dopri5;
  simulation::Simulator sim(program, o);
  const auto x0 = simulation::initial_state(program);
  const auto r = sim.run(x0);
  CHECK(py["x0"] == nlohmann::json(x0));
  CHECK(py["result"] == simulation::outcome_name(r.outcome));
  REQUIRE(py["events"].size() == r.events.size());
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const auto& e = r.events[k];
    const auto& from = program.nodes[static_cast<std::size_t>(e.from)];
    CHECK(py["events"][k][0] == from.name);
    CHECK(py["events"][k][1] == from.events[static_cast<std::size_t>(e.event)].name);
    CHECK(py["events"][k][2] == (e.ignored || e.fault ? nlohmann::json(nullptr)
                                                      : nlohmann::json(program.node_name(e.to))));
  }
  CHECK(std::abs(py["t"].get<double>() - r.time_s) < 1e-9);
  for (std::size_t v = 0; v < r.x.size(); ++v)
    CHECK(std::abs(py["state"][v].get<double>() - r.x[v]) < 1e-9);
}
}  // namespace

TEST_CASE("ir_model.py runs the door sample as mmca's simulator does", "[simulation][scipy]") {
  if (std::system("/usr/bin/python3 -c 'import scipy' >/dev/null 2>&1") != 0) {
    WARN("no scipy for /usr/bin/python3 (Debian python3-scipy): not checked");
    return;
  }
  auto door = compiler::compile_file(std::string(MMCA_SOURCE_DIR) +
                                     "/examples/door_opening/door_verified.mmca");
  REQUIRE(door.program);
  same_run(*door.program, "door_verified.mmca");

  // Range resets (ENTRY x IN [lo, hi]: the held value clamped, before the = resets), a clamp
  // from above and from below, and a reset reading the chosen value.
  const char* ranged =
      "INTERFACE Sim\n  CHANNEL s[1] : m RATE 100 Hz;\nEND\nINTERFACE = Sim;\nINITNODE = A;\n"
      "PRIMITIVE Drain\n  PARAM Max : m = 0.1;\n  VAR x : m;  VAR y : m;  VAR s : m;\n"
      "  ENTRY x IN [0, Max];  ENTRY y IN [0.05, Max];  ENTRY s = x + y;\n"
      "  FLOW x' = -0.2;  FLOW y' = -0.1;\n  EVENT Low WHEN x <= 0.01 AND y <= 0.01;\nEND\n"
      "BEGIN\n  NAME = A;\n  TYPE = Drain;\n  TRANSITION[Low] = B;\nEND\n"
      "BEGIN\n  NAME = B;\n  TYPE = Drain;\n  Max = 0.3;\n  TRANSITION[Low] = End;\nEND\n"
      "VERIFY\n  INIT x = 0.5;  INIT y = 0;\n  HORIZON = 30 s;\nEND\n";
  auto rr = compiler::compile_source("ranged.mmca", ranged);
  REQUIRE(rr.program);
  same_run(*rr.program, "ranged.mmca");
}
