// The live view of `mmca run --monitor`: a small HTTP + WebSocket server (Boost.Beast) that
// serves one page (the automaton graph with the active node highlighted, the last events, the
// cycle statistics and live plots of the channels) and pushes a snapshot to every connected
// page at a fixed rate (default 20 Hz).
//
// Read-only: it answers GET / (the page), GET /state (one snapshot, JSON) and the WebSocket
// upgrade on /ws; it accepts no command (messages from a page are read and dropped, any other
// method is 405). Loopback by default.
//
// The control thread is never touched: snapshots come from the engine's access functions
// (status(), stats(): seqlock and atomic reads) on the monitor's own thread, and the channel
// values from the trace records the caller forwards with on_record() (the engine calls its
// trace sink off the control thread in RealTime mode). Each viewer holds at most one frame in
// flight and one waiting (a newer frame replaces the waiting one), so a stalled or slow viewer
// costs one buffer and no time; a viewer that disconnects is dropped.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mmca/runtime/engine.hpp"

namespace mmca::report {

struct MonitorOptions {
  std::string address = "127.0.0.1";
  unsigned short port = 0;  // 0: any free port (see Monitor::port())
  double rate_hz = 20.0;    // snapshots per second pushed to each page
  std::string title;        // shown on the page
  std::string graph_svg;    // the <svg> of report::to_dot(..., {ids = true}) rendered
  int automaton = 0;        // the engine's automaton shown
};

/// Splits "HOST:PORT", "PORT" or "" (defaults) into options; false on a malformed value.
bool parse_listen_address(const std::string& text, MonitorOptions& options);

class Monitor {
 public:
  /// `engine` must outlive the monitor.
  Monitor(const runtime::Engine& engine, MonitorOptions options);
  ~Monitor();
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  /// Binds and starts serving on its own thread. Throws std::runtime_error (address in use,
  /// not an address).
  void start();
  /// Stops serving and joins the thread (also done by the destructor).
  void stop();
  unsigned short port() const { return port_.load(); }

  /// Forwards a trace record (any thread but the control thread; cheap: a copy under a
  /// mutex only the monitor shares). Cycle records update the plotted values, transitions the
  /// event list.
  void on_record(const runtime::TraceRecord& record);

  std::size_t viewers() const;
  std::uint64_t frames_sent() const { return frames_.load(); }

  /// The snapshot the pages receive (JSON text), built from the engine's access functions.
  std::string snapshot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<unsigned short> port_{0};
  std::atomic<std::uint64_t> frames_{0};
};

/// The live page (self-contained: its script opens ws://<host>/ws on the page's own host).
std::string live_page(const std::string& title, const std::string& graph_svg);

}  // namespace mmca::report
