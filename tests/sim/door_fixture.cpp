#include "door_fixture.hpp"

#include <cmath>
#include <stdexcept>

#include "mmca/compiler/compiler.hpp"
#include "mmca/sim/door_primitives.hpp"
#include "mmca/sim/register.hpp"

namespace mmca::sim::test {

namespace {
// Forwards to a primitive and records its exposed model variables `names` (the automaton's model
// state) with t_node after each of its cycles.
template <std::size_t N>
class Recorder final : public runtime::Primitive {
 public:
  Recorder(std::unique_ptr<runtime::Primitive> inner, const runtime::BindContext& b,
           const std::array<const char*, N>& names, std::vector<std::array<double, N + 1>>& out)
      : inner_(std::move(inner)), x_(b.model_state), out_(out) {
    for (std::size_t k = 0; k < N; ++k)
      for (std::size_t v = 0; v < b.program.variables.size(); ++v)
        if (b.program.variables[v].name == names[k]) idx_[k] = v;
  }
  void enter(const runtime::Context& ctx) override { inner_->enter(ctx); }
  void desired_state(const runtime::Context& ctx, runtime::State& desired) override {
    inner_->desired_state(ctx, desired);
    std::array<double, N + 1> row{ctx.t_node};
    for (std::size_t k = 0; k < N; ++k) row[k + 1] = x_[idx_[k]];
    out_.push_back(row);
  }
  int jump(const runtime::Context& ctx) override { return inner_->jump(ctx); }

 private:
  std::unique_ptr<runtime::Primitive> inner_;
  std::span<const double> x_;
  std::array<std::size_t, N> idx_{};
  std::vector<std::array<double, N + 1>>& out_;
};
}  // namespace

std::string source_dir() {
  return MMCA_SOURCE_DIR;
}

World default_world() {
  return load_world(source_dir() + "/examples/door_opening/world.json");
}

DoorRun run_door(const World& world, const runtime::InterfaceOptions& sim_options,
                 double duration_s, const std::string& spec_file,
                 const runtime::AutomatonOptions& automaton) {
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
  runtime::PrimitiveRegistry inner;
  register_door_primitives(inner, sim);
  DoorRun out;
  runtime::PrimitiveRegistry reg;
  for (const std::string& type : inner.types()) {
    runtime::PrimitiveSpec ps = *inner.find(type);
    if (type == "Follow_Arc") {
      ps.make = [make = ps.make, &out](const runtime::BindContext& b) {
        out.pull_speed = b.param("Speed").number;
        out.pull_min_speed = b.param("Min_Speed").number;
        out.pull_grace = b.param("Grace").number;
        return std::unique_ptr<runtime::Primitive>(std::make_unique<Recorder<1>>(
            make(b), b, std::array<const char*, 1>{"phi"}, out.pull_phi));
      };
    } else if (type == "Visual_Servo") {
      ps.make = [make = ps.make, &out](const runtime::BindContext& b) {
        out.servo_min_approach = b.param("Min_Approach").number;
        out.servo_grace = b.param("Grace").number;
        out.servo_tolerance = b.param("Tolerance").number;
        return std::unique_ptr<runtime::Primitive>(std::make_unique<Recorder<4>>(
            make(b), b, std::array<const char*, 4>{"ex", "ey", "ez", "e0"}, out.approach));
      };
    }
    reg.add(std::move(ps));
  }
  runtime::Engine engine(sim);
  engine.set_trace_sink([&](const runtime::TraceRecord& r) {
    if (r.kind == runtime::TraceKind::Transition || r.kind == runtime::TraceKind::End) {
      const ir::Program& p = *engine.program(r.automaton, r.generation);
      out.path.push_back(r.kind == runtime::TraceKind::End ? "End" : p.node_name(r.target));
      out.times.push_back(static_cast<double>(r.t_ns) * 1e-9);
    }
  });
  engine.add(program, automaton, reg);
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
  out.last_event = engine.status(0).last_event_name;
  return out;
}

}  // namespace mmca::sim::test
