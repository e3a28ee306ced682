// Backend `net` in an interface registry: `mmca run --backend net` creates a NetInterface from
// its interface options (client.hpp: connect, keys, rate, watchdog, connect_timeout_ms,
// reply_timeout_ms, and ir_sha256, the certificate's hash presented in the handshake).
#pragma once

#include <string>

#include "mmca/runtime/registry.hpp"

namespace mmca::hardware {

/// Registers (interface_name, "net") (idempotent).
void register_net_backend(runtime::InterfaceRegistry& registry, const std::string& interface_name);

}  // namespace mmca::hardware
