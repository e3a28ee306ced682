// The hardware server: runs a driver next to the robot and serves it to one engine client at a
// time over ZeroMQ (ROUTER socket) with CURVE encryption and authentication.
//
// Only a client whose public key is in the authorised list passes the ZAP handshake (the ZAP
// handler runs in the server's own loop). Every message is decoded and validated (wire.hpp);
// malformed, oversized, out-of-order and replayed ones are dropped and counted, never executed.
// Watchdog: while a session is active, a gap of more than `watchdog_cycles` client periods
// without a valid Cycle makes the server hold the driver; Cycle requests are then answered with
// the Held state (nothing executed) until the client sends Activate again.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mmca/hardware/keys.hpp"
#include "mmca/runtime/driver.hpp"

namespace mmca::hardware {

using Sha256 = std::array<std::uint8_t, 32>;

struct ServerOptions {
  std::string listen = "tcp://127.0.0.1:7700";  // "tcp://127.0.0.1:*": an ephemeral port
  ServerKeys keys;
  int watchdog_cycles = 20;  // default window, in the client's periods (Hello may ask for one)
  std::vector<Sha256> certificates;  // IR hashes of the certificates the server accepts
  bool require_certificate = false;  // refuse a client that presents no accepted certificate
};

/// Counters (any thread may read them while the server runs).
struct ServerStats {
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> cycles{0};  // Cycle requests executed
  std::atomic<std::uint64_t> malformed{0};
  std::atomic<std::uint64_t> oversized{0};
  std::atomic<std::uint64_t> out_of_order{0};
  std::atomic<std::uint64_t> replayed{0};
  std::atomic<std::uint64_t> no_session{0};   // well-formed, but for no open session
  std::atomic<std::uint64_t> refused{0};      // Hello refused (version, certificate, busy, ...)
  std::atomic<std::uint64_t> auth_denied{0};  // CURVE clients not in the authorised list
  std::atomic<std::uint64_t> sessions{0};
  std::atomic<std::uint64_t> holds{0};
  std::atomic<std::uint64_t> watchdog_holds{0};
  std::uint64_t dropped() const {
    return malformed + oversized + out_of_order + replayed + no_session;
  }
};

class Server {
 public:
  /// `driver` is configured already. Binds the socket; throws std::runtime_error (the endpoint
  /// and the reason) when it cannot.
  Server(std::unique_ptr<runtime::Driver> driver, ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The bound endpoint (with the port chosen for "*").
  std::string endpoint() const;
  /// Serves until `stop` becomes true (checked at least every 50 ms).
  void serve(const std::atomic<bool>& stop);
  const ServerStats& stats() const { return stats_; }
  /// Receives one line per notable event (session opened, hold, refused client, ...).
  void set_log(std::function<void(const std::string&)> log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ServerStats stats_;
};

}  // namespace mmca::hardware
