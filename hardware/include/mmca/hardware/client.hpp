// The engine's network backend (`mmca run --backend net`): a runtime::Interface whose robot is a
// driver behind `mmca hw-server`, reached over ZeroMQ (DEALER socket) with CURVE.
//
// One request-reply round trip per engine wake-up: read(t) sends a Cycle carrying the command of
// the previous write() (the in-process order: write at t_k, then advance and sample at t_k+1)
// and waits for the Sample of t. A reply later than `reply_timeout_ms` is a missed sample (the
// engine's miss limit makes repeated misses a fault); a reply that reports the server holding
// the robot, or no session, throws (the engine's InterfaceThrew fault: safe stop with the
// reason). The engine's safe stop sends Hold. Round-trip times go into a lock-free histogram.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/stats.hpp"

namespace mmca::hardware {

class NetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NetOptions {
  std::string connect = "tcp://127.0.0.1:7700";
  std::string keys_dir;           // client.key, client.key_secret, server.key
  std::string interface_name;     // the program's interface (checked by the server)
  double rate_hz = 1000.0;        // the engine's rate (the server's watchdog period)
  int watchdog_cycles = 0;        // 0: the server's default
  int connect_timeout_ms = 2000;  // handshake (CURVE, Hello, Activate)
  int reply_timeout_ms = 100;     // per cycle
  std::optional<std::array<std::uint8_t, 32>> ir_sha256;  // presented in the handshake
};

/// Parses `key=value` interface options: connect, keys, rate, watchdog, connect_timeout_ms,
/// reply_timeout_ms (unknown keys: std::invalid_argument naming the key).
NetOptions net_options_from(const runtime::InterfaceOptions& options);

class NetInterface final : public runtime::Interface {
 public:
  /// Connects and opens a session (the driver is activated by the first read(), so that the
  /// server's watchdog starts with the cycles); throws NetError with the reason (no reply within
  /// the timeout: server down or CURVE authentication refused; a refusal the server explains).
  explicit NetInterface(NetOptions options);
  ~NetInterface() override;

  const runtime::InterfaceInfo& info() const override;
  bool read(double t_s, runtime::State& measured) override;
  void write(double t_s, const runtime::State& desired) override;
  void safe_stop(double t_s, std::string_view reason) noexcept override;
  void probe(std::span<double> out) const override;

  /// Round-trip time of every answered cycle (ns).
  const runtime::LatencyHistogram& round_trip() const;
  std::uint64_t late_replies() const;    // replies that came after their cycle gave up
  std::uint64_t server_dropped() const;  // the server's drop count, from the last Sample
  std::string driver_name() const;
  int watchdog_cycles() const;
  /// Re-activates the driver after a hold (throws NetError when refused).
  void activate();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmca::hardware
