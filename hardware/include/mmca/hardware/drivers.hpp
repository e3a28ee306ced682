// The drivers MMCA ships: `sim`, the simulated Puma560_XR4000 (robots/sim) behind the driver
// API, configured with the same `key=value` options as `mmca run --sim` (docs/runtime.md).
#pragma once

#include "mmca/runtime/driver.hpp"

namespace mmca::hardware {

/// Registers the built-in drivers (idempotent).
void register_builtin_drivers(runtime::DriverRegistry& registry);

}  // namespace mmca::hardware
