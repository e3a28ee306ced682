// The driver API: what a user implements to connect a robot, in the spirit of ros2_control's
// hardware interface. A driver runs next to the robot (inside `mmca hw-server`, or in-process);
// the engine reaches it through an Interface (the network backend, or interface_from_driver).
//
// Life cycle:  configure(options) -> activate() -> { read(t), write(t) }* -> deactivate()
//              hold() may come at any time after configure (watchdog, client's safe stop, fault)
//              and latches: read/write are not called again until activate().
// Drivers are registered by name (DriverRegistry) or loaded from a shared library with a
// versioned entry symbol (load_driver_library). docs/hardware.md is the user's guide.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/runtime/interface.hpp"
#include "mmca/runtime/state.hpp"

namespace mmca::runtime {

/// What a driver serves: its channel layout and its rate limits.
struct DriverInfo {
  std::string name;       // the driver ("sim", "my_robot")
  std::string interface;  // the interface it implements ("Puma560_XR4000")
  std::vector<ChannelSpec> command;
  std::vector<ChannelSpec> sensors;
  std::vector<std::string> probe_columns;
  double max_rate_hz = 0.0;  // fastest control rate the robot accepts (0: no limit)
};

class Driver {
 public:
  virtual ~Driver() = default;
  /// Valid after configure().
  virtual const DriverInfo& info() const = 0;
  /// Reads the options (`key=value`, documented per driver; unknown keys are an error: throw
  /// std::invalid_argument naming the key). May be called once.
  virtual void configure(const InterfaceOptions& options) = 0;
  /// Powers up / releases the brakes. Also called to resume after hold(). Throws on failure.
  virtual void activate() = 0;
  /// Samples the sensors at engine time t_s (layout info().sensors) and sets `updated` and the
  /// stamps of fresh channels; false when the robot did not answer. Must not allocate.
  virtual bool read(double t_s, State& measured) = 0;
  /// Commands the updated channels of `desired` (layout info().command). Must not allocate.
  virtual void write(double t_s, const State& desired) = 0;
  /// Powers down in an orderly way (end of a session).
  virtual void deactivate() = 0;
  /// Brakes or holds position now; idempotent; must not throw.
  virtual void hold(std::string_view reason) noexcept = 0;
  /// Values of info().probe_columns (ground truth of a simulator; real drivers have none).
  virtual void probe(std::span<double> out) const { (void)out; }
};

class DriverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DriverRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Driver>()>;
  /// Throws std::invalid_argument for an empty name or a duplicate.
  void add(const std::string& name, Factory factory);
  bool has(const std::string& name) const;
  /// Throws DriverError listing the registered names when there is none called `name`.
  std::unique_ptr<Driver> create(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::map<std::string, Factory> factories_;
};

DriverRegistry& global_drivers();

// ---- drivers in shared libraries ------------------------------------------------------------
//
// A driver library exports one C symbol, `mmca_driver_entry_v1`, returning a pointer to a static
// DriverEntry. The loader checks abi_version and the layout constants below before it calls
// anything else, so a library built against another MMCA is refused with a clear message.

inline constexpr std::uint32_t kDriverAbiVersion = 1;
inline constexpr const char* kDriverEntrySymbol = "mmca_driver_entry_v1";

struct DriverEntry {
  std::uint32_t abi_version;   // kDriverAbiVersion
  std::uint32_t state_bytes;   // sizeof(State)
  std::uint32_t max_channels;  // kMaxChannels
  std::uint32_t channel_size;  // kMaxChannelSize
  const char* name;            // registered under this name
  Driver* (*create)();         // a new driver (owned by the caller, freed by destroy)
  void (*destroy)(Driver*);
};

/// The entry a library should return (fills in the layout constants of this build).
constexpr DriverEntry make_driver_entry(const char* name, Driver* (*create)(),
                                        void (*destroy)(Driver*)) {
  return {kDriverAbiVersion,
          static_cast<std::uint32_t>(sizeof(State)),
          static_cast<std::uint32_t>(kMaxChannels),
          static_cast<std::uint32_t>(kMaxChannelSize),
          name,
          create,
          destroy};
}

/// dlopen()s `path`, checks its entry and registers the driver in `registry`; returns its name.
/// The library stays loaded for the life of the process. Throws DriverError (the path and what
/// is wrong: not found, no entry symbol, ABI or layout mismatch, duplicate name).
std::string load_driver_library(const std::string& path, DriverRegistry& registry);

// ---- adapters ---------------------------------------------------------------------------------

/// A driver over an in-process interface (the simulator is one driver this way): read() advances
/// the interface to t then samples it; hold() is its safe stop. `make` builds the interface from
/// the options at configure() and again at an activate() after a hold (a simulator's safe stop
/// latches, so resuming starts a fresh plant).
std::unique_ptr<Driver> driver_from_interface(
    std::string driver_name,
    std::function<std::unique_ptr<Interface>(const InterfaceOptions&)> make,
    double max_rate_hz = 0.0);

}  // namespace mmca::runtime
