// bench_monitor: does the live view touch the control thread's timing? The door sample runs
// in real time at 1 kHz on the simulated robot (about 6.3 s to End) three times in one process:
//   none      no monitor
//   server    the monitor serving, no page connected
//   viewers   three WebSocket clients reading every frame and one that never reads (stalled)
// and the table gives the engine's wake-up latency after each deadline (p50/p99/max), the
// overruns and the frames the monitor sent. Run: build/bin/bench_monitor
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "mmca/compiler/compiler.hpp"
#include "mmca/report/monitor.hpp"
#include "mmca/runtime/session.hpp"
#include "mmca/sim/register.hpp"

namespace net = boost::asio;
namespace beast = boost::beast;
using tcp = net::ip::tcp;

namespace {

// A page stand-in: reads frames until the server closes (or never reads, when stalled).
void viewer(unsigned short port, bool stalled, std::atomic<bool>& stop, std::atomic<long>& frames) {
  try {
    net::io_context ioc;
    beast::websocket::stream<tcp::socket> ws(ioc);
    ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    if (stalled) ws.next_layer().set_option(net::socket_base::receive_buffer_size(2048));
    ws.handshake("127.0.0.1", "/ws");
    if (stalled) {
      while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return;
    }
    beast::flat_buffer b;
    while (!stop) {
      ws.read(b);
      b.consume(b.size());
      ++frames;
    }
  } catch (const std::exception&) {
    // the server stopped
  }
}

struct Row {
  const char* name;
  mmca::runtime::CycleStats stats;
  std::uint64_t frames = 0;
  long received = 0;
};

Row run_once(const char* name, std::shared_ptr<const mmca::ir::Program> program, int mode) {
  mmca::runtime::SessionOptions so;
  so.engine.mode = mmca::runtime::ClockMode::RealTime;
  so.automaton.rate_hz = 1000.0;
  mmca::runtime::Session session(program, so);
  std::unique_ptr<mmca::report::Monitor> monitor;
  std::atomic<bool> stop{false};
  std::atomic<long> received{0};
  std::vector<std::thread> clients;
  if (mode > 0) {
    mmca::report::MonitorOptions mo;
    mo.title = "bench";
    monitor = std::make_unique<mmca::report::Monitor>(session.engine(), mo);
    monitor->start();
    session.on_record(
        [m = monitor.get()](const mmca::runtime::TraceRecord& r) { m->on_record(r); });
    if (mode > 1) {
      for (int k = 0; k < 4; ++k)
        clients.emplace_back(viewer, monitor->port(), k == 3, std::ref(stop), std::ref(received));
      while (monitor->viewers() < 4) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  session.run(30.0);
  Row row{name, session.engine().stats(0), monitor ? monitor->frames_sent() : 0, 0};
  stop = true;
  monitor.reset();  // closes the sockets: the reading clients return
  for (auto& c : clients) c.join();
  row.received = received;
  return row;
}

}  // namespace

int main() {
  mmca::sim::register_sim(mmca::runtime::global_primitives(), mmca::runtime::global_interfaces());
  auto compiled = mmca::compiler::compile_file(std::string(MMCA_SOURCE_DIR) +
                                               "/examples/door_opening/door_verified.mmca");
  if (!compiled.program) {
    std::fprintf(stderr, "bench_monitor: the door sample does not compile\n");
    return 1;
  }
  auto program = std::make_shared<const mmca::ir::Program>(std::move(*compiled.program));
  std::vector<Row> rows;
  rows.push_back(run_once("none", program, 0));
  rows.push_back(run_once("server", program, 1));
  rows.push_back(run_once("viewers", program, 2));
  std::printf("door sample, real time, 1 kHz, %u hardware threads\n",
              std::thread::hardware_concurrency());
  std::printf("%-8s %8s %10s %10s %10s %9s %8s %9s\n", "monitor", "cycles", "jit p50us",
              "jit p99us", "jit max us", "overruns", "frames", "received");
  for (const auto& r : rows) {
    std::printf("%-8s %8llu %10.1f %10.1f %10.1f %9llu %8llu %9ld\n", r.name,
                static_cast<unsigned long long>(r.stats.cycles), r.stats.jitter_us.p50,
                r.stats.jitter_us.p99, r.stats.jitter_us.max,
                static_cast<unsigned long long>(r.stats.overruns),
                static_cast<unsigned long long>(r.frames), r.received);
  }
  return 0;
}
