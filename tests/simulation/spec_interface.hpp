// A robot for engine-oracle tests: the spec's own interface, channel by channel, that answers
// every read and accepts every write (the simulator and runtime::Engine run the same program).
#pragma once

#include <string_view>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/interface.hpp"

namespace mmca::simulation::test {

class SpecInterface : public runtime::Interface {
 public:
  explicit SpecInterface(const ir::Program& p) {
    info_.name = p.interface.name;
    info_.backend = "test";
    for (const auto& c : p.interface.channels) info_.command.push_back({c.name, c.size, c.rate_hz});
    info_.sensors = info_.command;
  }
  const runtime::InterfaceInfo& info() const override { return info_; }
  bool read(double, runtime::State&) override { return true; }
  void write(double, const runtime::State&) override {}
  void safe_stop(double, std::string_view) noexcept override {}

 private:
  runtime::InterfaceInfo info_;
};

}  // namespace mmca::simulation::test
