// The live view's server: one io_context thread runs the acceptor, the HTTP sessions, the
// WebSocket sessions and the snapshot timer, so sessions need no locks among themselves.
#include "mmca/report/monitor.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <deque>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

namespace mmca::report {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

constexpr std::size_t kEvents = 20;  // transitions kept for the page

struct Event {
  double t = 0.0;
  std::string from, event, to, kind;
};

// A viewer: one frame being written, at most one waiting (replaced by newer ones).
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  explicit WsSession(tcp::socket socket) : ws_(std::move(socket)) {}

  template <class Request, class Done>
  void run(Request req, Done on_open) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(4096);
    ws_.async_accept(req, [self = shared_from_this(), on_open](beast::error_code ec) {
      if (ec) return;
      on_open(self);
      self->read();
    });
  }

  void send(std::shared_ptr<const std::string> frame) {
    if (closed_) return;
    if (writing_) {
      waiting_ = std::move(frame);  // a stalled viewer keeps only the newest frame
      return;
    }
    write(std::move(frame));
  }
  bool closed() const { return closed_; }

 private:
  void write(std::shared_ptr<const std::string> frame) {
    writing_ = true;
    ws_.text(true);
    const auto bytes = net::buffer(*frame);  // taken before `frame` moves into the handler
    ws_.async_write(bytes, [self = shared_from_this(), frame = std::move(frame)](
                               beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) {
        self->closed_ = true;
        return;
      }
      if (self->waiting_) self->write(std::move(self->waiting_));
    });
  }
  // Read-only view: whatever a page sends is dropped; reading keeps close frames handled.
  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed_ = true;
        return;
      }
      self->in_.consume(self->in_.size());
      self->read();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer in_;
  std::shared_ptr<const std::string> waiting_;
  bool writing_ = false;
  bool closed_ = false;
};

}  // namespace

struct Monitor::Impl {
  const runtime::Engine& engine;
  MonitorOptions options;
  std::string page;
  std::vector<std::string> columns;  // cycle-record value names shown (index, name)
  std::vector<int> column_index;
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer timer{ioc};
  std::thread thread;
  mutable std::mutex sessions_mutex;
  std::vector<std::weak_ptr<WsSession>> sessions;
  mutable std::mutex data_mutex;  // latest values and events (on_record vs the snapshot)
  std::vector<double> latest;
  double latest_t = 0.0;
  std::deque<Event> events;
  std::uint64_t seq = 0;

  Impl(const runtime::Engine& e, MonitorOptions o) : engine(e), options(std::move(o)) {}

  void accept();
  void tick(std::atomic<std::uint64_t>& frames);
  std::string snapshot() const;
  void serve_http(const std::shared_ptr<beast::tcp_stream>& stream);
};

void Monitor::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // closed: stopping
    serve_http(std::make_shared<beast::tcp_stream>(std::move(socket)));
    accept();
  });
}

void Monitor::Impl::serve_http(const std::shared_ptr<beast::tcp_stream>& stream) {
  auto buffer = std::make_shared<beast::flat_buffer>();
  auto req = std::make_shared<http::request<http::string_body>>();
  stream->expires_after(std::chrono::seconds(10));
  http::async_read(
      *stream, *buffer, *req, [this, stream, buffer, req](beast::error_code ec, std::size_t) {
        if (ec) return;
        if (websocket::is_upgrade(*req) && req->target() == "/ws") {
          stream->expires_never();
          auto ws = std::make_shared<WsSession>(stream->release_socket());
          ws->run(*req, [this](const std::shared_ptr<WsSession>& s) {
            std::lock_guard<std::mutex> lock(sessions_mutex);
            sessions.push_back(s);
          });
          return;
        }
        auto res =
            std::make_shared<http::response<http::string_body>>(http::status::ok, req->version());
        res->set(http::field::server, "mmca-monitor");
        res->set(http::field::cache_control, "no-store");
        if (req->method() != http::verb::get) {
          res->result(http::status::method_not_allowed);
          res->set(http::field::allow, "GET");
          res->body() = "read-only: GET only\n";
        } else if (req->target() == "/") {
          res->set(http::field::content_type, "text/html; charset=utf-8");
          res->body() = page;
        } else if (req->target() == "/state") {
          res->set(http::field::content_type, "application/json");
          res->body() = snapshot();
        } else {
          res->result(http::status::not_found);
          res->body() = "not found\n";
        }
        res->keep_alive(false);
        res->prepare_payload();
        http::async_write(*stream, *res, [stream, res](beast::error_code, std::size_t) {
          beast::error_code ignored;
          stream->socket().shutdown(tcp::socket::shutdown_send, ignored);
        });
      });
}

std::string Monitor::Impl::snapshot() const {
  const int a = options.automaton;
  const runtime::AutomatonStatus st = engine.status(a);
  const runtime::CycleStats cs = engine.stats(a);
  auto pct = [](const runtime::Percentiles& p) {
    return nlohmann::json{{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}};
  };
  nlohmann::json j = {
      {"t", st.t_s},
      {"node", st.cycles == 0 ? std::string() : st.node_name},  // "" before the first cycle
      {"time_in_node", st.time_in_node_s},
      {"ended", st.ended},
      {"cycles", st.cycles},
      {"last_event", st.last_event_name},
      {"last_event_t", st.last_event_t_s},
      {"stats",
       {{"jitter_us", pct(cs.jitter_us)},
        {"exec_us", pct(cs.exec_us)},
        {"overruns", cs.overruns},
        {"period_us", cs.period_us}}}};
  {
    std::lock_guard<std::mutex> lock(data_mutex);
    nlohmann::json values = nlohmann::json::object();
    for (std::size_t k = 0; k < columns.size() && k < latest.size(); ++k)
      values[columns[k]] = latest[k];
    j["values"] = values;
    j["values_t"] = latest_t;
    nlohmann::json ev = nlohmann::json::array();
    for (const Event& e : events)
      ev.push_back(
          {{"t", e.t}, {"from", e.from}, {"event", e.event}, {"to", e.to}, {"kind", e.kind}});
    j["events"] = ev;
  }
  {
    std::lock_guard<std::mutex> lock(sessions_mutex);
    j["viewers"] = sessions.size();
  }
  return j.dump();
}

void Monitor::Impl::tick(std::atomic<std::uint64_t>& frames) {
  const auto period = std::chrono::duration<double>(1.0 / options.rate_hz);
  timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(period));
  timer.async_wait([this, &frames](beast::error_code ec) {
    if (ec) return;
    auto frame = std::make_shared<const std::string>(snapshot());
    std::vector<std::shared_ptr<WsSession>> live;
    {
      std::lock_guard<std::mutex> lock(sessions_mutex);
      std::erase_if(sessions, [&](const std::weak_ptr<WsSession>& w) {
        auto s = w.lock();
        if (!s || s->closed()) return true;
        live.push_back(std::move(s));
        return false;
      });
    }
    for (auto& s : live) s->send(frame);
    frames.fetch_add(live.size());
    tick(frames);
  });
}

bool parse_listen_address(const std::string& text, MonitorOptions& options) {
  std::string host = options.address, port = text;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
      host = host.substr(1, host.size() - 2);
  }
  if (host.empty()) return false;
  unsigned long value = 0;
  if (!port.empty()) {
    if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5) return false;
    value = std::stoul(port);
    if (value > 65535) return false;
  }
  beast::error_code ec;
  net::ip::make_address(host, ec);
  if (ec) return false;
  options.address = host;
  options.port = static_cast<unsigned short>(value);
  return true;
}

Monitor::Monitor(const runtime::Engine& engine, MonitorOptions options)
    : impl_(std::make_unique<Impl>(engine, std::move(options))) {
  impl_->page = live_page(impl_->options.title, impl_->options.graph_svg);
  // The plotted values: the sensor channels, the probe columns (not the desired commands) and
  // the automaton's model variables ("model.NAME", after the interface's columns).
  const auto cols = engine.trace_columns();
  auto show = [this](const std::string& name, std::size_t index) {
    impl_->columns.push_back(name);
    impl_->column_index.push_back(static_cast<int>(index));
  };
  for (std::size_t k = 0; k < cols.size(); ++k)
    if (cols[k].rfind("desired.", 0) != 0) show(cols[k], k);
  if (impl_->options.automaton < engine.automaton_count()) {
    const auto program = engine.program(impl_->options.automaton);
    const auto model = engine.model_columns(impl_->options.automaton);
    for (std::size_t v = 0; v < model.size(); ++v)  // t_node is the snapshot's time in node
      if (!program->variables[v].builtin) show(model[v], cols.size() + v);
  }
}

Monitor::~Monitor() {
  stop();
}

void Monitor::start() {
  Impl& m = *impl_;
  if (!(m.options.rate_hz > 0.0 && m.options.rate_hz <= 1000.0))
    throw std::runtime_error("monitor rate must be in (0, 1000] Hz");
  beast::error_code ec;
  const auto address = net::ip::make_address(m.options.address, ec);
  if (ec) throw std::runtime_error("'" + m.options.address + "' is not an IP address");
  const tcp::endpoint ep(address, m.options.port);
  m.acceptor.open(ep.protocol(), ec);
  if (!ec) m.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(ep, ec);
  if (!ec) m.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + m.options.address + ":" +
                             std::to_string(m.options.port) + ": " + ec.message());
  }
  port_ = m.acceptor.local_endpoint().port();
  m.accept();
  m.tick(frames_);
  m.thread = std::thread([&m] { m.ioc.run(); });
}

void Monitor::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  impl_->ioc.stop();
  impl_->thread.join();
}

void Monitor::on_record(const runtime::TraceRecord& r) {
  Impl& m = *impl_;
  if (r.automaton != m.options.automaton) return;
  if (r.kind == runtime::TraceKind::Cycle) {
    std::lock_guard<std::mutex> lock(m.data_mutex);
    m.latest.resize(m.column_index.size());
    for (std::size_t k = 0; k < m.column_index.size(); ++k) {
      const auto i = static_cast<std::size_t>(m.column_index[k]);
      m.latest[k] = i < r.value_count ? r.values[i] : 0.0;
    }
    m.latest_t = static_cast<double>(r.t_ns) * 1e-9;
    return;
  }
  if (r.kind != runtime::TraceKind::Transition && r.kind != runtime::TraceKind::End &&
      r.kind != runtime::TraceKind::Ignored)
    return;
  const auto program = m.engine.program(r.automaton, r.generation);
  Event e;
  e.t = static_cast<double>(r.t_ns) * 1e-9;
  e.kind = runtime::trace_kind_name(r.kind);
  if (program && r.node >= 0) {
    e.from = program->node_name(r.node);
    if (r.event >= 0)
      e.event = program->nodes[static_cast<std::size_t>(r.node)]
                    .events[static_cast<std::size_t>(r.event)]
                    .name;
  }
  if (program && r.kind != runtime::TraceKind::Ignored) e.to = program->node_name(r.target);
  std::lock_guard<std::mutex> lock(m.data_mutex);
  m.events.push_back(std::move(e));
  if (m.events.size() > kEvents) m.events.pop_front();
}

std::size_t Monitor::viewers() const {
  std::lock_guard<std::mutex> lock(impl_->sessions_mutex);
  return impl_->sessions.size();
}

std::string Monitor::snapshot() const {
  return impl_->snapshot();
}

}  // namespace mmca::report
