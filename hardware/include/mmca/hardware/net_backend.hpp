// Backend `net` in an interface registry: `mmca run --backend net` creates a NetInterface from
// its interface options (client.hpp: connect, keys, rate, watchdog, connect_timeout_ms,
// reply_timeout_ms, and ir_sha256, the certificate's hash presented in the handshake).
#pragma once

#include <string>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/registry.hpp"

namespace mmca::hardware {

/// Registers (interface_name, "net") (idempotent).
void register_net_backend(runtime::InterfaceRegistry& registry, const std::string& interface_name);

/// Backend `net` for a run of `program`: the cycle rate (ir::cycle_rate_hz of `requested_hz`, the
/// rule the engine and the analyses use) into `options` as "rate", and the backend registered
/// under the program's interface (Puma560_XR4000 when the spec names none). `options` must
/// already carry "keys" (a key directory: a session is never opened unauthenticated); throws
/// std::invalid_argument when it does not.
void configure_net_backend(runtime::InterfaceRegistry& registry, const ir::Program& program,
                           double requested_hz, runtime::InterfaceOptions& options);

}  // namespace mmca::hardware
