// Benchmarks of the runtime (issue 4, item 9).
//
//   BM_EngineCycle/N/trace     engine overhead per cycle per automaton, excluding the primitive:
//                              N automata with a no-op C++ primitive on a null interface, one
//                              wake-up per iteration (simulated time: no sleeping); the time is
//                              divided by N (counter ns_per_automaton). trace=1 pushes a trace
//                              record per cycle and drains it into a trivial sink.
//   BM_ModelPrimitiveCycle     the same with the door sample's Visual_Servo model (RK4, 4 steps).
//   BM_StayCycle/estimator     one Stay cycle: estimator update, T3 = (T1 T2)^-1 T0, closed-form
//                              IK nearest the current joints (goal <= 3 us).
//   BM_SimStep10ms             the simulated robot over one 10 ms control period (for scale).
//   BM_Jitter1kHz              wake-up latency at 1 kHz over MMCA_JITTER_SECONDS (default 10 s)
//                              of a bare clock_nanosleep(TIMER_ABSTIME) loop and then of the
//                              engine in real time; counters in microseconds and the p99 ratio.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/realtime.hpp"
#include "mmca/runtime/stats.hpp"
#include "mmca/sim/register.hpp"
#include "mmca/sim/sim_interface.hpp"
#include "mmca/sim/stay.hpp"

using namespace mmca;
using namespace mmca::runtime;

namespace {

/// `channels` one-element command channels (one per automaton), nothing behind them.
class NullInterface final : public Interface {
 public:
  explicit NullInterface(int channels = 1) {
    info_.name = "Null";
    info_.backend = "bench";
    for (int c = 0; c < channels; ++c) info_.command.push_back({"c" + std::to_string(c), 1, 0.0});
    info_.sensors = info_.command;
  }
  const InterfaceInfo& info() const override { return info_; }
  bool read(double t, State& m) override {
    for (int c = 0; c < m.channel_count(); ++c) {
      m.at(c, 0) = t;
      m.set_updated(c);
    }
    return true;
  }
  void write(double, const State& d) override { benchmark::DoNotOptimize(d.at(0, 0)); }
  void safe_stop(double, std::string_view) noexcept override {}

 private:
  InterfaceInfo info_;
};

class Noop final : public Primitive {
 public:
  void enter(const Context&) override {}
  void desired_state(const Context&, State& d) override {
    d.at(channel_, 0) = 1.0;
    d.set_updated(channel_);
  }
  int jump(const Context&) override { return kNoEvent; }
  int channel_ = 0;
};

/// One node of type Noop driving channel `c`.
std::shared_ptr<ir::Program> noop_program(int c) {
  auto p = std::make_shared<ir::Program>();
  p->files = {"bench.mmca"};
  p->interface.name = "Null";
  ir::Channel ch;
  ch.name = "c" + std::to_string(c);
  ch.size = 1;
  ch.rate_hz = 1000.0;
  p->interface.channels = {ch};
  ir::PrimitiveType t;
  t.name = "Noop";
  p->types.push_back(t);
  ir::Node n;
  n.name = "N";
  n.type = "Noop";
  n.type_index = 0;
  p->nodes.push_back(n);
  p->initial_node = 0;
  return p;
}

PrimitiveRegistry& noop_registry() {
  static PrimitiveRegistry r = [] {
    PrimitiveRegistry reg;
    reg.add({"Noop", {}, {}, [](const BindContext& b) {
               auto p = std::make_unique<Noop>();
               p->channel_ = find_channel(b.command_channels, b.program.interface.channels[0].name);
               return p;
             }});
    return reg;
  }();
  return r;
}

void BM_EngineCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool trace = state.range(1) != 0;
  NullInterface iface(n);
  EngineOptions o;
  o.trace_cycles = trace;
  Engine e(iface, o);
  for (int a = 0; a < n; ++a) e.add(noop_program(a), {}, noop_registry());
  long records = 0;
  if (trace) e.set_trace_sink([&](const TraceRecord& r) { records += r.value_count > 0; });
  for (int i = 0; i < 100; ++i) e.step();
  for (auto _ : state) {
    e.step();
  }
  state.counters["ns_per_automaton"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  benchmark::DoNotOptimize(records);
}
BENCHMARK(BM_EngineCycle)->ArgsProduct({{1, 4, 8}, {0, 1}})->ArgNames({"automata", "trace"});

void BM_ModelPrimitiveCycle(benchmark::State& state) {
  // Visual_Servo of the door sample: ex' = -2 ex, ey' = -2 ey, ez' = -2 ez, guard on |e|.
  auto p = std::make_shared<ir::Program>();
  p->files = {"bench.mmca"};
  p->interface.name = "Null";
  ir::Channel ch;
  ch.name = "c0";
  ch.size = 1;
  ch.rate_hz = 1000.0;  // a channel needs a rate the engine can represent (BindError otherwise)
  p->interface.channels = {ch};
  ir::PrimitiveType t;
  t.name = "Visual_Servo";
  t.events = {"End_Position"};
  t.has_model = true;
  p->types.push_back(t);
  ir::Node n;
  n.name = "Approach";
  n.type = "Visual_Servo";
  n.type_index = 0;
  ir::Expr guard = ir::make_bool(true);
  for (int v = 0; v < 3; ++v) {
    ir::Variable var;
    var.name = std::string("e") + "xyz"[v];
    var.dim = ir::Dim::length();
    p->variables.push_back(var);
    ir::Flow f;
    f.var = v;
    f.rhs = ir::make_op(ir::Op::Mul, {ir::make_const(-2.0), ir::make_var(v, ir::Dim::length())});
    n.flows.push_back(f);
    ir::Expr le =
        ir::make_op(ir::Op::Le, {ir::make_op(ir::Op::Abs, {ir::make_var(v, ir::Dim::length())}),
                                 ir::make_const(1e-300, ir::Dim::length())});
    guard = v == 0 ? le : ir::make_op(ir::Op::And, {guard, le});
  }
  ir::Event ev;
  ev.name = "End_Position";
  ev.guard = guard;
  n.events.push_back(ev);
  p->nodes.push_back(n);
  p->initial_node = 0;
  NullInterface iface;
  EngineOptions o;
  o.trace_cycles = false;
  Engine e(iface, o);
  AutomatonOptions ao;
  ao.initial_values = {{"ex", 0.3}, {"ey", -0.2}, {"ez", 0.4}};
  PrimitiveRegistry none;
  e.add(p, ao, none);
  for (auto _ : state) e.step();
}
BENCHMARK(BM_ModelPrimitiveCycle);

void BM_StayCycle(benchmark::State& state) {
  const char* names[] = {"none", "predict", "kalman"};
  const std::string estimator = names[state.range(0)];
  state.SetLabel(estimator);
  sim::SimInterface iface;  // for its channel layout and initial state only
  auto p = std::make_shared<ir::Program>();
  p->files = {"stay.mmca"};
  p->interface.name = "Puma560_XR4000";
  ir::PrimitiveType t;
  t.name = "Stay";
  t.events = {"Unreachable"};
  p->types.push_back(t);
  ir::Node n;
  n.name = "Keep";
  n.type = "Stay";
  n.type_index = 0;
  p->nodes.push_back(n);
  p->initial_node = 0;
  std::map<std::string, std::string> options{{"estimator", estimator},
                                             {"estimator_latency", "0.1"}};
  std::vector<double> x;
  BindContext b{*p, 0, iface.info().command, iface.info().sensors, x, 0.01, 4, &options};
  auto stay = sim::stay_spec().make(b);
  State measured(iface.info().sensors);
  State desired(iface.info().command);
  iface.read(0.0, measured);
  Context ctx;
  ctx.dt = 0.01;
  ctx.measured = &measured;
  stay->enter(ctx);
  long k = 0;
  for (auto _ : state) {
    // The base creeps along x (0.2 m/s), odometry arrives every 10th cycle.
    ++k;
    ctx.t = 0.01 * static_cast<double>(k);
    measured.at(2, 0) = 0.2;
    const bool odom = k % 10 == 0;
    if (odom) {
      measured.at(1, 0) = 0.2 * (ctx.t - 0.1) - 0.2 * 0.01 * static_cast<double>(k / 1000 * 1000);
      measured.set_stamp(1, ctx.t);
    }
    measured.set_updated(1, odom);
    for (int i = 0; i < 6; ++i)
      measured.at(0, i) = desired.at(0, i) == 0.0 ? iface.q()[i] : desired.at(0, i);
    stay->desired_state(ctx, desired);
    benchmark::DoNotOptimize(stay->jump(ctx));
    if (k % 1000 == 0) stay->enter(ctx);  // stay within reach: start over
  }
}
BENCHMARK(BM_StayCycle)->DenseRange(0, 2);

void BM_SimStep10ms(benchmark::State& state) {
  sim::SimConfig c;
  c.script = sim::BaseScript::translate();
  auto s = std::make_unique<sim::SimInterface>(c);
  State m(s->info().sensors);
  State d(s->info().command);
  double t = 0.0;
  for (auto _ : state) {
    t += 0.01;
    if (t > c.script.end_s()) {
      state.PauseTiming();
      s = std::make_unique<sim::SimInterface>(c);
      t = 0.01;
      state.ResumeTiming();
    }
    s->advance_to(t);
    s->read(t, m);
    for (int i = 0; i < 6; ++i) d.at(0, i) = m.at(0, i) + 0.01 * std::sin(3.0 * t);
    d.set_updated(0);
    s->write(t, d);
  }
}
BENCHMARK(BM_SimStep10ms);

double jitter_seconds() {
  const char* env = std::getenv("MMCA_JITTER_SECONDS");
  const double v = env != nullptr ? std::atof(env) : 10.0;
  return v > 0.0 ? v : 10.0;
}

void BM_Jitter1kHz(benchmark::State& state) {
  const double seconds = jitter_seconds();
  for (auto _ : state) {
    // 1. The machine's own limit: a bare absolute-deadline loop on a thread set up as the
    //    engine's control thread is (SCHED_FIFO and mlockall when permitted).
    LatencyHistogram bare;
    RealtimeReport rt;
    std::thread th([&] {
      rt = enter_realtime(true, 80, true);
      const std::int64_t period = 1'000'000;
      std::int64_t next = monotonic_ns() + period;
      const auto n = static_cast<std::int64_t>(seconds * 1000.0);
      for (std::int64_t i = 0; i < n; ++i) {
        sleep_until_ns(next);
        bare.record(monotonic_ns() - next);
        next += period;
      }
    });
    th.join();
    // 2. The engine at 1 kHz, one automaton, null interface, traced like a real run.
    NullInterface iface;
    EngineOptions o;
    o.mode = ClockMode::RealTime;
    o.overrun_streak_limit = 0;
    Engine e(iface, o);
    AutomatonOptions ao;
    ao.rate_hz = 1000.0;
    e.add(noop_program(0), ao, noop_registry());
    long records = 0;
    e.set_trace_sink([&](const TraceRecord&) { ++records; });
    e.run_for(seconds);
    const CycleStats st = e.stats(0);
    state.counters["bare_p50_us"] = bare.quantile_ns(0.5) * 1e-3;
    state.counters["bare_p99_us"] = bare.quantile_ns(0.99) * 1e-3;
    state.counters["bare_max_us"] = static_cast<double>(bare.max_ns()) * 1e-3;
    state.counters["engine_p50_us"] = st.jitter_us.p50;
    state.counters["engine_p99_us"] = st.jitter_us.p99;
    state.counters["engine_max_us"] = st.jitter_us.max;
    state.counters["engine_overruns"] = static_cast<double>(st.overruns);
    state.counters["p99_ratio"] = st.jitter_us.p99 / (bare.quantile_ns(0.99) * 1e-3);
    state.counters["fifo"] = rt.fifo ? 1 : 0;
    state.counters["mlock"] = rt.memory_locked ? 1 : 0;
    state.counters["cycles"] = static_cast<double>(st.cycles);
    if (!rt.note.empty()) state.SetLabel(rt.note.substr(0, 60));
  }
}
BENCHMARK(BM_Jitter1kHz)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
