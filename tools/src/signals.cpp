// SIGINT/SIGTERM handling of the driver (signals.hpp).
#include "mmca/tools/signals.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

#include "mmca/ir/output_file.hpp"

namespace mmca::tools {

namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_safe_stop{false};

extern "C" void on_stop_signal(int sig) {
  // A command that stops safely gets one request; a second signal (or any command that did
  // not ask for a safe stop) removes the temporary files and exits. unlink and _exit are
  // async-signal-safe; nothing here allocates.
  if (g_safe_stop.load() && g_signal.exchange(sig) == 0) return;
  ir::remove_temp_files_on_signal();
  ::_exit(exit_status_for_signal(sig));
}

}  // namespace

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking read or sleep returns, and the loop sees the stop
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void enable_safe_stop() {
  g_safe_stop.store(true);
}

int stop_signal() {
  return g_signal.load();
}

}  // namespace mmca::tools
