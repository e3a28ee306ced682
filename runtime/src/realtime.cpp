#include "mmca/runtime/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <ctime>  // clock_nanosleep, CLOCK_MONOTONIC (POSIX, through glibc's time.h)

namespace mmca::runtime {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

namespace {
// Touch a stack region now, so that the control loop's stack pages are resident (and locked
// when mlockall succeeded) before the first deadline.
void prefault_stack() {
  constexpr std::size_t kBytes = 256 * 1024;
  unsigned char buffer[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) buffer[i] = 0;
  // Keep the stores: the compiler may not drop a buffer whose address escapes.
  asm volatile("" : : "r"(buffer) : "memory");
}
}  // namespace

RealtimeReport enter_realtime(bool want_fifo, int priority, bool want_lock) {
  RealtimeReport r;
  r.requested_fifo = want_fifo;
  r.requested_lock = want_lock;
  if (want_lock) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.note += std::string("mlockall failed (") + std::strerror(errno) +
                "): memory may be paged; raise RLIMIT_MEMLOCK or grant CAP_IPC_LOCK. ";
    }
  }
  if (want_fifo) {
    sched_param sp{};
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    sp.sched_priority = priority < lo ? lo : priority > hi ? hi : priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      r.fifo = true;
      r.priority = sp.sched_priority;
    } else {
      r.note += std::string("SCHED_FIFO not granted (") + std::strerror(rc) +
                "): running at normal priority, jitter will follow the load; grant CAP_SYS_NICE "
                "or an rtprio limit. ";
    }
  }
  prefault_stack();
  if (!r.note.empty() && r.note.back() == ' ') r.note.pop_back();
  return r;
}

}  // namespace mmca::runtime
