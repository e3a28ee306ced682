#include "mmca/hardware/client.hpp"

#include <cmath>
#include <cstring>
#include <vector>
#include <zmq.hpp>

#include "mmca/hardware/keys.hpp"
#include "mmca/hardware/wire.hpp"
#include "mmca/ir/bounds.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/runtime/realtime.hpp"

namespace mmca::hardware {
namespace {

std::string text_of(const wire::Ack& a) {
  return {a.text.data(), wire::name_length(a.text)};
}

std::string name_of(const wire::Name& n) {
  return {n.data(), wire::name_length(n)};
}

int parse_int(const std::string& key, const std::string& v, int lo, int hi) {
  std::size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || x < lo || x > hi) {
    throw std::invalid_argument("net option " + key + "=" + v + ": expected an integer in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return x;
}

}  // namespace

NetOptions net_options_from(const runtime::InterfaceOptions& options) {
  NetOptions o;
  for (const auto& [k, v] : options) {
    if (k == "connect") {
      o.connect = v;
    } else if (k == "keys") {
      o.keys_dir = v;
    } else if (k == "rate") {
      o.rate_hz = ir::parse_bounded("net option rate", v, {ir::kMinRateHz, ir::kMaxRateHz, "Hz"});
    } else if (k == "watchdog") {
      o.watchdog_cycles = parse_int(k, v, 0, 1000000);
    } else if (k == "connect_timeout_ms") {
      o.connect_timeout_ms = parse_int(k, v, 1, 600000);
    } else if (k == "reply_timeout_ms") {
      o.reply_timeout_ms = parse_int(k, v, 1, 600000);
    } else {
      throw std::invalid_argument("unknown net option '" + k +
                                  "' (connect, keys, rate, watchdog, connect_timeout_ms, "
                                  "reply_timeout_ms)");
    }
  }
  return o;
}

struct NetInterface::Impl {
  explicit Impl(NetOptions o) : options(std::move(o)) {}
  NetOptions options;
  zmq::context_t ctx{1};
  zmq::socket_t sock{ctx, zmq::socket_type::dealer};
  runtime::InterfaceInfo info;
  std::string driver;
  std::uint32_t session = 0;
  std::uint64_t seq = 0;
  int watchdog = 0;
  std::vector<std::uint8_t> out = std::vector<std::uint8_t>(wire::max_message_bytes());
  wire::Message in;
  wire::Cycle cycle;  // the next request; write() fills its command part
  std::array<double, wire::kMaxProbes> probes{};
  runtime::LatencyHistogram rtt;
  std::uint64_t late = 0;
  std::uint64_t server_dropped = 0;
  bool stopped = false;
  bool active = false;  // Activate is sent with the first cycle: the watchdog starts there

  wire::Header next_header() {
    wire::Header h;
    h.session = session;
    h.seq = ++seq;
    return h;
  }
  void send(std::size_t n) { sock.send(zmq::buffer(out.data(), n), zmq::send_flags::dontwait); }

  // Waits up to timeout_ms for the reply to request `want`; replies to older requests (late
  // ones) and undecodable ones are discarded. False on timeout.
  bool await(std::uint64_t want, int timeout_ms) {
    const std::int64_t deadline =
        runtime::monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * 1000000;
    while (true) {
      const std::int64_t left = deadline - runtime::monotonic_ns();
      if (left <= 0) return false;
      zmq::pollitem_t item{sock.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::milliseconds(std::max<std::int64_t>(1, left / 1000000)));
      if ((item.revents & ZMQ_POLLIN) == 0) continue;
      zmq::message_t m;
      if (!sock.recv(m, zmq::recv_flags::dontwait)) continue;
      const auto e = wire::decode({static_cast<const std::uint8_t*>(m.data()), m.size()}, in);
      if (e != wire::DecodeError::Ok) continue;
      if (in.header.seq == want) return true;
      ++late;
    }
  }

  // A control request (Activate, Hold, Deactivate) and its Ack; throws NetError on refusal.
  void control(wire::Type type, int timeout_ms) {
    wire::Header h = next_header();
    h.type = type;
    send(wire::encode_empty(h, out));
    if (!await(h.seq, timeout_ms))
      throw NetError("hw-server at " + options.connect + " did not answer within " +
                     std::to_string(timeout_ms) + " ms");
    if (in.header.type == wire::Type::Error) throw NetError("hw-server: " + text_of(in.ack));
  }

  void handshake();
};

void NetInterface::Impl::handshake() {
  const ClientKeys keys = load_client_keys(options.keys_dir);
  sock.set(zmq::sockopt::linger, 0);
  sock.set(zmq::sockopt::curve_serverkey, keys.server_public_z85);
  sock.set(zmq::sockopt::curve_publickey, keys.own.public_z85);
  sock.set(zmq::sockopt::curve_secretkey, keys.own.secret_z85);
  sock.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(64 * 1024));
  try {
    sock.connect(options.connect);
  } catch (const zmq::error_t& e) {
    throw NetError("cannot connect to " + options.connect + ": " + e.what());
  }
  wire::Hello hello;
  hello.rate_hz = options.rate_hz;
  hello.watchdog_cycles = static_cast<std::uint32_t>(options.watchdog_cycles);
  if (options.ir_sha256) {
    hello.has_certificate = 1;
    hello.ir_sha256 = *options.ir_sha256;
  }
  wire::set_name(hello.interface, options.interface_name.c_str());
  wire::Header h = next_header();
  send(wire::encode(h, hello, out));
  if (!await(h.seq, options.connect_timeout_ms)) {
    throw NetError("no session with hw-server at " + options.connect + ": no answer within " +
                   std::to_string(options.connect_timeout_ms) +
                   " ms (server down, or the CURVE handshake was refused: is this client's key "
                   "in the server's authorized_clients, and server.key the server's?)");
  }
  if (in.header.type == wire::Type::Error)
    throw NetError("hw-server refused the session: " + text_of(in.ack));
  if (in.header.type != wire::Type::Welcome)
    throw NetError("hw-server answered Hello with an unexpected message");
  const wire::Welcome& w = in.welcome;
  session = w.session;
  watchdog = static_cast<int>(w.watchdog_cycles);
  driver.assign(w.driver.data(), wire::name_length(w.driver));
  info.name.assign(w.interface.data(), wire::name_length(w.interface));
  info.backend = "net";
  for (int i = 0; i < w.n_command; ++i)
    info.command.push_back(
        {name_of(w.command[i].name), static_cast<int>(w.command[i].size), w.command[i].rate_hz});
  for (int i = 0; i < w.n_sensors; ++i)
    info.sensors.push_back(
        {name_of(w.sensors[i].name), static_cast<int>(w.sensors[i].size), w.sensors[i].rate_hz});
  for (int i = 0; i < w.n_probes; ++i) info.probe_columns.push_back(name_of(w.probes[i]));
}

NetInterface::NetInterface(NetOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  try {
    impl_->handshake();
  } catch (const KeyError& e) {
    throw NetError(e.what());
  } catch (const zmq::error_t& e) {
    throw NetError(std::string("ZeroMQ: ") + e.what());
  }
}

NetInterface::~NetInterface() {
  // Orderly end of the session (the server deactivates the driver); best effort.
  if (!impl_->stopped) {
    try {
      impl_->control(wire::Type::Deactivate, 200);
    } catch (const std::exception&) {
    }
  }
}

const runtime::InterfaceInfo& NetInterface::info() const {
  return impl_->info;
}

bool NetInterface::read(double t_s, runtime::State& measured) {
  Impl& m = *impl_;
  if (!m.active) {
    m.control(wire::Type::Activate, m.options.connect_timeout_ms);
    m.active = true;
  }
  m.cycle.t_ns = std::llround(t_s * 1e9);
  if (m.cycle.cmd_mask == 0) m.cycle.t_cmd_ns = m.cycle.t_ns;
  wire::Header h = m.next_header();
  const std::int64_t t0 = runtime::monotonic_ns();
  m.send(wire::encode(h, m.cycle, m.out));
  m.cycle.cmd_mask = 0;  // sent (a lost request's command is superseded by the next one)
  if (!m.await(h.seq, m.options.reply_timeout_ms)) return false;
  m.rtt.record(runtime::monotonic_ns() - t0);
  if (m.in.header.type == wire::Type::Error) throw NetError("hw-server: " + text_of(m.in.ack));
  if (m.in.header.type != wire::Type::Sample) return false;
  const wire::Sample& s = m.in.sample;
  m.server_dropped = s.dropped;
  if (s.state == wire::SessionState::Held)
    throw NetError(
        "hw-server holds the robot (its watchdog or a driver fault): re-activate "
        "explicitly");
  if (s.state != wire::SessionState::Active) throw NetError("hw-server: the session is inactive");
  for (int c = 0; c < measured.channel_count(); ++c) {
    // Values and stamps of every channel, as the driver left them (a stale channel keeps its
    // last value there too); the flag says which are fresh.
    measured.set_updated(c, (s.updated_mask >> c & 1u) != 0);
    measured.set_stamp(c, s.stamps[c]);
    for (int i = 0; i < measured.size(c); ++i) measured.at(c, i) = s.values[c][i];
  }
  m.probes = s.probes;
  return s.answered != 0;
}

void NetInterface::write(double t_s, const runtime::State& desired) {
  Impl& m = *impl_;
  m.cycle.t_cmd_ns = std::llround(t_s * 1e9);
  m.cycle.cmd_mask = 0;
  for (int c = 0; c < desired.channel_count(); ++c) {
    if (!desired.updated(c)) continue;
    m.cycle.cmd_mask |= 1u << c;
    for (int i = 0; i < desired.size(c); ++i) m.cycle.values[c][i] = desired.at(c, i);
  }
}

void NetInterface::safe_stop(double /*t_s*/, std::string_view /*reason*/) noexcept {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  try {
    m.control(wire::Type::Hold, 200);
  } catch (const std::exception&) {
    // The server is gone or refuses: its watchdog holds the robot.
  }
}

void NetInterface::probe(std::span<double> out) const {
  for (std::size_t i = 0; i < out.size() && i < impl_->probes.size(); ++i)
    out[i] = impl_->probes[i];
}

const runtime::LatencyHistogram& NetInterface::round_trip() const {
  return impl_->rtt;
}
std::uint64_t NetInterface::late_replies() const {
  return impl_->late;
}
std::uint64_t NetInterface::server_dropped() const {
  return impl_->server_dropped;
}
std::string NetInterface::driver_name() const {
  return impl_->driver;
}
int NetInterface::watchdog_cycles() const {
  return impl_->watchdog;
}

void NetInterface::activate() {
  impl_->control(wire::Type::Activate, impl_->options.connect_timeout_ms);
  impl_->active = true;
  impl_->stopped = false;
}

}  // namespace mmca::hardware
