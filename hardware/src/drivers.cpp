#include "mmca/hardware/drivers.hpp"

#include "mmca/sim/sim_interface.hpp"

namespace mmca::hardware {

void register_builtin_drivers(runtime::DriverRegistry& registry) {
  if (registry.has("sim")) return;
  registry.add("sim", [] {
    return runtime::driver_from_interface("sim", [](const runtime::InterfaceOptions& options) {
      return std::make_unique<sim::SimInterface>(sim::sim_config_from_options(options));
    });
  });
}

}  // namespace mmca::hardware
