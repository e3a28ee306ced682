// The summary of `mmca run` (run_summary.hpp).
#include "mmca/tools/run_summary.hpp"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mmca/hardware/client.hpp"
#include "mmca/sim/sim_interface.hpp"

namespace mmca::tools {

std::string format_fixed(double v, int precision) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(precision) << v;
  return o.str();
}

namespace {

nlohmann::json percentiles(const runtime::Percentiles& p) {
  return {{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}};
}

const sim::SimInterface* world_sim(runtime::Session& session) {
  const auto* s = dynamic_cast<const sim::SimInterface*>(&session.interface());
  return s != nullptr && s->door_world() != nullptr ? s : nullptr;
}

/// The world summary (null without a world): ground truth over the run.
nlohmann::json world_json(runtime::Session& session) {
  const sim::SimInterface* s = world_sim(session);
  if (s == nullptr) return nullptr;
  const sim::DoorWorld& d = *s->door_world();
  const sim::WorldStats& w = s->world_stats();
  return {{"file", s->config().world->source},
          {"hinge", {d.world().door.hinge.x(), d.world().door.hinge.y()}},
          {"door_angle_deg", d.angle() * 180.0 / M_PI},
          {"latched", d.latched()},
          {"grip", d.grip()},
          {"max_handle_force_n", w.max_handle_force_n},
          {"max_handle_force_t_s", w.max_handle_force_t_s},
          {"min_base_clearance_m", w.min_clearance_m},
          {"min_base_clearance_t_s", w.min_clearance_t_s},
          {"collision", w.collided},
          {"max_torque_ratio", w.max_torque_ratio},
          {"torque_saturated_ticks", w.torque_saturated_ticks},
          {"min_joint_margin_rad", w.min_joint_margin_rad},
          {"grip_losses", d.grip_losses()}};
}

/// Round-trip statistics of the net backend (null for other backends).
nlohmann::json round_trip_json(runtime::Session& session) {
  auto* net = dynamic_cast<hardware::NetInterface*>(&session.interface());
  if (net == nullptr) return nullptr;
  const runtime::LatencyHistogram& h = net->round_trip();
  return {{"count", h.count()},
          {"p50_us", h.quantile_ns(0.5) * 1e-3},
          {"p99_us", h.quantile_ns(0.99) * 1e-3},
          {"max_us", static_cast<double>(h.max_ns()) * 1e-3},
          {"late_replies", net->late_replies()},
          {"server_dropped", net->server_dropped()},
          {"driver", net->driver_name()}};
}

}  // namespace

void print_json_summary(const RunSummary& s) {
  runtime::Engine& engine = s.session.engine();
  const runtime::CycleStats st = engine.stats(0);
  nlohmann::json j;
  j["command"] = "run";
  j["file"] = s.facts.spec;
  j["interface"] = s.session.interface_name();
  j["backend"] = s.facts.backend;
  j["mode"] = s.facts.realtime ? "realtime" : "simulated";
  j["rate_hz"] = 1e6 / st.period_us;
  j["duration_s"] = s.duration_s;
  j["end_time_s"] = s.result.t_end_s;
  j["stop_reason"] = s.stop_reason;
  j["final_node"] = engine.status(0).node_name;
  j["cycles"] = st.cycles;
  j["overruns"] = st.overruns;
  j["missed_deadlines"] = st.missed_deadlines;
  j["jitter_us"] = percentiles(st.jitter_us);
  j["exec_us"] = percentiles(st.exec_us);
  j["period_us"] = {{"nominal", st.period_us},
                    {"mean", st.period_mean_us},
                    {"min", st.period_min_us},
                    {"max", st.period_max_us}};
  nlohmann::json tr = nlohmann::json::array();
  for (const auto& row : s.session.transitions()) {
    tr.push_back({{"t", row.t_s},
                  {"from", row.from},
                  {"event", row.event},
                  {"to", row.to},
                  {"kind", row.kind},
                  {"injected", row.injected},
                  {"forced", row.forced}});
  }
  j["transitions"] = tr;
  j["peak_deviation_mm"] = nullptr;
  j["rms_deviation_mm"] = nullptr;
  if (s.dev.available) {
    j["peak_deviation_mm"] = s.dev.peak_mm;
    j["peak_deviation_t_s"] = s.dev.peak_t_s;
    j["rms_deviation_mm"] = s.dev.rms_mm;
    j["peak_deviation_axis_mm"] = {
        {"x", s.dev.peak_axis_mm[0]}, {"y", s.dev.peak_axis_mm[1]}, {"z", s.dev.peak_axis_mm[2]}};
  }
  const sim::RunScenario& sc = s.facts.scenario;
  j["scenario"] = sc.scenario;
  j["estimator"] = sc.estimator;
  j["odometry"] = {{"rate_hz", sc.odometry_rate_hz}, {"delay_s", sc.odometry_delay_s}};
  const auto& fault = s.result.fault;
  j["fault"] = fault ? nlohmann::json{{"kind", runtime::fault_kind_name(fault->kind)},
                                      {"t", fault->t_s},
                                      {"message", fault->message}}
                     : nlohmann::json(nullptr);
  if (s.facts.realtime) {
    const auto rt = engine.realtime_report();
    j["realtime"] = {{"fifo", rt.fifo},
                     {"priority", rt.priority},
                     {"memory_locked", rt.memory_locked},
                     {"note", rt.note}};
  }
  j["world"] = world_json(s.session);
  j["warnings"] = s.warnings;
  j["written"] = s.written;
  j["trace_dropped"] = engine.trace_dropped() + s.session.trace().dropped();
  j["round_trip"] = round_trip_json(s.session);
  const RunVerification& v = s.verification;
  j["verification"] = {{"required", v.required},
                       {"certificate", v.certificate.empty() ? nlohmann::json(nullptr)
                                                             : nlohmann::json(v.certificate)},
                       {"ir_sha256", v.ir_sha256},
                       {"unverified", v.unverified},
                       {"bounds_monitored", v.bounds_monitored},
                       {"bounds_horizon_s", v.bounds_monitored ? nlohmann::json(v.bounds_horizon_s)
                                                               : nlohmann::json(nullptr)},
                       {"bounds_note", v.bounds_note}};
  j["monitors"] = s.facts.monitors;
  std::cout << j.dump(2) << "\n";
}

void print_text_summary(const RunSummary& s) {
  runtime::Engine& engine = s.session.engine();
  const runtime::CycleStats st = engine.stats(0);
  if (s.facts.realtime) {
    const auto rt = engine.realtime_report();
    if (!rt.note.empty()) std::cerr << "mmca run: note: " << rt.note << "\n";
  }
  std::cout << "stopped: " << s.stop_reason << " at t=" << format_fixed(s.result.t_end_s)
            << " s in " << engine.status(0).node_name << "\n";
  std::cout << "cycles " << st.cycles << " at " << format_fixed(1e6 / st.period_us, 1)
            << " Hz, overruns " << st.overruns << ", jitter p50/p99/max "
            << format_fixed(st.jitter_us.p50, 1) << "/" << format_fixed(st.jitter_us.p99, 1) << "/"
            << format_fixed(st.jitter_us.max, 1) << " us"
            << (s.facts.realtime ? "" : " (simulated time)") << ", cycle compute p50/p99 "
            << format_fixed(st.exec_us.p50, 1) << "/" << format_fixed(st.exec_us.p99, 1) << " us\n";
  if (s.dev.available) {
    std::cout << "end-effector deviation: peak " << format_fixed(s.dev.peak_mm, 2)
              << " mm (at t=" << format_fixed(s.dev.peak_t_s, 2) << " s), RMS "
              << format_fixed(s.dev.rms_mm, 2) << " mm\n";
  }
  if (const sim::SimInterface* w = world_sim(s.session)) {
    const auto& ws = w->world_stats();
    std::cout << "world: door at " << format_fixed(w->door_world()->angle() * 180.0 / M_PI, 2)
              << " deg, max handle force " << format_fixed(ws.max_handle_force_n, 1)
              << " N, min base clearance " << format_fixed(ws.min_clearance_m, 3) << " m"
              << (ws.collided ? " (COLLISION)" : "") << ", max torque "
              << format_fixed(100.0 * ws.max_torque_ratio, 0)
              << " % of the limit, min joint margin " << format_fixed(ws.min_joint_margin_rad, 3)
              << " rad\n";
  }
  if (const nlohmann::json rt = round_trip_json(s.session); !rt.is_null()) {
    std::cout << "round trip p50/p99/max " << format_fixed(rt["p50_us"].get<double>(), 1) << "/"
              << format_fixed(rt["p99_us"].get<double>(), 1) << "/"
              << format_fixed(rt["max_us"].get<double>(), 1) << " us over " << rt["count"]
              << " cycles (driver " << rt["driver"].get<std::string>() << "), "
              << rt["late_replies"] << " late replies, " << rt["server_dropped"]
              << " messages dropped by the server\n";
  }
  if (const RunVerification& v = s.verification; v.bounds_monitored) {
    std::cout << "verified reach bounds monitored up to t=" << format_fixed(v.bounds_horizon_s)
              << " s\n";
  } else if (!v.bounds_note.empty()) {
    std::cout << "note: " << v.bounds_note << "\n";
  }
  for (const auto& f : s.written) std::cout << "wrote " << f << "\n";
}

}  // namespace mmca::tools
