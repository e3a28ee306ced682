// The live view end to end: `mmca run --monitor` on the door sample in real time, seen by
// WebSocket clients (the active node goes Approach -> Grasp -> Pull -> End, frames at >= 10 Hz
// for every reading viewer while a stalled one is connected), the read-only HTTP side, and
// headless Chromium showing the active node change on the live page.
#include <catch2/catch.hpp>

#include <sys/socket.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>  // kill, SIGKILL, SIGTERM (POSIX, through glibc's signal.h)
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "support.hpp"

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

const std::string kDoor =
    std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door_verified.mmca";

// `mmca run --monitor` in the background (bounded by timeout 60), its port read from stderr.
struct LiveRun {
  mmca::test::TempDir tmp;
  rt::fs::path dir;
  int pid = -1;
  unsigned short port = 0;

  explicit LiveRun(const std::string& name, const std::string& extra = "")
      : tmp("report-" + name), dir(tmp.path()) {
    const std::string cmd =
        "sh -c 'echo $$ > " + (dir / "pid").string() + "; exec timeout 60 " +
        rt::mmca("run " + kDoor + " --format json --monitor 127.0.0.1:0 " + extra + " > " +
                 (dir / "out.json").string() + " 2> " + (dir / "err.txt").string()) +
        "' &";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const auto until = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < until && port == 0) {
      const std::string err = rt::slurp(dir / "err.txt");
      const auto at = err.find("monitor: http://127.0.0.1:");
      if (at != std::string::npos && err.find('/', at + 26) != std::string::npos)
        port = static_cast<unsigned short>(std::stoi(err.substr(at + 26)));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid = std::stoi("0" + rt::slurp(dir / "pid"));
    REQUIRE(port != 0);
  }
  /// Waits for the run to end (bounded), then its exit is read from out.json.
  nlohmann::json finish() {
    const auto until = Clock::now() + std::chrono::seconds(40);
    while (pid > 0 && ::kill(pid, 0) == 0 && Clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (pid > 0 && ::kill(pid, 0) == 0) ::kill(-pid, SIGKILL);  // timeout(1)'s group, mmca too
    return nlohmann::json::parse(rt::slurp(dir / "out.json"), nullptr, false);
  }
  ~LiveRun() {
    if (pid > 0 && ::kill(pid, 0) == 0) ::kill(-pid, SIGKILL);
  }
};

struct Frames {
  std::vector<std::string> nodes;  // distinct consecutive active nodes
  std::size_t count = 0;
  double first_s = 0, last_s = 0;  // wall time of the first and last frame
  std::set<std::string> values;    // the value names the frames carried
};

void read_frames(unsigned short port, Frames& out) {
  net::io_context ioc;
  beast::websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  timeval tv{5, 0};  // a read that waits 5 s means the server is gone
  ::setsockopt(ws.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ws.handshake("127.0.0.1", "/ws");
  const auto t0 = Clock::now();
  beast::flat_buffer b;
  for (;;) {
    beast::error_code ec;
    ws.read(b, ec);
    if (ec) break;
    const auto j = nlohmann::json::parse(beast::buffers_to_string(b.data()), nullptr, false);
    b.consume(b.size());
    const double now = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!out.count++) out.first_s = now;
    out.last_s = now;
    const std::string node = j.value("node", "");
    if (!node.empty() && (out.nodes.empty() || out.nodes.back() != node)) out.nodes.push_back(node);
    if (j.is_object() && j.contains("values") && j["values"].is_object())
      for (const auto& [name, v] : j["values"].items()) out.values.insert(name);
  }
}

std::pair<int, std::string> http_request(unsigned short port, beast::http::verb verb,
                                         const std::string& target) {
  net::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  beast::http::request<beast::http::string_body> req{verb, target, 11};
  req.set(beast::http::field::host, "127.0.0.1");
  req.body() = verb == beast::http::verb::post ? "{\"stop\": true}" : "";
  req.prepare_payload();
  beast::http::write(s, req);
  beast::flat_buffer b;
  beast::http::response<beast::http::string_body> res;
  beast::http::read(s, b, res);
  return {static_cast<int>(res.result_int()), res.body()};
}

}  // namespace

TEST_CASE("mmca run --monitor: viewers see the active node change at >= 10 Hz - read-only",
          "[report][live]") {
  LiveRun run("live", "--monitor-wait 20");
  // The HTTP side first (the run waits for a WebSocket viewer).
  const auto page = http_request(run.port, beast::http::verb::get, "/");
  CHECK(page.first == 200);
  CHECK(page.second.find("id=\"node&#45;Approach\"") != std::string::npos);  // Graphviz escapes -
  const auto state = http_request(run.port, beast::http::verb::get, "/state");
  CHECK(state.first == 200);
  CHECK(nlohmann::json::parse(state.second).contains("stats"));
  CHECK(http_request(run.port, beast::http::verb::post, "/").first == 405);
  CHECK(http_request(run.port, beast::http::verb::get, "/nothing").first == 404);

  // Two reading viewers and one that connects and never reads.
  Frames a, b;
  std::thread ta([&] { read_frames(run.port, a); });
  std::thread tb([&] { read_frames(run.port, b); });
  net::io_context ioc;
  beast::websocket::stream<tcp::socket> stalled(ioc);
  stalled.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), run.port));
  stalled.next_layer().set_option(net::socket_base::receive_buffer_size(2048));
  stalled.handshake("127.0.0.1", "/ws");
  ta.join();
  tb.join();
  const auto summary = run.finish();
  REQUIRE(summary.is_object());
  CHECK(summary["final_node"] == "End");
  CHECK(summary["mode"] == "realtime");
  for (const Frames* f : {&a, &b}) {
    CHECK(f->nodes == std::vector<std::string>{"Approach", "Grasp", "Pull", "End"});
    // the spec's model variable (Count_Retries' VAR retries) beside the channels
    CHECK(f->values.count("model.retries") == 1);
    CHECK(f->values.count("arm[0]") == 1);
    CHECK(f->values.count("model.t_node") == 0);  // the built-in clock is the time in node
    const double rate = static_cast<double>(f->count - 1) / (f->last_s - f->first_s);
    INFO("frames " << f->count << " over " << f->last_s - f->first_s << " s");
    CHECK(rate >= 10.0);
  }
}

namespace {

// Chromium driven over the DevTools protocol (a WebSocket), so the test can look at the live
// page while the run goes on: --dump-dom would return at the page's load, before any frame.
struct Browser {
  rt::fs::path dir;
  int pid = -1;
  net::io_context ioc;
  beast::websocket::stream<tcp::socket> ws{ioc};
  int next_id = 1;

  Browser(const rt::fs::path& d, const std::string& url) : dir(d) {
    const std::string cmd = "sh -c 'echo $$ > " + (dir / "chromium.pid").string() + "; exec " +
                            rt::chromium(dir / "profile", 90) +
                            "--remote-debugging-port=0 --window-size=1200,1000 " + url +
                            "' > /dev/null 2>&1 &";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const auto port_file = dir / "profile" / "DevToolsActivePort";
    const auto until = Clock::now() + std::chrono::seconds(45);
    std::string text;
    while (Clock::now() < until && text.find('\n') == std::string::npos) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      text = rt::slurp(port_file);
    }
    pid = std::stoi("0" + rt::slurp(dir / "chromium.pid"));
    REQUIRE(text.find('\n') != std::string::npos);
    const auto port = static_cast<unsigned short>(std::stoi(text));
    std::string page;  // the page target's WebSocket path
    for (int k = 0; k < 100 && page.empty(); ++k) {
      const auto list = nlohmann::json::parse(
          http_request(port, beast::http::verb::get, "/json/list").second, nullptr, false);
      for (const auto& t : list)
        if (t.value("type", "") == "page" && t.value("url", "").find(url) == 0)
          page = t.value("webSocketDebuggerUrl", "");
      if (page.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    REQUIRE(!page.empty());
    page = page.substr(page.find('/', 5));  // ws://host:port/devtools/page/ID -> the path
    ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    timeval tv{20, 0};
    ::setsockopt(ws.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ws.handshake("127.0.0.1:" + std::to_string(port), page);
  }
  ~Browser() {
    // pid is timeout(1)'s, which leads its own process group with chromium and every process
    // chromium starts (zygotes, GPU, renderers): signalling timeout alone left them running.
    if (pid > 0) ::kill(-pid, SIGKILL);
  }
  /// One DevTools command; its "result".
  nlohmann::json call(const std::string& method, const nlohmann::json& params) {
    const int id = next_id++;
    ws.write(
        net::buffer(nlohmann::json{{"id", id}, {"method", method}, {"params", params}}.dump()));
    for (;;) {
      beast::flat_buffer b;
      ws.read(b);
      const auto j = nlohmann::json::parse(beast::buffers_to_string(b.data()), nullptr, false);
      if (j.value("id", 0) == id) return j.value("result", nlohmann::json::object());
    }
  }
  std::string eval(const std::string& expression) {
    const auto r = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}});
    return r.value("result", nlohmann::json::object()).value("value", "");
  }
};

std::string base64_decode(const std::string& in) {
  std::string out;
  int bits = 0, acc = 0;
  for (char c : in) {
    int v = c >= 'A' && c <= 'Z'   ? c - 'A'
            : c >= 'a' && c <= 'z' ? c - 'a' + 26
            : c >= '0' && c <= '9' ? c - '0' + 52
            : c == '+'             ? 62
            : c == '/'             ? 63
                                   : -1;
    if (v < 0) continue;
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("headless Chromium on the live page sees the active node change", "[report][browser]") {
  if (!rt::have_chromium()) {
    WARN("skipped: /usr/bin/chromium is missing (scripts/bootstrap.sh installs it)");
    return;
  }
  LiveRun run("live-browser", "--monitor-wait 45");
  Browser browser(run.dir, "http://127.0.0.1:" + std::to_string(run.port) + "/");
  const std::string seen_js =
      "JSON.stringify([...document.querySelectorAll('.seen-node')].map(e => e.dataset.node))";
  std::vector<std::string> seen;
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < until) {
    seen = nlohmann::json::parse(browser.eval(seen_js), nullptr, false)
               .get<std::vector<std::string>>();
    if (std::find(seen.begin(), seen.end(), "Pull") != seen.end()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  // The highlighted box is the active node's.
  const std::string active =
      browser.eval("(document.querySelector('#graph g.node.active') || {id: ''}).id");
  // The model variables have their plot (first), beside the channels'.
  const std::string model_plot = browser.eval(
      "(document.getElementById('plot-model') ? 'model ' : '') + "
      "(document.getElementById('plot-arm') ? 'arm' : '')");
  const auto shot = browser.call("Page.captureScreenshot", {{"format", "png"}});
  run.finish();
  REQUIRE(seen.size() >= 3);
  CHECK(std::vector<std::string>(seen.begin(), seen.begin() + 3) ==
        std::vector<std::string>{"Approach", "Grasp", "Pull"});
  CHECK(active.rfind("node-", 0) == 0);
  CHECK(model_plot == "model arm");
  const std::string png = base64_decode(shot.value("data", ""));
  REQUIRE(png.size() > 10000);
  CHECK(png.substr(1, 3) == "PNG");
  // Kept for docs/img (scripts/report_screenshots.sh docs copies it there).
  std::ofstream(rt::fs::path(MMCA_BINARY_DIR) / "live.png", std::ios::binary) << png;
}
