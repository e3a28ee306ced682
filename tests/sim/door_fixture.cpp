#include "door_fixture.hpp"

#include <cmath>
#include <stdexcept>

#include "mmca/compiler/compiler.hpp"
#include "mmca/sim/door_primitives.hpp"
#include "mmca/sim/register.hpp"

namespace mmca::sim::test {

std::string source_dir() {
  return MMCA_SOURCE_DIR;
}

World default_world() {
  return load_world(source_dir() + "/examples/door_opening/world.json");
}

DoorRun run_door(const World& world, const runtime::InterfaceOptions& sim_options,
                 double duration_s, const std::string& spec_file) {
  const std::string spec =
      spec_file.empty() ? source_dir() + "/examples/door_opening/door.mmca" : spec_file;
  compiler::Options co;
  co.lib_dirs = {source_dir() + "/robots/lib"};
  auto compiled = compiler::compile_file(spec, co);
  if (!compiled.program) throw std::runtime_error("door fixture: " + spec + " does not compile");
  auto program = std::make_shared<const ir::Program>(std::move(*compiled.program));

  SimConfig c = sim_config_from_options(sim_options);
  apply_world(c, world);
  for (const auto& [k, v] : sim_options) apply_world_option(c, k, v);
  SimInterface sim(c);
  runtime::PrimitiveRegistry reg;
  register_door_primitives(reg, sim);
  runtime::Engine engine(sim);
  DoorRun out;
  engine.set_trace_sink([&](const runtime::TraceRecord& r) {
    if (r.kind == runtime::TraceKind::Transition || r.kind == runtime::TraceKind::End) {
      const ir::Program& p = *engine.program(r.automaton, r.generation);
      out.path.push_back(r.kind == runtime::TraceKind::End ? "End" : p.node_name(r.target));
      out.times.push_back(static_cast<double>(r.t_ns) * 1e-9);
    }
  });
  engine.add(program, {}, reg);
  out.path.push_back(program->node_name(program->initial_node));
  Vector3 last = sim.base_pose();
  double travel = 0.0;
  const double step = 0.1;
  for (double t = 0.0; t < duration_s; t += step) {
    out.result = engine.run_for(step);
    travel += (sim.base_pose().head<2>() - last.head<2>()).norm();
    last = sim.base_pose();
    out.max_radial_force =
        std::max(out.max_radial_force, std::abs(sim.door_world()->radial_force()));
    if (out.result.reason != runtime::StopReason::Duration) break;
  }
  // Let the door settle with the robot holding (End holds the last setpoint).
  for (int k = 0; k < 10; ++k) sim.advance_to(sim.t() + 0.1);
  out.door_angle_deg = sim.door_world()->angle() * 180.0 / M_PI;
  out.stats = sim.world_stats();
  out.grip_losses = sim.door_world()->grip_losses();
  out.base_travel_m = travel;
  out.final_node = engine.status(0).node_name;
  return out;
}

}  // namespace mmca::sim::test
