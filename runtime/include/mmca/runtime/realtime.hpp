// Real-time plumbing for the control thread: the monotonic clock, absolute-deadline sleeps and
// the optional SCHED_FIFO priority and locked memory (each reported, never required).
#pragma once

#include <cstdint>
#include <string>

namespace mmca::runtime {

/// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns();
/// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until `deadline_ns`, resumed after signals.
void sleep_until_ns(std::int64_t deadline_ns);

struct RealtimeReport {
  bool requested_fifo = false;
  bool fifo = false;  // the calling thread runs SCHED_FIFO
  int priority = 0;
  bool requested_lock = false;
  bool memory_locked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  std::string note;            // what was not granted and why (empty when all was)
};

/// Applies what is asked to the calling thread / process and reports what was granted.
/// Also pre-faults a stack region so the first cycles do not take page faults.
RealtimeReport enter_realtime(bool want_fifo, int priority, bool want_lock);

}  // namespace mmca::runtime
