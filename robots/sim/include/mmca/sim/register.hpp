// Registers what mmca::sim provides: the interface Puma560_XR4000 with backend `sim` (options:
// sim_config_from_options) and the primitive type Stay.
#pragma once

#include "mmca/runtime/registry.hpp"

namespace mmca::sim {

/// Idempotent per registry pair (a second call is a no-op).
void register_sim(runtime::PrimitiveRegistry& primitives, runtime::InterfaceRegistry& interfaces);

}  // namespace mmca::sim
