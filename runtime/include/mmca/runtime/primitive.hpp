// The primitive contract of the runtime, modernized from the seed paper's `Primitive` class:
//   enter()          the initialization part, run once when the node is entered;
//   desired_state()  the paper's getState(): the desired joint angles / platform pose, with an
//                    updated flag per channel so that slow channels are computed at their rate;
//   jump()           the paper's jumpTo(): the index of the triggered event in the order the
//                    type's PRIMITIVE declaration lists them, or kNoEvent.
// A C++ primitive type is registered with a PrimitiveSpec naming its parameters and events; the
// registry checks that against the declared contract (ir::PrimitiveType) when a program is bound.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mmca/ir/ir.hpp"
#include "mmca/runtime/state.hpp"

namespace mmca::runtime {

/// jump() result when no event is triggered.
inline constexpr int kNoEvent = -1;

/// What a primitive sees in a control cycle. Times are engine time in seconds.
struct Context {
  double t = 0.0;       // this cycle's deadline (engine clock), s
  double t_node = 0.0;  // time since the current node was entered, s
  double dt = 0.0;      // the automaton's cycle period, s
  std::uint64_t cycle = 0;
  const State* measured = nullptr;  // the interface's latest sample (layout: sensor channels)
  /// due[c]: command channel c is due this cycle at its declared RATE (always true for channels
  /// at or above the automaton's rate). A primitive may compute a slow channel only when due.
  std::array<bool, kMaxChannels> due{};

  bool channel_due(int c) const { return due[static_cast<std::size_t>(c)]; }
};

class Primitive {
 public:
  virtual ~Primitive() = default;
  /// Initialization when the node is entered (before the first desired_state of the node).
  virtual void enter(const Context& ctx) = 0;
  /// Writes the desired state. `desired` still holds the last commanded values; a channel keeps
  /// them unless the primitive writes it and sets its updated flag.
  virtual void desired_state(const Context& ctx, State& desired) = 0;
  /// The triggered event (index into the type's declared events) or kNoEvent.
  virtual int jump(const Context& ctx) = 0;
};

/// Everything a factory may use to build the primitive of one node.
struct BindContext {
  const ir::Program& program;
  int node = -1;                                  // index into program.nodes
  std::span<const ChannelSpec> command_channels;  // desired-state layout
  std::span<const ChannelSpec> sensor_channels;   // measured-state layout
  std::span<double> model_state;  // the automaton's continuous variables (Program::variables)
  double period_s = 0.01;         // the automaton's cycle period
  int model_substeps = 4;         // RK4 steps per cycle for model primitives
  const std::map<std::string, std::string>* options =
      nullptr;  // AutomatonOptions::primitive_options

  const ir::Node& ir_node() const { return program.nodes[static_cast<std::size_t>(node)]; }
  /// The node's value of parameter `name`; throws BindError naming the node if it has none.
  const ir::ParamValue& param(std::string_view name) const;
  /// The primitive option `key`, or `fallback`.
  std::string option(const std::string& key, const std::string& fallback) const;
};

/// A parameter the C++ implementation reads.
struct ParamSpec {
  std::string name;
  ir::ParamKind kind = ir::ParamKind::Quantity;
  ir::Dim dim;  // Quantity only
};

/// The contract a C++ primitive type implements, and how to build it.
struct PrimitiveSpec {
  std::string type;
  std::vector<ParamSpec> params;
  std::vector<std::string> events;  // the order is the integer jump() returns
  std::function<std::unique_ptr<Primitive>(const BindContext&)> make;
};

}  // namespace mmca::runtime
