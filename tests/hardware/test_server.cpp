// The hardware server and the network backend on 127.0.0.1: the loopback run against the
// in-process run, CURVE admission, dropped messages, the watchdog, certificates, a dead server.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <chrono>
#include <csignal>  // kill, SIGKILL, SIGTERM (POSIX, through glibc's signal.h)
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>
#include <zmq.hpp>

#include "mmca/hardware/client.hpp"
#include "mmca/hardware/wire.hpp"
#include "mmca/ir/ir_json.hpp"
#include "mmca/runtime/engine.hpp"
#include "mmca/sim/register.hpp"
#include "support.hpp"

using namespace mmca;
using namespace mmca::hardware;
using namespace std::chrono_literals;

namespace {

NetOptions client_options(const test::ServerThread& s, const std::filesystem::path& keys) {
  NetOptions o;
  o.connect = s.endpoint();
  o.keys_dir = keys.string();
  o.rate_hz = 100.0;
  o.watchdog_cycles = 1000;  // 10 s: no hold from a slow test machine unless a test wants one
  o.connect_timeout_ms = 1500;
  o.reply_timeout_ms = 1000;
  return o;
}

ServerOptions server_options(const std::filesystem::path& keys) {
  ServerOptions o;
  o.keys = load_server_keys(keys.string());
  return o;
}

template <class Pred>
bool eventually(Pred p, std::chrono::milliseconds limit = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (p()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return p();
}

std::shared_ptr<const ir::Program> compile_stay(const std::filesystem::path& dir) {
  const auto ir_path = dir / "stay.ir.json";
  const std::string cmd = std::string("cd ") + MMCA_SOURCE_DIR + " && " + MMCA_EXE +
                          " compile examples/stay/stay.mmca -o " + ir_path.string() +
                          " >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return std::make_shared<const ir::Program>(ir::read_ir_file(ir_path.string()));
}

std::vector<runtime::TraceRecord> run_engine(runtime::Interface& iface,
                                             std::shared_ptr<const ir::Program> program,
                                             double seconds) {
  runtime::Engine engine(iface);
  engine.add(std::move(program), {}, runtime::global_primitives());
  std::vector<runtime::TraceRecord> cycles;
  engine.set_trace_sink([&](const runtime::TraceRecord& r) {
    if (r.kind == runtime::TraceKind::Cycle) cycles.push_back(r);
  });
  const runtime::RunResult result = engine.run_for(seconds);
  CHECK_FALSE(result.fault.has_value());
  return cycles;
}

}  // namespace

TEST_CASE("net: a loopback run gives the in-process run's trace, bit for bit", "[net]") {
  const auto dir = test::scratch("loopback_trace");
  test::write_keys(dir);
  sim::register_sim(runtime::global_primitives(), runtime::global_interfaces());
  const auto program = compile_stay(dir);
  const runtime::InterfaceOptions sim_opts{{"scenario", "translate"}};

  // The oracle: the same program against the simulator in this process.
  auto local = runtime::global_interfaces().create("Puma560_XR4000", "sim", sim_opts);
  const auto expected = run_engine(*local, program, 1.5);

  test::ServerThread server(test::sim_driver(sim_opts), server_options(dir));
  NetOptions o = client_options(server, dir);
  o.interface_name = "Puma560_XR4000";
  NetInterface net(o);
  CHECK(net.info().backend == "net");
  CHECK(net.info().command.size() == local->info().command.size());
  CHECK(net.info().probe_columns == local->info().probe_columns);
  const auto got = run_engine(net, program, 1.5);

  REQUIRE(got.size() == expected.size());
  REQUIRE(expected.size() > 100);
  std::size_t differing = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    if (got[k].t_ns != expected[k].t_ns || got[k].node != expected[k].node ||
        got[k].value_count != expected[k].value_count || got[k].values != expected[k].values)
      ++differing;
  }
  CHECK(differing == 0);
  CHECK(net.round_trip().count() == got.size());
  CHECK(server.stats().cycles == got.size());
  CHECK(server.stats().dropped() == 0);
}

TEST_CASE("net: a client with an unknown key or no CURVE keys gets no session", "[net][auth]") {
  const auto dir = test::scratch("auth");
  const auto other = test::scratch("auth_other");
  test::write_keys(dir);
  test::write_keys(other);
  // `other` knows the right server key but its client key is not authorised.
  std::filesystem::copy_file(dir / "server.key", other / "server.key",
                             std::filesystem::copy_options::overwrite_existing);
  test::ServerThread server(test::sim_driver(), server_options(dir));

  NetOptions o = client_options(server, other);
  o.connect_timeout_ms = 500;
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(NetInterface(o), Catch::Contains("no session"));
  CHECK(std::chrono::steady_clock::now() - t0 < 3s);
  CHECK(eventually([&] { return server.stats().auth_denied >= 1; }));

  // A plain (unencrypted) DEALER: the CURVE handshake never completes, nothing is delivered.
  zmq::context_t ctx;
  zmq::socket_t plain(ctx, zmq::socket_type::dealer);
  plain.set(zmq::sockopt::linger, 0);
  plain.connect(server.endpoint());
  std::vector<std::uint8_t> buf(wire::max_message_bytes());
  wire::Hello hello;
  hello.rate_hz = 100;
  wire::Header h;
  h.seq = 1;
  plain.send(zmq::buffer(buf.data(), wire::encode(h, hello, buf)), zmq::send_flags::dontwait);
  zmq::pollitem_t item{plain.handle(), 0, ZMQ_POLLIN, 0};
  CHECK(zmq::poll(&item, 1, 300ms) == 0);
  CHECK(server.stats().sessions == 0);
  CHECK(server.stats().received == 0);

  // With the authorised key the same server admits the client.
  NetInterface ok(client_options(server, dir));
  CHECK(server.stats().sessions == 1);
}

namespace {
// A raw CURVE client speaking the protocol by hand.
struct RawClient {
  zmq::context_t ctx;
  zmq::socket_t s{ctx, zmq::socket_type::dealer};
  std::vector<std::uint8_t> buf = std::vector<std::uint8_t>(wire::max_message_bytes());
  wire::Message in;

  RawClient(const std::string& endpoint, const std::filesystem::path& keys) {
    const ClientKeys k = load_client_keys(keys.string());
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::curve_serverkey, k.server_public_z85);
    s.set(zmq::sockopt::curve_publickey, k.own.public_z85);
    s.set(zmq::sockopt::curve_secretkey, k.own.secret_z85);
    s.connect(endpoint);
  }
  void send(std::span<const std::uint8_t> bytes) {
    s.send(zmq::buffer(bytes.data(), bytes.size()), zmq::send_flags::none);
  }
  bool receive(std::chrono::milliseconds limit = 1000ms) {
    zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, limit) == 0) return false;
    zmq::message_t m;
    (void)s.recv(m);
    return wire::decode({static_cast<const std::uint8_t*>(m.data()), m.size()}, in) ==
           wire::DecodeError::Ok;
  }
};
}  // namespace

TEST_CASE("net: malformed, oversized, replayed and out-of-order messages are dropped and counted",
          "[net][drop]") {
  const auto dir = test::scratch("drops");
  test::write_keys(dir);
  test::ServerThread server(test::sim_driver(), server_options(dir));
  RawClient c(server.endpoint(), dir);

  wire::Hello hello;
  hello.rate_hz = 100;
  hello.watchdog_cycles = 1000;
  wire::Header h;
  h.seq = 1;
  c.send({c.buf.data(), wire::encode(h, hello, c.buf)});
  REQUIRE(c.receive());
  REQUIRE(c.in.header.type == wire::Type::Welcome);
  h.session = c.in.welcome.session;
  h.seq = 2;
  h.type = wire::Type::Activate;
  c.send({c.buf.data(), wire::encode_empty(h, c.buf)});
  REQUIRE(c.receive());
  REQUIRE(c.in.ack.state == wire::SessionState::Active);

  wire::Cycle cycle;
  cycle.t_ns = 10'000'000;
  cycle.t_cmd_ns = 0;
  h.seq = 3;
  const std::size_t n = wire::encode(h, cycle, c.buf);
  const std::vector<std::uint8_t> first(c.buf.begin(), c.buf.begin() + n);
  c.send(first);
  REQUIRE(c.receive());
  CHECK(c.in.header.type == wire::Type::Sample);
  CHECK(c.in.sample.state == wire::SessionState::Active);
  CHECK(server.stats().cycles == 1);

  c.send(first);  // replayed
  h.seq = 2;      // older than the last accepted
  cycle.t_ns = 20'000'000;
  c.send({c.buf.data(), wire::encode(h, cycle, c.buf)});
  std::vector<std::uint8_t> garbage(100, 0xAB);
  c.send(garbage);
  std::vector<std::uint8_t> huge(10000, 0);
  c.send(huge);
  auto nan_cmd = cycle;
  nan_cmd.cmd_mask = 1;
  nan_cmd.values[0][0] = std::numeric_limits<double>::quiet_NaN();
  h.seq = 10;
  c.send({c.buf.data(), wire::encode(h, nan_cmd, c.buf)});
  auto unknown_channel = cycle;
  unknown_channel.cmd_mask = 1u << 5;  // the sim has 2 command channels
  h.seq = 11;
  c.send({c.buf.data(), wire::encode(h, unknown_channel, c.buf)});
  auto old_time = cycle;
  old_time.t_ns = 5'000'000;  // engine time going backwards
  h.seq = 12;
  c.send({c.buf.data(), wire::encode(h, old_time, c.buf)});

  CHECK(eventually([&] { return server.stats().received >= 10; }));
  CHECK_FALSE(c.receive(100ms));  // none of them was answered
  CHECK(server.stats().replayed == 1);
  CHECK(server.stats().out_of_order == 2);
  CHECK(server.stats().oversized == 1);
  CHECK(server.stats().malformed == 3);
  CHECK(server.stats().cycles == 1);  // nothing after the first was executed

  // The session is intact: the next valid cycle runs, and the Sample reports the drops.
  h.seq = 13;
  c.send({c.buf.data(), wire::encode(h, cycle, c.buf)});
  REQUIRE(c.receive());
  CHECK(c.in.sample.state == wire::SessionState::Active);
  CHECK(c.in.sample.dropped == 7);
  CHECK(server.stats().cycles == 2);
}

TEST_CASE("net: a Hello of another protocol version is refused with the reason", "[net]") {
  const auto dir = test::scratch("version");
  test::write_keys(dir);
  test::ServerThread server(test::sim_driver(), server_options(dir));
  RawClient c(server.endpoint(), dir);
  wire::Hello hello;
  hello.rate_hz = 100;
  wire::Header h;
  h.seq = 1;
  h.version = 2;
  c.send({c.buf.data(), wire::encode(h, hello, c.buf)});
  REQUIRE(c.receive());
  CHECK(c.in.header.type == wire::Type::Error);
  CHECK(c.in.ack.code == static_cast<std::uint32_t>(wire::ErrorCode::VersionMismatch));
  CHECK(std::string(c.in.ack.text.data()).find("version 2") != std::string::npos);
  CHECK(server.stats().sessions == 0);
}

TEST_CASE("net: a silent client makes the server hold within the watchdog window", "[net][wd]") {
  const auto dir = test::scratch("watchdog");
  test::write_keys(dir);
  test::ServerThread server(test::sim_driver(), server_options(dir));
  NetOptions o = client_options(server, dir);
  o.rate_hz = 1000.0;
  o.watchdog_cycles = 50;  // 50 ms
  NetInterface net(o);
  CHECK(net.watchdog_cycles() == 50);
  runtime::State measured(net.info().sensors);
  runtime::State desired(net.info().command);
  double t = 0.0;
  for (int k = 0; k < 20; ++k, t += 1e-3) {
    REQUIRE(net.read(t, measured));
    net.write(t, desired);
  }
  const auto silent_since = std::chrono::steady_clock::now();
  REQUIRE(eventually([&] { return server.stats().watchdog_holds == 1; }));
  const auto held_after = std::chrono::steady_clock::now() - silent_since;
  CHECK(held_after >= 50ms);
  CHECK(held_after < 50ms + 250ms);  // the server's poll wakes at the window's end
  CHECK(server.stats().holds == 1);

  // A held server executes nothing until the client re-activates explicitly.
  const auto cycles = server.stats().cycles.load();
  CHECK_THROWS_WITH(net.read(t, measured), Catch::Contains("holds the robot"));
  CHECK(server.stats().cycles == cycles);
  net.activate();
  t += 1e-3;
  CHECK(net.read(t, measured));
  CHECK(server.stats().cycles == cycles + 1);
}

TEST_CASE("net: with --require-certificate only a certified IR hash gets a session",
          "[net][cert]") {
  const auto dir = test::scratch("cert");
  test::write_keys(dir);
  Sha256 good{};
  good.fill(0x11);
  Sha256 other{};
  other.fill(0x22);
  ServerOptions so = server_options(dir);
  so.require_certificate = true;
  so.certificates = {good};
  test::ServerThread server(test::sim_driver(), so);
  NetOptions o = client_options(server, dir);
  CHECK_THROWS_WITH(NetInterface(o), Catch::Contains("certificate is required"));
  o.ir_sha256 = other;
  CHECK_THROWS_WITH(NetInterface(o), Catch::Contains("not accepted"));
  CHECK(server.stats().refused == 2);
  o.ir_sha256 = good;
  NetInterface ok(o);
  CHECK(server.stats().sessions == 1);
}

TEST_CASE("net: a program for another interface is refused by the server", "[net]") {
  const auto dir = test::scratch("iface");
  test::write_keys(dir);
  test::ServerThread server(test::sim_driver(), server_options(dir));
  NetOptions o = client_options(server, dir);
  o.interface_name = "Kuka_LBR";
  CHECK_THROWS_WITH(NetInterface(o), Catch::Contains("not Kuka_LBR"));
}

TEST_CASE("net: a killed hw-server ends the client's run in a safe stop in bounded time",
          "[net][kill]") {
  const auto dir = test::scratch("kill_server");
  test::write_keys(dir);
  const auto err = dir / "server.err";
  const int pid =
      test::spawn_shell("exec " + std::string(MMCA_EXE) + " hw-server --keys " + dir.string() +
                        " --listen 'tcp://127.0.0.1:*' --duration 60 2>" + err.string());
  REQUIRE(pid > 0);
  const std::string endpoint = test::wait_for_endpoint(err);
  REQUIRE_FALSE(endpoint.empty());

  sim::register_sim(runtime::global_primitives(), runtime::global_interfaces());
  const auto program = compile_stay(dir);
  NetOptions o;
  o.connect = endpoint;
  o.keys_dir = dir.string();
  o.reply_timeout_ms = 100;
  o.watchdog_cycles = 1000;
  NetInterface net(o);
  runtime::EngineOptions eo;
  eo.interface_miss_limit = 5;
  runtime::Engine engine(net, eo);
  engine.add(program, {}, runtime::global_primitives());
  REQUIRE_FALSE(engine.run_for(0.2).fault.has_value());

  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const runtime::RunResult r = engine.run_for(10.0);
  const auto took = std::chrono::steady_clock::now() - t0;
  REQUIRE(r.fault.has_value());
  CHECK(r.fault->kind == runtime::FaultKind::InterfaceTimeout);
  CHECK_THAT(r.fault->message, Catch::Contains("stopped answering"));
  CHECK(took < 5 * 100ms + 1500ms);  // five missed replies of 100 ms, plus slack
}
