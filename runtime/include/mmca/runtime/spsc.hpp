// A bounded single-producer single-consumer queue without locks: the handoff between the control
// thread and the rest of the program (reconfiguration requests in, retired objects and trace
// records out). Storage is allocated once at construction; push and pop never allocate, never
// block, and touch only two atomics (acquire/release), so the control cycle can use them.
#pragma once

#include <atomic>
#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

namespace mmca::runtime {

template <class T>
class SpscQueue {
 public:
  /// capacity is rounded up to a power of two (at least 2).
  explicit SpscQueue(std::size_t capacity = 16) {
    std::size_t n = 2;
    while (n < capacity) n <<= 1;
    slots_.resize(n);
    mask_ = n - 1;
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  /// Producer side. False when full (the value is not enqueued).
  bool try_push(const T& value) {
    return try_emplace([&](T& slot) { slot = value; });
  }
  /// Producer side, moving: ownership (e.g. a std::unique_ptr) passes to the queue. False when
  /// full, and then `value` is left untouched, so the caller still owns it.
  bool try_push(T&& value) {
    return try_emplace([&](T& slot) { slot = std::move(value); });
  }
  /// Producer side, in place: `fill(T& slot)` writes the value into its slot (no copy of a
  /// whole T). False when full (fill is not called).
  template <class F>
  bool try_emplace(F&& fill) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    fill(slots_[head & mask_]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer side, in place: calls `use(const T&)` for every queued value; returns how many.
  template <class F>
  std::size_t drain(F&& use) {
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t n = head - tail;
    for (; tail != head; ++tail) {
      use(static_cast<const T&>(slots_[tail & mask_]));
      tail_.store(tail + 1, std::memory_order_release);
    }
    return n;
  }
  /// Consumer side. False when empty.
  bool try_pop(T& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = std::move(slots_[tail & mask_]);  // a moved-from slot is reassigned on its next push
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  bool empty() const {
    return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
  }
  std::size_t capacity() const { return mask_ + 1; }

 private:
  std::vector<T> slots_;
  std::size_t mask_ = 1;
  alignas(64) std::atomic<std::size_t> head_{0};  // written by the producer
  alignas(64) std::atomic<std::size_t> tail_{0};  // written by the consumer
};

}  // namespace mmca::runtime
