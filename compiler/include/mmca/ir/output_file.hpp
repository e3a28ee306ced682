// Writing an output file without clobbering anything: the one writer of the tree (the IR,
// traces, SVG, JUnit, ...).
//
//   ir::write_output_file("door.ir.json", text);   // throws ir::OutputError (exit 2)
//
// A regular file, or a path that does not exist yet, is replaced atomically: the data goes to a
// temporary file beside it ("<path>.tmp.<pid>"), which is then renamed over the target, so a
// failure never leaves a half-written file. A character device or a FIFO (/dev/stdout,
// /dev/null, a named pipe) is written in place, never replaced, and its write errors are
// reported (/dev/full: "No space left on device"). Any other existing target (a directory, a
// block device, a socket) is refused. The temporary file in flight is registered, so that the
// driver's signal handler removes it (remove_temp_files_on_signal).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace mmca::ir {

/// An output that cannot be written: a usage or I/O error (exit 2). The message names the path.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void write_output_file(const std::string& path, std::string_view data);

/// Removes the temporary files being written right now. Async-signal-safe (unlink only): for
/// a signal handler, which then exits.
void remove_temp_files_on_signal() noexcept;

}  // namespace mmca::ir
