#include "mmca/runtime/driver.hpp"

#include <dlfcn.h>

#include <utility>

namespace mmca::runtime {

void DriverRegistry::add(const std::string& name, Factory factory) {
  if (name.empty()) throw std::invalid_argument("driver registry: empty driver name");
  if (!factory) throw std::invalid_argument("driver registry: no factory for '" + name + "'");
  if (!factories_.emplace(name, std::move(factory)).second)
    throw std::invalid_argument("driver registry: driver '" + name + "' is already registered");
}

bool DriverRegistry::has(const std::string& name) const {
  return factories_.count(name) != 0;
}

std::unique_ptr<Driver> DriverRegistry::create(const std::string& name) const {
  auto it = factories_.find(name);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& [n, f] : factories_) known += (known.empty() ? "" : ", ") + n;
    throw DriverError("no driver '" + name +
                      "' (registered: " + (known.empty() ? std::string("none") : known) +
                      "; a driver library is loaded with --driver-lib)");
  }
  return it->second();
}

std::vector<std::string> DriverRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [n, f] : factories_) out.push_back(n);
  return out;
}

DriverRegistry& global_drivers() {
  static DriverRegistry registry;
  return registry;
}

namespace {

std::string mismatch(const std::string& path, const char* what, std::uint32_t lib,
                     std::uint32_t ours) {
  return path + ": driver library " + what + " " + std::to_string(lib) + ", this mmca expects " +
         std::to_string(ours) + " (rebuild the driver against this version)";
}

}  // namespace

std::string load_driver_library(const std::string& path, DriverRegistry& registry) {
  // RTLD_LOCAL: the library's symbols do not leak into later libraries.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    throw DriverError(path + ": cannot load driver library: " + (err ? err : "unknown error"));
  }
  using EntryFn = const DriverEntry* (*)();
  void* sym = dlsym(handle, kDriverEntrySymbol);
  if (sym == nullptr) {
    dlclose(handle);
    throw DriverError(path + ": not an MMCA driver library (no symbol " +
                      std::string(kDriverEntrySymbol) + ")");
  }
  const DriverEntry* e = reinterpret_cast<EntryFn>(sym)();
  std::string error;
  if (e == nullptr) {
    error = path + ": " + kDriverEntrySymbol + " returned no entry";
  } else if (e->abi_version != kDriverAbiVersion) {
    error = mismatch(path, "ABI version", e->abi_version, kDriverAbiVersion);
  } else if (e->state_bytes != sizeof(State)) {
    error = mismatch(path, "State size", e->state_bytes, static_cast<std::uint32_t>(sizeof(State)));
  } else if (e->max_channels != static_cast<std::uint32_t>(kMaxChannels) ||
             e->channel_size != static_cast<std::uint32_t>(kMaxChannelSize)) {
    error = mismatch(path, "channel capacity", e->max_channels * 1000 + e->channel_size,
                     static_cast<std::uint32_t>(kMaxChannels * 1000 + kMaxChannelSize));
  } else if (e->name == nullptr || e->name[0] == '\0' || e->create == nullptr ||
             e->destroy == nullptr) {
    error = path + ": driver entry without a name, create or destroy function";
  } else if (registry.has(e->name)) {
    error = path + ": a driver named '" + e->name + "' is already registered";
  }
  if (!error.empty()) {
    dlclose(handle);
    throw DriverError(error);
  }
  auto create = e->create;
  auto destroy = e->destroy;
  registry.add(e->name, [create, destroy]() -> std::unique_ptr<Driver> {
    // The library's object, destroyed by the library (its allocator, its vtable).
    struct Owned final : Driver {
      Driver* d;
      void (*destroy)(Driver*);
      Owned(Driver* driver, void (*del)(Driver*)) : d(driver), destroy(del) {}
      ~Owned() override { destroy(d); }
      const DriverInfo& info() const override { return d->info(); }
      void configure(const InterfaceOptions& o) override { d->configure(o); }
      void activate() override { d->activate(); }
      bool read(double t, State& m) override { return d->read(t, m); }
      void write(double t, const State& s) override { d->write(t, s); }
      void deactivate() override { d->deactivate(); }
      void hold(std::string_view r) noexcept override { d->hold(r); }
      void probe(std::span<double> out) const override { d->probe(out); }
    };
    Driver* raw = create();
    if (raw == nullptr) throw DriverError("driver library: create() returned null");
    return std::make_unique<Owned>(raw, destroy);
  });
  return e->name;  // static storage in the library, which stays loaded
}

namespace {

class InterfaceDriver final : public Driver {
 public:
  InterfaceDriver(std::string name,
                  std::function<std::unique_ptr<Interface>(const InterfaceOptions&)> make,
                  double max_rate_hz)
      : make_(std::move(make)) {
    info_.name = std::move(name);
    info_.max_rate_hz = max_rate_hz;
  }

  const DriverInfo& info() const override { return info_; }

  void configure(const InterfaceOptions& options) override {
    options_ = options;
    iface_ = make_(options_);
    const InterfaceInfo& ii = iface_->info();
    info_.interface = ii.name;
    info_.command = ii.command;
    info_.sensors = ii.sensors;
    info_.probe_columns = ii.probe_columns;
  }

  void activate() override {
    if (!iface_) throw DriverError("driver '" + info_.name + "': activate() before configure()");
    if (held_) iface_ = make_(options_);
    held_ = false;
  }

  bool read(double t_s, State& measured) override {
    t_last_ = t_s;
    iface_->advance_to(t_s);
    return iface_->read(t_s, measured);
  }
  void write(double t_s, const State& desired) override { iface_->write(t_s, desired); }
  void deactivate() override {}
  void hold(std::string_view reason) noexcept override {
    if (iface_ && !held_) iface_->safe_stop(t_last_, reason);
    held_ = true;
  }
  void probe(std::span<double> out) const override { iface_->probe(out); }

 private:
  DriverInfo info_;
  std::function<std::unique_ptr<Interface>(const InterfaceOptions&)> make_;
  InterfaceOptions options_;
  std::unique_ptr<Interface> iface_;
  bool held_ = false;
  double t_last_ = 0.0;
};

}  // namespace

std::unique_ptr<Driver> driver_from_interface(
    std::string driver_name,
    std::function<std::unique_ptr<Interface>(const InterfaceOptions&)> make, double max_rate_hz) {
  return std::make_unique<InterfaceDriver>(std::move(driver_name), std::move(make), max_rate_hz);
}

}  // namespace mmca::runtime
