// Waiting for a condition instead of sleeping a fixed time: a test that sleeps 300 ms and then
// acts races against a loaded machine (ctest -j at load 7 took longer than that to start a
// child). These poll the condition; the limit only bounds how long a broken case hangs.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <csignal>  // SIGINT, SIGTERM (POSIX, through glibc's signal.h)
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <system_error>
#include <thread>

namespace mmca::test {

/// Polls `ready()` every 2 ms until it holds (true) or `limit` has passed (false).
template <class Pred>
bool wait_for(Pred ready, std::chrono::milliseconds limit = std::chrono::seconds(60)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return ready();
}

/// Whether process `pid` runs the program `exe` (has completed its exec) and has handlers
/// installed for all of `signals` (the SigCgt mask of /proc/PID/status: bit n-1 for signal n).
/// Both are needed: a forked child inherits the parent's handlers (Catch2 catches SIGINT and
/// SIGTERM) until exec resets them. False when the process is gone.
inline bool runs_with_handlers(pid_t pid, const std::filesystem::path& exe,
                               std::initializer_list<int> signals) {
  const std::filesystem::path proc = "/proc/" + std::to_string(pid);
  std::error_code ec;
  if (!std::filesystem::equivalent(std::filesystem::read_symlink(proc / "exe", ec), exe, ec))
    return false;
  std::ifstream status(proc / "status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("SigCgt:", 0) != 0) continue;
    const std::uint64_t mask = std::stoull(line.substr(7), nullptr, 16);
    for (int s : signals)
      if ((mask >> (s - 1) & 1U) == 0) return false;
    return true;
  }
  return false;
}

}  // namespace mmca::test
