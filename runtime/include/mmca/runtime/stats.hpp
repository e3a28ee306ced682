// Cycle statistics of an automaton: wake-up latency (the jitter: actual wake time minus the
// absolute deadline), execution time, period, overruns.
//
// Latencies go into a log-linear histogram (64 sub-buckets per power of two: relative
// resolution 1/64, exact below 64 ns) with a fixed number of atomic bins, so the control thread
// records without allocation or locks while another thread reads percentiles.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace mmca::runtime {

class LatencyHistogram {
 public:
  static constexpr int kSub = 64;
  static constexpr int kBins = kSub + 40 * kSub;  // up to 2^46 ns (~19 h)

  /// Single writer (the control thread).
  void record(std::int64_t ns);
  void reset();

  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  std::int64_t max_ns() const { return max_.load(std::memory_order_relaxed); }
  /// The p-quantile (0 <= p <= 1) in ns: the midpoint of the bin holding it, capped at max.
  double quantile_ns(double p) const;

  static int bin_of(std::int64_t ns);
  static double bin_low(int bin);
  static double bin_high(int bin);

 private:
  std::array<std::atomic<std::uint32_t>, kBins> bins_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> max_{0};
};

struct Percentiles {
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

/// A snapshot of one automaton's cycle statistics (microseconds).
struct CycleStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;          // cycles that finished after the next deadline
  std::uint64_t missed_deadlines = 0;  // deadlines skipped because of overruns
  std::uint64_t max_overrun_streak = 0;
  double period_us = 0.0;  // nominal
  double period_mean_us = 0.0;
  double period_min_us = 0.0;
  double period_max_us = 0.0;
  Percentiles jitter_us;  // wake-up latency after the absolute deadline
  Percentiles exec_us;    // time from wake-up to the end of the automaton's cycle
};

}  // namespace mmca::runtime
