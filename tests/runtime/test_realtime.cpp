// The engine in real time: absolute-deadline sleeps at 1 kHz, access functions and
// reconfiguration from another thread while the control thread runs.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "mmca/runtime/engine.hpp"
#include "primitives.hpp"
#include "programs.hpp"
#include "wait_for.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

namespace {
EngineOptions realtime_options() {
  EngineOptions o;
  o.mode = ClockMode::RealTime;
  o.overrun_streak_limit = 0;  // a loaded CI machine may overrun: not what this test is about
  return o;
}
std::shared_ptr<ir::Program> hold_program(double value) {
  return single_node_program("Hold", {"Stop"}, {quantity_decl("Value", ir::Dim::angle())},
                             {quantity_value("Value", value, ir::Dim::angle())});
}
}  // namespace

TEST_CASE("realtime: 1 kHz for 0.3 s keeps its period on average", "[realtime]") {
  PrimitiveRegistry reg;
  reg.add(hold_spec());
  FakeInterface iface;
  Engine e(iface, realtime_options());
  AutomatonOptions a;
  a.rate_hz = 1000.0;
  e.add(hold_program(0.5), a, reg);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = e.run_for(0.3);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(r.reason == StopReason::Duration);
  const auto s = e.stats(0);
  // Deadlines at 0, 1, ..., 300 ms; overruns skip deadlines, never add cycles.
  CHECK(s.cycles + s.missed_deadlines == 301);
  CHECK(s.cycles > 30);  // loaded machines without SCHED_FIFO skip deadlines, never add cycles
  CHECK_THAT(wall, Catch::Matchers::WithinAbs(0.3, 0.1));
  if (s.missed_deadlines == 0) CHECK(s.period_mean_us == Approx(1000.0).epsilon(0.02));
  CHECK(s.jitter_us.p50 <= s.jitter_us.p99);
  CHECK(s.jitter_us.p99 <= s.jitter_us.max);
  CHECK(s.jitter_us.p50 > 0.0);  // a real sleep always wakes after the deadline
  const auto rt = e.realtime_report();
  CHECK(rt.requested_fifo);
  CHECK((rt.fifo || !rt.note.empty()));  // granted, or a note says why not
}

TEST_CASE("realtime: access functions and a swap while the loop runs", "[realtime]") {
  PrimitiveRegistry reg;
  reg.add(hold_spec());
  FakeInterface iface;
  Engine e(iface, realtime_options());
  e.add(hold_program(1.0), {}, reg);
  std::vector<TraceRecord> swaps;
  e.set_trace_sink([&](const TraceRecord& r) {
    if (r.kind == TraceKind::Swap) swaps.push_back(r);
  });
  e.start(Engine::kForever);
  // At 1 kHz, 100 ms is ~100 cycles; a loaded machine may give the loop far fewer, so wait for
  // the state the checks need instead of sleeping a fixed time.
  mmca::test::wait_for([&] {
    const auto s = e.status(0);
    return s.cycles > 3 && s.time_in_node_s > 0.03;
  });
  const auto s1 = e.status(0);
  CHECK(e.running());
  CHECK(s1.node_name == "Only");
  CHECK(s1.time_in_node_s > 0.03);
  CHECK(s1.cycles > 3);
  const auto t_swap = std::chrono::steady_clock::now();
  e.swap_program(0, hold_program(2.0));
  mmca::test::wait_for([&] {
    const auto s = e.status(0);
    return s.generation == 1 && s.cycles > s1.cycles;
  });
  const auto s2 = e.status(0);
  const double since_swap =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_swap).count();
  CHECK(s2.generation == 1);
  // The new program was entered after the swap was submitted.
  CHECK(s2.time_in_node_s <= since_swap + 1e-3);
  CHECK(s2.cycles > s1.cycles);
  e.request_stop();
  const auto r = e.wait();
  CHECK(r.reason == StopReason::Requested);
  CHECK_FALSE(e.running());
  CHECK(iface.arm[0] == 2.0);
  REQUIRE(swaps.size() == 1);
  CHECK(swaps[0].generation == 1);
}
