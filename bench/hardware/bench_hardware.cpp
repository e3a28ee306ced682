// bench_hardware [--cycles N]: loopback round trips, paced by absolute-deadline sleeps.
//
//   bare REQ/REP plain   zmq REQ -> REP, 1072-byte request, 1328-byte reply (the sizes of a Cycle
//                        and a Sample), no encryption: the limit of the transport
//   bare REQ/REP CURVE   the same with CURVE on both sockets
//   mmca net, null       NetInterface::read+write against hw-server's Server with a driver that
//                        does nothing (protocol + CURVE + validation)
//   mmca net, sim        the same with the sim driver (adds the simulator's step)
// A cycle overruns when its round trip ends after the next deadline.
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "mmca/hardware/client.hpp"
#include "mmca/hardware/drivers.hpp"
#include "mmca/hardware/keys.hpp"
#include "mmca/hardware/server.hpp"
#include "mmca/hardware/wire.hpp"

using namespace mmca;

namespace {

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

struct Row {
  std::string name;
  double p50 = 0, p99 = 0, max = 0;
  int overruns = 0;
};

/// Runs `cycle` n times at rate_hz; records each round trip (us).
Row paced(const std::string& name, double rate_hz, int n, const std::function<void()>& cycle) {
  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(n));
  const auto period = static_cast<std::int64_t>(1e9 / rate_hz);
  std::int64_t next = now_ns() + period;
  Row r{name};
  for (int k = 0; k < n; ++k) {
    sleep_until(next);
    const std::int64_t t0 = now_ns();
    cycle();
    const std::int64_t t1 = now_ns();
    rtt.push_back(static_cast<double>(t1 - t0) * 1e-3);
    next += period;
    if (t1 > next) {
      ++r.overruns;
      while (next < t1) next += period;  // skip missed deadlines, as the engine does
    }
  }
  std::sort(rtt.begin(), rtt.end());
  r.p50 = rtt[rtt.size() / 2];
  r.p99 = rtt[std::min(rtt.size() - 1, static_cast<std::size_t>(0.99 * rtt.size()))];
  r.max = rtt.back();
  return r;
}

class NullDriver final : public runtime::Driver {
 public:
  NullDriver() {
    info_.name = "null";
    info_.interface = "Puma560_XR4000";
    info_.command = {{"arm", 6, 0.0}, {"platform", 3, 10.0}};
    info_.sensors = {{"arm", 6, 0.0}, {"platform", 3, 0.0}, {"base_cmd", 3, 0.0}};
  }
  const runtime::DriverInfo& info() const override { return info_; }
  void configure(const runtime::InterfaceOptions&) override {}
  void activate() override {}
  bool read(double t, runtime::State& m) override {
    for (int c = 0; c < m.channel_count(); ++c) {
      m.set_updated(c);
      m.set_stamp(c, t);
    }
    return true;
  }
  void write(double, const runtime::State&) override {}
  void deactivate() override {}
  void hold(std::string_view) noexcept override {}

 private:
  runtime::DriverInfo info_;
};

// A bare REP echo server with fixed reply size, on its own thread.
Row bare_loop(const std::string& name, bool curve, const hardware::KeyPair& server,
              const hardware::KeyPair& client, double rate_hz, int n) {
  zmq::context_t ctx;
  zmq::socket_t rep(ctx, zmq::socket_type::rep);
  rep.set(zmq::sockopt::linger, 0);
  if (curve) {
    rep.set(zmq::sockopt::curve_server, 1);
    rep.set(zmq::sockopt::curve_secretkey, server.secret_z85);
  }
  rep.bind("tcp://127.0.0.1:*");
  const std::string ep = rep.get(zmq::sockopt::last_endpoint);
  std::atomic<bool> stop{false};
  std::thread t([&] {
    std::vector<std::uint8_t> reply(24 +
                                    hardware::wire::payload_bytes(hardware::wire::Type::Sample));
    while (!stop) {
      zmq::pollitem_t item{rep.handle(), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, std::chrono::milliseconds(20)) == 0) continue;
      zmq::message_t m;
      (void)rep.recv(m);
      rep.send(zmq::buffer(reply), zmq::send_flags::none);
    }
  });
  zmq::socket_t req(ctx, zmq::socket_type::req);
  req.set(zmq::sockopt::linger, 0);
  if (curve) {
    req.set(zmq::sockopt::curve_serverkey, server.public_z85);
    req.set(zmq::sockopt::curve_publickey, client.public_z85);
    req.set(zmq::sockopt::curve_secretkey, client.secret_z85);
  }
  req.connect(ep);
  std::vector<std::uint8_t> request(24 +
                                    hardware::wire::payload_bytes(hardware::wire::Type::Cycle));
  auto once = [&] {
    req.send(zmq::buffer(request), zmq::send_flags::none);
    zmq::message_t m;
    (void)req.recv(m);
  };
  for (int k = 0; k < 200; ++k) once();  // warm-up: connection and handshake
  Row r = paced(name, rate_hz, n, once);
  stop = true;
  t.join();
  return r;
}

Row net_loop(const std::string& name, std::unique_ptr<runtime::Driver> driver,
             const std::string& keys, double rate_hz, int n) {
  hardware::ServerOptions so;
  so.listen = "tcp://127.0.0.1:*";
  so.keys = hardware::load_server_keys(keys);
  hardware::Server server(std::move(driver), so);
  std::atomic<bool> stop{false};
  std::thread t([&] { server.serve(stop); });
  Row r{name};
  {
    hardware::NetOptions o;
    o.connect = server.endpoint();
    o.keys_dir = keys;
    o.rate_hz = rate_hz;
    o.watchdog_cycles = 1000000;
    hardware::NetInterface net(o);
    runtime::State measured(net.info().sensors), desired(net.info().command);
    desired.set_updated(0);
    double t_s = 0.0;
    const double dt = 1.0 / rate_hz;
    auto once = [&] {
      t_s += dt;
      if (!net.read(t_s, measured)) std::fprintf(stderr, "bench: a reply timed out\n");
      net.write(t_s, desired);
    };
    for (int k = 0; k < 200; ++k) once();
    r = paced(name, rate_hz, n, once);
  }
  stop = true;
  t.join();
  return r;
}

void print(const Row& r, double bare_p99) {
  std::printf("| %-22s | %8.1f | %8.1f | %8.1f | %9d | %5.2f |\n", r.name.c_str(), r.p50, r.p99,
              r.max, r.overruns, bare_p99 > 0 ? r.p99 / bare_p99 : 0.0);
}

void write_keys(const std::string& dir, const hardware::KeyPair& s, const hardware::KeyPair& c) {
  std::string cmd = "mkdir -p " + dir;
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("mkdir " + dir);
  auto put = [&](const std::string& f, const std::string& v, bool secret) {
    const std::string p = dir + "/" + f;
    FILE* fp = std::fopen(p.c_str(), "w");
    if (fp == nullptr) throw std::runtime_error("cannot write " + p);
    std::fprintf(fp, "%s\n", v.c_str());
    std::fclose(fp);
    ::chmod(p.c_str(), secret ? 0600 : 0644);
  };
  put("server.key", s.public_z85, false);
  put("server.key_secret", s.secret_z85, true);
  put("client.key", c.public_z85, false);
  put("client.key_secret", c.secret_z85, true);
  put("authorized_clients", c.public_z85, false);
}

}  // namespace

int main(int argc, char** argv) {
  int n = 5000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--cycles") == 0) n = std::max(100, std::atoi(argv[i + 1]));
  const hardware::KeyPair server = hardware::generate_keypair();
  const hardware::KeyPair client = hardware::generate_keypair();
  const std::string keys = "/tmp/mmca_bench_hardware_keys." + std::to_string(::getpid());
  write_keys(keys, server, client);

  std::printf("round trip per cycle over 127.0.0.1 at 1 kHz, %d cycles each (us)\n\n", n);
  std::printf("| %-22s | %8s | %8s | %8s | %9s | %5s |\n", "loop", "p50", "p99", "max", "overruns",
              "/bare");
  std::printf("|------------------------|----------|----------|----------|-----------|-------|\n");
  const Row plain = bare_loop("bare REQ/REP plain", false, server, client, 1000.0, n);
  const Row curve = bare_loop("bare REQ/REP CURVE", true, server, client, 1000.0, n);
  const Row null =
      net_loop("mmca net, null driver", std::make_unique<NullDriver>(), keys, 1000.0, n);
  runtime::DriverRegistry drivers;
  hardware::register_builtin_drivers(drivers);
  auto sim = drivers.create("sim");
  sim->configure({});
  const Row simr = net_loop("mmca net, sim driver", std::move(sim), keys, 1000.0, n);
  print(plain, curve.p99);
  print(curve, curve.p99);
  print(null, curve.p99);
  print(simr, curve.p99);
  std::printf("\n(/bare: p99 over the bare CURVE loop's p99)\n\n");

  std::printf("largest rate without overruns (mmca net, null driver, 2000 cycles per rate)\n\n");
  std::printf("| rate (Hz) | p50 (us) | p99 (us) | max (us) | overruns |\n");
  std::printf("|-----------|----------|----------|----------|----------|\n");
  double best = 0;
  for (double rate : {1000.0, 2000.0, 5000.0, 10000.0, 20000.0, 50000.0}) {
    const Row r = net_loop("", std::make_unique<NullDriver>(), keys, rate, 2000);
    std::printf("| %9.0f | %8.1f | %8.1f | %8.1f | %8d |\n", rate, r.p50, r.p99, r.max, r.overruns);
    if (r.overruns == 0) best = rate;
  }
  std::printf("\nlargest rate sustained without overruns: %.0f Hz\n", best);
  std::string rm = "rm -rf " + keys;
  return std::system(rm.c_str()) == 0 ? 0 : 1;
}
