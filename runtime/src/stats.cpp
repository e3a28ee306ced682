#include "mmca/runtime/stats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace mmca::runtime {

int LatencyHistogram::bin_of(std::int64_t ns) {
  if (ns < kSub) return ns < 0 ? 0 : static_cast<int>(ns);
  const auto v = static_cast<std::uint64_t>(ns);
  const int e = 63 - std::countl_zero(v);  // floor(log2 v) >= 6
  const int sub = static_cast<int>((v >> (e - 6)) & (kSub - 1));
  const int bin = kSub + (e - 6) * kSub + sub;
  return std::min(bin, kBins - 1);
}

double LatencyHistogram::bin_low(int bin) {
  if (bin < kSub) return bin;
  const int e = (bin - kSub) / kSub + 6;
  const int sub = (bin - kSub) % kSub;
  return std::ldexp(static_cast<double>(kSub + sub), e - 6);
}

double LatencyHistogram::bin_high(int bin) {
  if (bin < kSub) return bin + 1;
  const int e = (bin - kSub) / kSub + 6;
  return bin_low(bin) + std::ldexp(1.0, e - 6);
}

void LatencyHistogram::record(std::int64_t ns) {
  auto& b = bins_[static_cast<std::size_t>(bin_of(ns))];
  // Single writer: a load and a store instead of a locked read-modify-write.
  b.store(b.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (ns > max_.load(std::memory_order_relaxed)) max_.store(ns, std::memory_order_relaxed);
}

void LatencyHistogram::reset() {
  for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_.store(0, std::memory_order_relaxed);
}

double LatencyHistogram::quantile_ns(double p) const {
  std::uint64_t total = 0;
  for (const auto& b : bins_) total += b.load(std::memory_order_relaxed);
  if (total == 0) return 0.0;
  p = std::clamp(p, 0.0, 1.0);
  // Smallest value v with at least ceil(p * total) samples <= v.
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(total))));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
    if (seen >= rank) {
      const double mid = i < kSub ? static_cast<double>(i) : 0.5 * (bin_low(i) + bin_high(i));
      return std::min(mid, static_cast<double>(max_ns()));
    }
  }
  return static_cast<double>(max_ns());
}

}  // namespace mmca::runtime
