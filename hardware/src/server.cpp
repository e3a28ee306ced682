#include "mmca/hardware/server.hpp"

#include <algorithm>
#include <cstring>
#include <random>
#include <stdexcept>
#include <zmq.hpp>

#include "mmca/hardware/wire.hpp"
#include "mmca/runtime/realtime.hpp"
#include "mmca/runtime/state.hpp"

namespace mmca::hardware {
namespace {

constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";  // fixed by the ZAP RFC (27)

}  // namespace

struct Server::Impl {
  Impl(std::unique_ptr<runtime::Driver> d, ServerOptions o, ServerStats& s)
      : driver(std::move(d)), options(std::move(o)), stats(s) {}

  std::unique_ptr<runtime::Driver> driver;
  ServerOptions options;
  ServerStats& stats;
  std::function<void(const std::string&)> log;

  zmq::context_t ctx{1};
  zmq::socket_t zap{ctx, zmq::socket_type::rep};
  zmq::socket_t router{ctx, zmq::socket_type::router};
  std::string endpoint;

  // the session (one client at a time)
  bool open = false;
  std::string peer;  // ROUTER routing id of the session's client
  std::uint32_t session = 0;
  std::uint64_t last_seq = 0;
  std::int64_t last_t_ns = -1;
  wire::SessionState state = wire::SessionState::Inactive;
  std::int64_t last_valid_ns = 0;
  std::int64_t window_ns = 0;
  int window_cycles = 0;

  runtime::State desired, measured;
  std::mt19937 rng{std::random_device{}()};
  wire::Message in;
  std::vector<std::uint8_t> out = std::vector<std::uint8_t>(wire::max_message_bytes());

  void note(const std::string& line) {
    if (log) log(line);
  }

  void handle_zap();
  void handle_router();
  void handle(const zmq::message_t& id, std::span<const std::uint8_t> bytes);
  void on_hello(const zmq::message_t& id);
  void on_cycle(const zmq::message_t& id);
  void on_control(const zmq::message_t& id);
  void check_watchdog(std::int64_t now);
  void reply(const zmq::message_t& id, std::size_t n);
  void reply_error(const zmq::message_t& id, wire::ErrorCode code, const std::string& text);
  void reply_ack(const zmq::message_t& id);
  bool is_peer(const zmq::message_t& id) const {
    return open && id.size() == peer.size() && std::memcmp(id.data(), peer.data(), id.size()) == 0;
  }
  wire::Header reply_header() const {
    wire::Header h;
    h.session = session;
    h.seq = in.header.seq;
    return h;
  }
};

Server::Server(std::unique_ptr<runtime::Driver> driver, ServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(driver), std::move(options), stats_)) {
  Impl& m = *impl_;
  const runtime::DriverInfo& di = m.driver->info();
  m.desired = runtime::State(di.command);
  m.measured = runtime::State(di.sensors);
  if (di.command.size() > wire::kMaxChannels || di.sensors.size() > wire::kMaxChannels ||
      di.probe_columns.size() > wire::kMaxProbes) {
    throw std::runtime_error("driver '" + di.name + "' serves more channels or probe columns " +
                             "than the protocol carries");
  }
  m.zap.set(zmq::sockopt::linger, 0);
  m.zap.bind(kZapEndpoint);
  m.router.set(zmq::sockopt::linger, 0);
  m.router.set(zmq::sockopt::curve_server, 1);
  m.router.set(zmq::sockopt::curve_secretkey, m.options.keys.own.secret_z85);
  m.router.set(zmq::sockopt::zap_domain, "mmca");
  // Far above the protocol's largest message: bigger ones are counted as oversized here, and a
  // peer sending megabytes is disconnected by libzmq before they are buffered.
  m.router.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(64 * 1024));
  try {
    m.router.bind(m.options.listen);
  } catch (const zmq::error_t& e) {
    throw std::runtime_error("cannot listen on " + m.options.listen + ": " + e.what());
  }
  m.endpoint = m.router.get(zmq::sockopt::last_endpoint);
}

Server::~Server() {
  // A server going away holds the robot first.
  if (impl_ && impl_->open && impl_->state == wire::SessionState::Active)
    impl_->driver->hold("hw-server shutting down");
}

std::string Server::endpoint() const {
  return impl_->endpoint;
}
void Server::set_log(std::function<void(const std::string&)> log) {
  impl_->log = std::move(log);
}

void Server::serve(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  while (!stop.load(std::memory_order_relaxed)) {
    const std::int64_t now = runtime::monotonic_ns();
    long timeout_ms = 50;
    if (m.open && m.state == wire::SessionState::Active) {
      const std::int64_t left = m.last_valid_ns + m.window_ns - now;
      timeout_ms = std::clamp<long>(static_cast<long>(left / 1000000) + 1, 0, 50);
    }
    zmq::pollitem_t items[] = {{m.zap.handle(), 0, ZMQ_POLLIN, 0},
                               {m.router.handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 2, std::chrono::milliseconds(timeout_ms));
    if ((items[0].revents & ZMQ_POLLIN) != 0) m.handle_zap();
    if ((items[1].revents & ZMQ_POLLIN) != 0) m.handle_router();
    m.check_watchdog(runtime::monotonic_ns());
  }
}

// ZAP (RFC 27): version, request id, domain, address, identity, mechanism, credentials. The
// reply admits the client (200) only for CURVE with a public key in the authorised list.
void Server::Impl::handle_zap() {
  std::vector<zmq::message_t> frames;
  while (true) {
    zmq::message_t f;
    if (!zap.recv(f, zmq::recv_flags::dontwait)) break;
    const bool more = f.more();
    frames.push_back(std::move(f));
    if (!more) break;
  }
  if (frames.size() < 2) return;
  bool ok = false;
  std::string address = frames.size() > 3 ? frames[3].to_string() : "?";
  if (frames.size() >= 7 && frames[5].to_string() == "CURVE" && frames[6].size() == 32) {
    for (const auto& k : options.keys.authorised)
      if (std::memcmp(k.data(), frames[6].data(), 32) == 0) ok = true;
  }
  if (!ok) {
    ++stats.auth_denied;
    note("refused a client at " + address + ": its CURVE key is not in authorized_clients");
  }
  const std::string code = ok ? "200" : "400";
  zap.send(zmq::str_buffer("1.0"), zmq::send_flags::sndmore);
  zap.send(frames[1], zmq::send_flags::sndmore);
  zap.send(zmq::buffer(code), zmq::send_flags::sndmore);
  zap.send(zmq::buffer(std::string(ok ? "OK" : "key not authorised")), zmq::send_flags::sndmore);
  zap.send(zmq::str_buffer(""), zmq::send_flags::sndmore);
  zap.send(zmq::str_buffer(""), zmq::send_flags::none);
}

void Server::Impl::handle_router() {
  for (int burst = 0; burst < 64; ++burst) {
    zmq::message_t id, body;
    if (!router.recv(id, zmq::recv_flags::dontwait)) return;
    bool extra = false;
    if (id.more()) {
      (void)router.recv(body, zmq::recv_flags::none);
      // A well-behaved DEALER sends one frame: anything more is malformed.
      while (body.more() || extra) {
        zmq::message_t rest;
        if (!router.recv(rest, zmq::recv_flags::none)) break;
        extra = true;
        if (!rest.more()) break;
      }
    }
    ++stats.received;
    if (extra) {
      ++stats.malformed;
      continue;
    }
    handle(id, {static_cast<const std::uint8_t*>(body.data()), body.size()});
  }
}

void Server::Impl::handle(const zmq::message_t& id, std::span<const std::uint8_t> bytes) {
  const wire::DecodeError e = wire::decode(bytes, in);
  if (e == wire::DecodeError::BadVersion && bytes.size() >= wire::kHeaderBytes &&
      bytes[6] == static_cast<std::uint8_t>(wire::Type::Hello)) {
    ++stats.refused;
    in.header.seq = 0;
    reply_error(id, wire::ErrorCode::VersionMismatch,
                "protocol version " + std::to_string(bytes[4] | bytes[5] << 8) +
                    " not supported; this server speaks " + std::to_string(wire::kVersion));
    return;
  }
  if (e == wire::DecodeError::Oversized) {
    ++stats.oversized;
    return;
  }
  if (e != wire::DecodeError::Ok) {
    ++stats.malformed;
    return;
  }
  const wire::Type type = in.header.type;
  if (type == wire::Type::Welcome || type == wire::Type::Ack || type == wire::Type::Sample ||
      type == wire::Type::Error) {
    ++stats.malformed;  // server-to-client messages have no business here
    return;
  }
  if (type == wire::Type::Hello) {
    on_hello(id);
    return;
  }
  if (!is_peer(id) || in.header.session != session) {
    ++stats.no_session;
    reply_error(id, wire::ErrorCode::NoSession, "no open session (send Hello first)");
    return;
  }
  // Sequence numbers strictly increase within a session: an old one is a replay (equal to the
  // last accepted) or out of order (older); neither is executed.
  if (in.header.seq <= last_seq) {
    ++(in.header.seq == last_seq ? stats.replayed : stats.out_of_order);
    return;
  }
  if (type == wire::Type::Cycle) {
    on_cycle(id);
  } else {
    last_seq = in.header.seq;
    on_control(id);
  }
}

void Server::Impl::on_hello(const zmq::message_t& id) {
  const wire::Hello& h = in.hello;
  const runtime::DriverInfo& di = driver->info();
  const std::int64_t now = runtime::monotonic_ns();
  const bool busy = open && !is_peer(id) && state == wire::SessionState::Active &&
                    now - last_valid_ns <= window_ns;
  std::string iface(h.interface.data(), wire::name_length(h.interface));
  auto refuse = [&](wire::ErrorCode code, const std::string& why) {
    ++stats.refused;
    note("refused a session: " + why);
    reply_error(id, code, why);
  };
  if (busy) return refuse(wire::ErrorCode::Busy, "another client holds the session");
  if (!iface.empty() && iface != di.interface)
    return refuse(wire::ErrorCode::InterfaceMismatch,
                  "driver serves " + di.interface + ", not " + iface);
  if (di.max_rate_hz > 0.0 && h.rate_hz > di.max_rate_hz)
    return refuse(wire::ErrorCode::RateTooHigh, "rate above the driver's limit");
  const bool known =
      h.has_certificate != 0 && std::find(options.certificates.begin(), options.certificates.end(),
                                          h.ir_sha256) != options.certificates.end();
  if (options.require_certificate && h.has_certificate == 0)
    return refuse(wire::ErrorCode::CertificateRequired, "a verification certificate is required");
  if (options.require_certificate && !known)
    return refuse(wire::ErrorCode::CertificateUnknown, "the IR's certificate is not accepted");

  if (open && state == wire::SessionState::Active) {
    driver->hold("a new session replaces the previous one");
    ++stats.holds;
  }
  open = true;
  peer.assign(static_cast<const char*>(id.data()), id.size());
  do session = static_cast<std::uint32_t>(rng());
  while (session == 0);
  last_seq = in.header.seq;
  last_t_ns = -1;
  if (state == wire::SessionState::Active) state = wire::SessionState::Held;
  window_cycles =
      h.watchdog_cycles > 0 ? static_cast<int>(h.watchdog_cycles) : options.watchdog_cycles;
  window_ns = static_cast<std::int64_t>(window_cycles / h.rate_hz * 1e9);
  ++stats.sessions;

  wire::Welcome w;
  w.session = session;
  w.watchdog_cycles = static_cast<std::uint32_t>(window_cycles);
  w.max_rate_hz = di.max_rate_hz;
  wire::set_name(w.interface, di.interface.c_str());
  wire::set_name(w.driver, di.name.c_str());
  auto fill = [](auto& dst, const std::vector<runtime::ChannelSpec>& src) {
    for (std::size_t i = 0; i < src.size(); ++i) {
      wire::set_name(dst[i].name, src[i].name.c_str());
      dst[i].size = static_cast<std::uint32_t>(src[i].size);
      dst[i].rate_hz = src[i].rate_hz;
    }
  };
  w.n_command = static_cast<std::uint8_t>(di.command.size());
  w.n_sensors = static_cast<std::uint8_t>(di.sensors.size());
  w.n_probes = static_cast<std::uint8_t>(di.probe_columns.size());
  fill(w.command, di.command);
  fill(w.sensors, di.sensors);
  for (std::size_t i = 0; i < di.probe_columns.size(); ++i)
    wire::set_name(w.probes[i], di.probe_columns[i].c_str());
  note("session " + std::to_string(session) + " opened (rate " + std::to_string(h.rate_hz) +
       " Hz, watchdog " + std::to_string(window_cycles) + " cycles" +
       (h.has_certificate ? (known ? ", certificate accepted" : ", certificate not on file")
                          : ", no certificate") +
       ")");
  reply(id, wire::encode(reply_header(), w, out));
}

void Server::Impl::on_cycle(const zmq::message_t& id) {
  const wire::Cycle& c = in.cycle;
  const int n_cmd = desired.channel_count();
  if ((c.cmd_mask >> n_cmd) != 0) {
    ++stats.malformed;  // a command for a channel the driver does not have
    return;
  }
  if (c.t_ns <= last_t_ns) {
    ++stats.out_of_order;  // engine time must move forward
    return;
  }
  last_seq = in.header.seq;
  wire::Sample s;
  s.t_ns = c.t_ns;
  s.state = state;
  if (state == wire::SessionState::Active) {
    last_t_ns = c.t_ns;
    last_valid_ns = runtime::monotonic_ns();
    try {
      if (c.cmd_mask != 0) {
        desired.clear_updated();
        for (int ch = 0; ch < n_cmd; ++ch) {
          if ((c.cmd_mask >> ch & 1u) == 0) continue;
          for (int i = 0; i < desired.size(ch); ++i) desired.at(ch, i) = c.values[ch][i];
          desired.set_updated(ch);
          desired.set_stamp(ch, static_cast<double>(c.t_cmd_ns) * 1e-9);
        }
        driver->write(static_cast<double>(c.t_cmd_ns) * 1e-9, desired);
      }
      // measured keeps its flags between cycles, as the engine's own sample does in-process
      s.answered = driver->read(static_cast<double>(c.t_ns) * 1e-9, measured) ? 1 : 0;
      driver->probe(std::span<double>(s.probes.data(), driver->info().probe_columns.size()));
    } catch (const std::exception& ex) {
      driver->hold("driver failed");
      ++stats.holds;
      state = wire::SessionState::Held;
      s.state = state;
      note(std::string("driver failed, held: ") + ex.what());
    }
    for (int ch = 0; ch < measured.channel_count(); ++ch) {
      if (measured.updated(ch)) s.updated_mask |= 1u << ch;
      s.stamps[ch] = measured.stamp(ch);
      for (int i = 0; i < measured.size(ch); ++i) s.values[ch][i] = measured.at(ch, i);
    }
    ++stats.cycles;
  }
  s.dropped = stats.dropped();
  reply(id, wire::encode(reply_header(), s, out));
}

void Server::Impl::on_control(const zmq::message_t& id) {
  switch (in.header.type) {
    case wire::Type::Activate:
      if (state != wire::SessionState::Active) {
        try {
          driver->activate();
        } catch (const std::exception& e) {
          reply_error(id, wire::ErrorCode::DriverFailed, std::string("activate: ") + e.what());
          return;
        }
        state = wire::SessionState::Active;
        note("session " + std::to_string(session) + ": driver activated");
      }
      last_valid_ns = runtime::monotonic_ns();
      break;
    case wire::Type::Hold:
      if (state == wire::SessionState::Active) {
        driver->hold("the client's safe stop");
        ++stats.holds;
        note("session " + std::to_string(session) + ": held on the client's safe stop");
      }
      state = wire::SessionState::Held;
      break;
    case wire::Type::Deactivate:
      if (state == wire::SessionState::Active) driver->deactivate();
      state = wire::SessionState::Inactive;
      note("session " + std::to_string(session) + " closed by the client");
      reply_ack(id);
      open = false;
      return;
    default:
      ++stats.malformed;
      return;
  }
  reply_ack(id);
}

void Server::Impl::check_watchdog(std::int64_t now) {
  if (!open || state != wire::SessionState::Active || now - last_valid_ns <= window_ns) return;
  driver->hold("watchdog");
  ++stats.holds;
  ++stats.watchdog_holds;
  state = wire::SessionState::Held;
  note("watchdog: no valid command for " + std::to_string(window_cycles) + " cycles (" +
       std::to_string((now - last_valid_ns) / 1000000) + " ms); driver held until the client " +
       "activates again");
}

void Server::Impl::reply(const zmq::message_t& id, std::size_t n) {
  router.send(zmq::buffer(id.data(), id.size()),
              zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  router.send(zmq::buffer(out.data(), n), zmq::send_flags::dontwait);
}

void Server::Impl::reply_error(const zmq::message_t& id, wire::ErrorCode code,
                               const std::string& text) {
  wire::Header h = reply_header();
  h.type = wire::Type::Error;
  if (!is_peer(id)) h.session = 0;  // no other client learns the session id
  wire::Ack a;
  a.state = state;
  a.code = static_cast<std::uint32_t>(code);
  wire::set_name(a.text, text.c_str());
  reply(id, wire::encode(h, a, out));
}

void Server::Impl::reply_ack(const zmq::message_t& id) {
  wire::Header h = reply_header();
  h.type = wire::Type::Ack;
  wire::Ack a;
  a.state = state;
  reply(id, wire::encode(h, a, out));
}

}  // namespace mmca::hardware
