// An interface is the engine's view of a robot: it is sampled (read) and commanded (write) once
// per control cycle. The seed paper registers interfaces by name ("Puma560_XR4000") so that a
// spec can go from the simulator to the hardware by naming another backend; the engine checks
// the spec's declared CHANNELs against the interface's command channels when it binds a program.
#pragma once

#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/runtime/state.hpp"

namespace mmca::runtime {

struct InterfaceInfo {
  std::string name;     // "Puma560_XR4000"
  std::string backend;  // "sim", "net", ...
  /// Layout of the desired state the engine writes (the spec's declared CHANNELs).
  std::vector<ChannelSpec> command;
  /// Layout of the measured state the engine reads (may hold more than the command channels,
  /// e.g. the base's commanded twist that an estimator needs).
  std::vector<ChannelSpec> sensors;
  /// Names of the extra values probe() writes into every trace record (ground truth in sim).
  std::vector<std::string> probe_columns;
};

/// Options a backend is created with (`key=value` strings; each backend documents its keys and
/// rejects unknown ones).
using InterfaceOptions = std::map<std::string, std::string>;

class Interface {
 public:
  virtual ~Interface() = default;

  virtual const InterfaceInfo& info() const = 0;

  /// Called at the start of every engine wake-up with the engine time (s). A simulator
  /// integrates its plant up to t_s (lock-step in simulated time, paced by the wall clock in real
  /// time); hardware backends do nothing.
  virtual void advance_to(double t_s) { (void)t_s; }

  /// Samples the sensors into `measured` (layout info().sensors), setting `updated` on channels
  /// with new values and their stamps. Returns false when the robot did not answer this cycle.
  /// Must not allocate.
  virtual bool read(double t_s, State& measured) = 0;

  /// Sends the channels of `desired` (layout info().command) whose `updated` flag is set.
  /// Must not allocate.
  virtual void write(double t_s, const State& desired) = 0;

  /// The defined safe stop: hold the arm where it is, bring the base to zero velocity. Called by
  /// the engine on a fault; must be idempotent and must not throw.
  virtual void safe_stop(double t_s, std::string_view reason) noexcept = 0;

  /// Values for info().probe_columns, written into every trace record (out has at least that
  /// many elements). Must not allocate.
  virtual void probe(std::span<double> out) const { (void)out; }
};

}  // namespace mmca::runtime
