// A driver in a shared library, as a user would write one: a one-joint robot whose measured
// position is the last command (an ideal servo). Built twice: with the right entry and, with
// MMCA_TEST_BAD_ABI, claiming another ABI version.
#include "mmca/runtime/driver.hpp"

namespace {

class EchoDriver final : public mmca::runtime::Driver {
 public:
  const mmca::runtime::DriverInfo& info() const override { return info_; }
  void configure(const mmca::runtime::InterfaceOptions& options) override {
    if (!options.empty()) throw std::invalid_argument("echo driver: no options");
    info_.name = "echo";
    info_.interface = "OneJoint";
    info_.command = {{"joint", 1, 0.0}};
    info_.sensors = {{"joint", 1, 0.0}};
    info_.max_rate_hz = 500.0;
  }
  void activate() override { active_ = true; }
  bool read(double t_s, mmca::runtime::State& measured) override {
    measured.at(0, 0) = q_;
    measured.set_updated(0);
    measured.set_stamp(0, t_s);
    return active_;
  }
  void write(double, const mmca::runtime::State& desired) override {
    if (desired.updated(0)) q_ = desired.at(0, 0);
  }
  void deactivate() override { active_ = false; }
  void hold(std::string_view) noexcept override { active_ = false; }

 private:
  mmca::runtime::DriverInfo info_;
  double q_ = 0.0;
  bool active_ = false;
};

mmca::runtime::Driver* create() {
  return new EchoDriver;
}
void destroy(mmca::runtime::Driver* d) {
  delete d;
}

#ifdef MMCA_TEST_BAD_ABI
mmca::runtime::DriverEntry entry = [] {
  auto e = mmca::runtime::make_driver_entry("echo_bad", create, destroy);
  e.abi_version = mmca::runtime::kDriverAbiVersion + 1;
  return e;
}();
#else
const mmca::runtime::DriverEntry entry = mmca::runtime::make_driver_entry("echo", create, destroy);
#endif

}  // namespace

extern "C" __attribute__((visibility("default"))) const mmca::runtime::DriverEntry*
mmca_driver_entry_v1() {
  return &entry;
}
