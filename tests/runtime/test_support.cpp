// The pieces under the engine: the latency histogram against exact order statistics, the SPSC
// queue across threads, State, and the no-allocation property of a running cycle.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <thread>

#include "alloc_counter.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/runtime/spsc.hpp"
#include "mmca/runtime/stats.hpp"
#include "primitives.hpp"
#include "programs.hpp"

using namespace mmca;
using namespace mmca::runtime;
using namespace mmca::runtime::test;

TEST_CASE("histogram: quantiles within one bin of the exact order statistics", "[support]") {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(std::log(20'000.0), 1.0);  // ~20 us median, in ns
  std::vector<std::int64_t> samples;
  LatencyHistogram h;
  for (int i = 0; i < 20000; ++i) {
    const auto v = static_cast<std::int64_t>(dist(rng));
    samples.push_back(v);
    h.record(v);
  }
  std::sort(samples.begin(), samples.end());
  CHECK(h.count() == samples.size());
  CHECK(h.max_ns() == samples.back());
  for (double p : {0.5, 0.9, 0.99, 0.999}) {
    const auto exact =
        static_cast<double>(samples[static_cast<std::size_t>(std::ceil(p * 20000)) - 1]);
    // 64 sub-buckets per octave: the bin midpoint is within 1/128 of any value in the bin.
    CHECK(h.quantile_ns(p) == Approx(exact).epsilon(1.0 / 100));
  }
  // Exact below 64 ns; bins tile the axis without gaps.
  for (int v = 0; v < 64; ++v) CHECK(LatencyHistogram::bin_of(v) == v);
  for (int b = 0; b + 1 < 1000; ++b) {
    CHECK(LatencyHistogram::bin_high(b) == LatencyHistogram::bin_low(b + 1));
  }
  for (std::int64_t v : {64LL, 65LL, 127LL, 128LL, 1000LL, 123456789LL}) {
    const int b = LatencyHistogram::bin_of(v);
    CHECK(LatencyHistogram::bin_low(b) <= static_cast<double>(v));
    CHECK(static_cast<double>(v) < LatencyHistogram::bin_high(b));
  }
}

TEST_CASE("spsc: a producer and a consumer thread see every item once, in order", "[support]") {
  SpscQueue<long> q(64);
  constexpr long kItems = 200000;
  std::thread producer([&] {
    for (long i = 0; i < kItems; ++i) {
      while (!q.try_push(i)) std::this_thread::yield();
    }
  });
  long expected = 0;
  bool ordered = true;
  while (expected < kItems) {
    long v = -1;
    if (q.try_pop(v)) {
      ordered = ordered && v == expected;
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  CHECK(ordered);
  CHECK(q.empty());
  SpscQueue<int> small(3);
  CHECK(small.capacity() == 4);
  for (int i = 0; i < 4; ++i) CHECK(small.try_push(i));
  CHECK_FALSE(small.try_push(9));
}

TEST_CASE("state: layout limits and the finite check", "[support]") {
  std::vector<ChannelSpec> ok = {{"arm", 6, 100}, {"platform", 3, 10}};
  State s(ok);
  CHECK(s.channel_count() == 2);
  CHECK(s.total_size() == 9);
  CHECK(find_channel(ok, "platform") == 1);
  CHECK(find_channel(ok, "gripper") == -1);
  s.at(1, 2) = std::nan("");
  CHECK(s.updated_values_finite());  // not updated: not checked
  s.set_updated(1);
  CHECK_FALSE(s.updated_values_finite());
  std::vector<ChannelSpec> big = {{"x", 17, 1}};
  CHECK_THROWS_AS(State(big), std::invalid_argument);
}

TEST_CASE("no allocation in running cycles (model primitives, C++ primitives, trace)",
          "[support]") {
  PrimitiveRegistry reg;
  reg.add(hold_spec());
  DoorNumbers d;
  d.close_rate = 0.7;
  FakeInterface iface;
  Engine e(iface);
  AutomatonOptions arm;
  arm.channels = {"arm"};
  PrimitiveRegistry none;
  AutomatonOptions door;
  door.channels = {"platform"};
  e.add(door_program(d), door, none);
  e.add(single_node_program("Hold", {"Stop"}, {quantity_decl("Value", ir::Dim::angle())},
                            {quantity_value("Value", 0.1, ir::Dim::angle())}),
        arm, reg);
  std::array<TraceRecord, 64> last{};
  std::size_t n = 0;
  std::uint16_t door_values = 0, door_model = 0;  // of the door automaton's cycle records
  e.set_trace_sink([&](const TraceRecord& r) {
    last[n++ % last.size()] = r;
    if (r.kind == TraceKind::Cycle && r.automaton == 0)
      door_values = r.value_count, door_model = r.model_count;
  });
  for (int i = 0; i < 10; ++i) e.step();  // warm up
  const long before = mmca::test::allocation_count();
  for (int i = 0; i < 1500; ++i) e.step();  // through every node of the door automaton
  const long after = mmca::test::allocation_count();
  CHECK(after - before == 0);
  CHECK(n > 1500);
  CHECK(e.status(0).node_name != "Approach");
  // The door automaton's cycle records end with its model variables (model_columns).
  const auto vars = e.program(0)->variables.size();
  REQUIRE(vars > 0);
  CHECK(e.model_columns(0).size() == vars);
  CHECK(door_model == vars);
  CHECK(door_values == e.trace_columns().size() + vars);
}
