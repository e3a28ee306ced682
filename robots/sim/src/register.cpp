#include "mmca/sim/register.hpp"

#include "mmca/sim/sim_interface.hpp"
#include "mmca/sim/stay.hpp"

namespace mmca::sim {

void register_sim(runtime::PrimitiveRegistry& primitives, runtime::InterfaceRegistry& interfaces) {
  if (primitives.find("Stay") == nullptr) primitives.add(stay_spec());
  if (!interfaces.has("Puma560_XR4000", "sim")) {
    interfaces.add("Puma560_XR4000", "sim", [](const runtime::InterfaceOptions& options) {
      return std::make_unique<SimInterface>(sim_config_from_options(options));
    });
  }
}

}  // namespace mmca::sim
