// SIGINT and SIGTERM for every command: a clean stop, never a half-written file.
//
// By default a signal removes the temporary files being written (ir::write_output_file's) and
// exits 128 + the signal: 130 for SIGINT, 143 for SIGTERM. A command that can stop safely
// (`mmca run`: the safe stop, then its summary with stop_reason "signal") calls
// enable_safe_stop() and polls stop_signal(); a second signal then exits at once.
#pragma once

namespace mmca::tools {

/// Installs the handlers (the driver does, before parsing the command line).
void install_signal_handlers();
/// From now on the first SIGINT/SIGTERM only sets stop_signal(); the command stops itself.
void enable_safe_stop();
/// The signal that asked for a stop (SIGINT or SIGTERM), or 0.
int stop_signal();
/// The exit status after a stop by `signal`: 128 + signal.
constexpr int exit_status_for_signal(int signal) {
  return 128 + signal;
}

}  // namespace mmca::tools
