#include "mmca/hardware/net_backend.hpp"

#include <cstdio>
#include <stdexcept>

#include "mmca/analysis/certificate.hpp"
#include "mmca/hardware/client.hpp"
#include "mmca/ir/cycle.hpp"
#include "mmca/runtime/session.hpp"

namespace mmca::hardware {

void register_net_backend(runtime::InterfaceRegistry& registry, const std::string& interface_name) {
  if (registry.has(interface_name, "net")) return;
  registry.add(interface_name, "net", [interface_name](const runtime::InterfaceOptions& options) {
    runtime::InterfaceOptions rest = options;
    std::optional<std::array<std::uint8_t, 32>> hash;
    if (auto it = rest.find("ir_sha256"); it != rest.end()) {
      try {
        hash = analysis::sha256_from_hex(it->second);
      } catch (const analysis::CertificateError& e) {
        throw std::invalid_argument(std::string("net option ") + e.what());
      }
      rest.erase(it);
    }
    NetOptions o = net_options_from(rest);
    o.interface_name = interface_name;
    o.ir_sha256 = hash;
    try {
      return std::unique_ptr<runtime::Interface>(std::make_unique<NetInterface>(o));
    } catch (const NetError& e) {
      // No session is an error binding the program to its interface (exit 1), not a fault.
      throw runtime::BindError(e.what());
    }
  });
}

void configure_net_backend(runtime::InterfaceRegistry& registry, const ir::Program& program,
                           double requested_hz, runtime::InterfaceOptions& options) {
  if (auto keys = options.find("keys"); keys == options.end() || keys->second.empty())
    throw std::invalid_argument("--backend net needs --keys DIR");
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6f", ir::cycle_rate_hz(program, requested_hz));
  options.emplace("rate", rate);
  register_net_backend(registry, runtime::interface_name_of(program));
}

}  // namespace mmca::hardware
