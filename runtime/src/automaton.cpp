#include "mmca/runtime/automaton.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <exception>

#include "mmca/ir/cycle.hpp"
#include "mmca/ir/limits.hpp"
#include "mmca/runtime/model_primitive.hpp"
#include "mmca/runtime/monitor.hpp"

namespace mmca::runtime {

namespace {

// The command channels the spec declares (indices into iface.command), each checked against
// the interface by name and size; a spec without an INTERFACE list declares them all.
std::vector<int> declared_channels(const ir::Program& p, const InterfaceInfo& iface) {
  const std::string where = location_prefix(p, p.interface.loc);
  // The spec's interface must be the one we run against, channel by channel.
  if (!p.interface.name.empty() && p.interface.name != iface.name) {
    throw BindError(where + "the spec uses interface '" + p.interface.name +
                    "' but the engine runs interface '" + iface.name + "'");
  }
  std::vector<int> declared;  // command-channel indices the spec declares
  for (const auto& ch : p.interface.channels) {
    const int c = find_channel(iface.command, ch.name);
    if (c < 0) {
      std::string have;
      for (const auto& k : iface.command) have += " " + k.name;
      throw BindError(location_prefix(p, ch.loc) + "channel '" + ch.name +
                      "' is not a command channel of interface '" + iface.name +
                      "' (it has:" + have + ")");
    }
    if (iface.command[static_cast<std::size_t>(c)].size != ch.size) {
      throw BindError(location_prefix(p, ch.loc) + "channel '" + ch.name + "' has " +
                      std::to_string(ch.size) + " elements in the spec but " +
                      std::to_string(iface.command[static_cast<std::size_t>(c)].size) +
                      " in interface '" + iface.name + "'");
    }
    declared.push_back(c);
  }
  if (p.interface.channels.empty()) {
    for (std::size_t c = 0; c < iface.command.size(); ++c) declared.push_back(static_cast<int>(c));
  }
  return declared;
}

// Continuous state: VERIFY INIT midpoints, then overrides, clamped into declared ranges.
std::vector<double> initial_state(const ir::Program& p, const AutomatonOptions& options) {
  std::vector<double> x(p.variables.size(), 0.0);
  for (std::size_t v = 0; v < p.variables.size(); ++v) {
    if (p.variables[v].range) {
      x[v] = std::clamp(0.0, p.variables[v].range->lo, p.variables[v].range->hi);
    }
  }
  if (p.verify) {
    for (const auto& init : p.verify->init) {
      if (init.var >= 0 && init.var < static_cast<int>(x.size())) {
        x[static_cast<std::size_t>(init.var)] = 0.5 * (init.range.lo + init.range.hi);
      }
    }
  }
  for (const auto& [name, value] : options.initial_values) {
    auto v = p.find_variable(name);
    if (!v) {
      throw BindError("automaton '" + options.name + "': no model variable '" + name + "'");
    }
    x[static_cast<std::size_t>(*v)] = value;
  }
  return x;
}

// [node][event] -> target node, ir::kEndNode, kUnmapped or kFaultStop.
std::vector<std::vector<int>> transition_table(const ir::Program& p) {
  std::vector<std::vector<int>> table(p.nodes.size());
  for (std::size_t n = 0; n < p.nodes.size(); ++n) {
    const ir::Node& node = p.nodes[n];
    table[n].assign(node.events.size(), kUnmapped);
    for (std::size_t e = 0; e < node.events.size(); ++e)
      if (node.events[e].fault) table[n][e] = kFaultStop;
    for (const auto& t : node.transitions) {
      if (t.event < 0 || t.event >= static_cast<int>(node.events.size()) ||
          (t.target != ir::kEndNode &&
           (t.target < 0 || t.target >= static_cast<int>(p.nodes.size())))) {
        throw BindError(location_prefix(p, t.loc) + "node '" + node.name +
                        "': malformed transition");
      }
      table[n][static_cast<std::size_t>(t.event)] = t.target;
    }
  }
  return table;
}

}  // namespace

Automaton::Automaton(std::shared_ptr<const ir::Program> program, AutomatonOptions options,
                     const PrimitiveRegistry& registry, const InterfaceInfo& iface)
    : program_(std::move(program)), options_(std::move(options)), iface_(&iface) {
  if (!program_) throw BindError("Automaton: no program");
  const ir::Program& p = *program_;
  if (options_.name.empty()) options_.name = p.files.empty() ? "automaton" : p.files.front();
  const std::vector<int> declared = declared_channels(p, iface);

  rate_hz_ = cycle_rate_hz(p, options_);
  if (!(rate_hz_ >= ir::kMinRateHz && rate_hz_ <= ir::kMaxRateHz)) {
    throw BindError("automaton '" + options_.name + "': rate " + std::to_string(rate_hz_) +
                    " Hz is outside [0.001, 100000] (the representable periods)");
  }
  period_ns_ = ir::cycle_period_ns(rate_hz_);
  own_channels(declared);
  desired_ = State(iface.command);

  x_ = initial_state(p, options_);
  if (p.initial_node < 0 || p.initial_node >= static_cast<int>(p.nodes.size())) {
    throw BindError(location_prefix(p, p.initial_loc) + "the program has no valid initial node");
  }
  table_ = transition_table(p);
  registry_ = &registry;
  for (std::size_t n = 0; n < p.nodes.size(); ++n) {
    primitives_.push_back(bind_node(p, static_cast<int>(n)));
  }
  pre_x_.assign(x_.size(), 0.0);
  for (std::size_t n = 0; n < p.nodes.size(); ++n)
    entry_ranges_.push_back(entry_checks(p, static_cast<int>(n)));
}

// The channels this automaton drives (options.channels, else every declared one) and the
// others, and each declared channel's command period (0: every cycle; a channel slower than
// the cycle is commanded at its own rate).
void Automaton::own_channels(const std::vector<int>& declared) {
  const ir::Program& p = *program_;
  const InterfaceInfo& iface = *iface_;
  if (options_.channels.empty()) {
    for (int c : declared) owned_[static_cast<std::size_t>(c)] = true;
  } else {
    for (const auto& name : options_.channels) {
      const int c = find_channel(iface.command, name);
      if (c < 0 || std::find(declared.begin(), declared.end(), c) == declared.end()) {
        throw BindError("automaton '" + options_.name + "': channel '" + name +
                        "' is not declared by its spec");
      }
      owned_[static_cast<std::size_t>(c)] = true;
    }
  }
  for (int c = 0; c < static_cast<int>(iface.command.size()); ++c) {
    (owned_[static_cast<std::size_t>(c)] ? owned_list_ : foreign_list_).push_back(c);
  }
  for (const auto& ch : p.interface.channels) {
    if (!(ch.rate_hz >= ir::kMinRateHz && ch.rate_hz <= ir::kMaxRateHz))
      throw BindError("channel '" + ch.name + "': rate " + std::to_string(ch.rate_hz) +
                      " Hz is outside [0.001, 100000] (the representable periods)");
    const auto c = static_cast<std::size_t>(find_channel(iface.command, ch.name));
    channel_period_ns_[c] =
        ch.rate_hz > 0.0 && ch.rate_hz < rate_hz_ ? ir::cycle_period_ns(ch.rate_hz) : 0;
  }
}

Automaton::EntryChecks Automaton::entry_checks(const ir::Program& p, int n) const {
  if (n < 0 || n >= static_cast<int>(p.nodes.size()))
    throw BindError("entry_checks: no node " + std::to_string(n));
  const ir::Node& node = p.nodes[static_cast<std::size_t>(n)];
  EntryChecks checks;
  for (const ir::RangeReset& r : node.entry_ranges) {
    if (r.var < 0 || r.var >= static_cast<int>(x_.size()))
      throw BindError(location_prefix(p, r.loc) + "node '" + node.name +
                      "': ENTRY range of an undeclared variable");
    checks.push_back({r.var, ir::CompiledExpr(r.lo), ir::CompiledExpr(r.hi)});
  }
  return checks;
}

bool Automaton::enter_node(const Context& ctx) {
  const auto& checks = entry_ranges_[static_cast<std::size_t>(node_)];
  if (!checks.empty()) std::copy(x_.begin(), x_.end(), pre_x_.begin());
  primitives_[static_cast<std::size_t>(node_)]->enter(ctx);
  const ir::EvalPoint pre{pre_x_, {}, node_};
  for (const EntryRangeCheck& c : checks) {
    const double lo = c.lo.eval(pre), hi = c.hi.eval(pre);
    const double x = x_[static_cast<std::size_t>(c.var)];
    if (lo <= x && x <= hi) continue;  // NaN anywhere: outside
    const ir::Node& n = program_->nodes[static_cast<std::size_t>(node_)];
    set_fault(FaultKind::EntryRange,
              "node '%s' (type %s): on entry %s = %.9g lies outside its ENTRY range [%.9g, %.9g]: "
              "the run left the model, safe stop",
              n.name.c_str(), n.type.c_str(),
              program_->variables[static_cast<std::size_t>(c.var)].name.c_str(), x, lo, hi);
    return false;
  }
  return true;
}

Automaton::~Automaton() = default;

double Automaton::cycle_rate_hz(const ir::Program& program, const AutomatonOptions& options) {
  return ir::cycle_rate_hz(program, options.rate_hz);
}

void Automaton::attach_monitor(std::unique_ptr<Monitor> monitor) {
  monitor_ = std::move(monitor);
}

std::unique_ptr<Primitive> Automaton::bind_node(const ir::Program& p, int n) const {
  if (n < 0 || n >= static_cast<int>(p.nodes.size()))
    throw BindError("bind_node: no node " + std::to_string(n));
  const ir::Node& node = p.nodes[static_cast<std::size_t>(n)];
  const ir::PrimitiveType* type = nullptr;
  if (node.type_index >= 0 && node.type_index < static_cast<int>(p.types.size())) {
    type = &p.types[static_cast<std::size_t>(node.type_index)];
  }
  if (type == nullptr || type->name != node.type) {
    throw BindError(location_prefix(p, node.loc) + "node '" + node.name + "': type '" + node.type +
                    "' is not declared in the program");
  }
  BindContext ctx{p,
                  n,
                  iface_->command,
                  iface_->sensors,
                  std::span<double>(const_cast<std::vector<double>&>(x_)),
                  1.0 / rate_hz_,
                  options_.model_substeps,
                  &options_.primitive_options};
  if (const PrimitiveSpec* spec = registry_->find(node.type)) {
    auto problems = check_contract(*spec, *type);
    if (!problems.empty()) {
      std::string msg = location_prefix(p, type->loc) + "the C++ implementation of primitive '" +
                        type->name + "' does not match its declaration:";
      for (const auto& pr : problems) msg += "\n  - " + pr;
      throw BindError(msg);
    }
    auto prim = spec->make(ctx);
    if (!prim) throw BindError("primitive factory for '" + type->name + "' returned nothing");
    return prim;
  }
  if (type->has_model) return std::make_unique<ModelPrimitive>(ctx);
  throw BindError(location_prefix(p, node.loc) + "node '" + node.name + "': primitive type '" +
                  node.type + "' has no registered C++ implementation and no model to run");
}

int Automaton::target(int node, int event) const {
  return table_[static_cast<std::size_t>(node)][static_cast<std::size_t>(event)];
}

int Automaton::find_event(const char* event) const {
  if (node_ < 0) return kNoEvent;
  const auto& events = program_->nodes[static_cast<std::size_t>(node_)].events;
  for (std::size_t e = 0; e < events.size(); ++e) {
    if (std::strcmp(events[e].name.c_str(), event) == 0) return static_cast<int>(e);
  }
  return kNoEvent;
}

void Automaton::exchange_primitive(int node, std::unique_ptr<Primitive>& replacement,
                                   EntryChecks& checks) {
  primitives_[static_cast<std::size_t>(node)].swap(replacement);
  entry_ranges_[static_cast<std::size_t>(node)].swap(checks);  // std::vector::swap: no allocation
  if (node == node_) reenter_ = true;
}

void Automaton::adopt_desired(const State& previous) {
  for (int c = 0; c < desired_.channel_count() && c < previous.channel_count(); ++c) {
    if (previous.size(c) != desired_.size(c)) continue;
    for (int i = 0; i < desired_.size(c); ++i) desired_.at(c, i) = previous.at(c, i);
  }
}

void Automaton::set_fault(FaultKind kind, const char* fmt, ...) {
  fault_kind_ = kind;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(fault_message_.data(), fault_message_.size(), fmt, args);
  va_end(args);
}

// The channels due this cycle: every cycle for a channel at the automaton's rate, else at the
// channel's own period (a missed period is skipped, never commanded twice in one cycle).
void Automaton::mark_due(Context& ctx, std::int64_t t_ns) {
  for (const int c : owned_list_) {
    const auto cu = static_cast<std::size_t>(c);
    if (channel_period_ns_[cu] == 0) {
      ctx.due[cu] = true;
    } else if (t_ns >= next_due_ns_[cu]) {
      ctx.due[cu] = true;
      next_due_ns_[cu] += channel_period_ns_[cu];
      if (next_due_ns_[cu] <= t_ns) next_due_ns_[cu] = t_ns + channel_period_ns_[cu];
    }
  }
}

CycleOutcome Automaton::fault_outcome(CycleOutcome out) const {
  out.result = CycleResult::Fault;
  out.from = node_;
  return out;
}

CycleOutcome Automaton::cycle(std::int64_t t_ns, const State& measured, int injected_event) {
  CycleOutcome out;
  if (ended_) {
    out.result = CycleResult::End;
    return out;
  }
  Context ctx;
  ctx.t = static_cast<double>(t_ns) * 1e-9;
  ctx.dt = static_cast<double>(period_ns_) * 1e-9;
  ctx.cycle = cycles_++;
  ctx.measured = &measured;
  mark_due(ctx, t_ns);
  desired_.clear_updated();

  const char* phase = "enter";
  try {
    if (!decide_node(ctx, t_ns, injected_event, out, phase)) return out;
    if (!monitor_holds(t_ns, measured)) return fault_outcome(out);
    phase = "desired_state";
    primitives_[static_cast<std::size_t>(node_)]->desired_state(ctx, desired_);
  } catch (const std::exception& e) {
    const ir::Node& n = program_->nodes[static_cast<std::size_t>(node_)];
    set_fault(FaultKind::PrimitiveThrew, "node '%s' (type %s) threw in %s(): %s", n.name.c_str(),
              n.type.c_str(), phase, e.what());
    return fault_outcome(out);
  } catch (...) {
    const ir::Node& n = program_->nodes[static_cast<std::size_t>(node_)];
    set_fault(FaultKind::PrimitiveThrew,
              "node '%s' (type %s) threw a non-standard exception in %s()", n.name.c_str(),
              n.type.c_str(), phase);
    return fault_outcome(out);
  }
  check_desired(out);
  return out;
}

// The node of this cycle: the initial node on the first cycle, a swapped node re-entered, else
// the event of jump() (or the injected one) and its transition. False: the cycle ends with
// `out` (a fault, End). `phase` names the primitive call under way, for a fault message.
bool Automaton::decide_node(Context& ctx, std::int64_t t_ns, int injected_event, CycleOutcome& out,
                            const char*& phase) {
  bool entered = true;
  if (!started_) {
    started_ = true;
    node_ = program_->initial_node;
    entry_ns_ = t_ns;
    start_ns_ = t_ns;
    entered = enter_node(ctx);
  } else if (reenter_) {
    reenter_ = false;
    entry_ns_ = t_ns;
    entered = enter_node(ctx);
  } else {
    ctx.t_node = static_cast<double>(t_ns - entry_ns_) * 1e-9;
    phase = "jump";
    const int event = injected_event != kNoEvent
                          ? injected_event
                          : primitives_[static_cast<std::size_t>(node_)]->jump(ctx);
    if (event == kNoEvent) return true;
    switch (take_event(event, out)) {
      case Taken::Stop:
        return false;
      case Taken::Stay:
        return true;
      case Taken::Enter:
        entry_ns_ = t_ns;
        ctx.t_node = 0.0;
        phase = "enter";
        entered = enter_node(ctx);
        break;
    }
  }
  if (!entered) out = fault_outcome(out);
  return entered;
}

// The transition of `event` from the current node, recorded in `out`. Enter: node_ is the
// target now, to be entered; Stay: unmapped, ignored; Stop: End or a fault ends the cycle.
Automaton::Taken Automaton::take_event(int event, CycleOutcome& out) {
  const ir::Node& n = program_->nodes[static_cast<std::size_t>(node_)];
  const auto& row = table_[static_cast<std::size_t>(node_)];
  if (event < 0 || event >= static_cast<int>(row.size())) {
    set_fault(FaultKind::PrimitiveThrew,
              "node '%s' (type %s): jump() returned %d but the type declares %zu events",
              n.name.c_str(), n.type.c_str(), event, row.size());
    out = fault_outcome(out);
    return Taken::Stop;
  }
  out.from = node_;
  out.event = event;
  const int to = row[static_cast<std::size_t>(event)];
  if (to == kUnmapped) {
    out.result = CycleResult::Ignored;
    return Taken::Stay;
  }
  if (to == kFaultStop) {
    // An unmapped fault event: the safe stop, never "logged and ignored" (language.md 5.6).
    set_fault(FaultKind::FaultEvent,
              "node '%s' (type %s): fault event '%s' has no TRANSITION: safe stop", n.name.c_str(),
              n.type.c_str(), n.events[static_cast<std::size_t>(event)].name.c_str());
    out.result = CycleResult::Fault;
    return Taken::Stop;
  }
  if (to == ir::kEndNode) {
    out.result = CycleResult::End;
    out.to = ir::kEndNode;
    ended_ = true;
    return Taken::Stop;  // End: nothing more is commanded; the interface holds the last setpoint
  }
  out.result = CycleResult::Transition;
  out.to = to;
  node_ = to;
  return Taken::Enter;
}

// The monitor (monitor.hpp) at the cycle instant, after the event decision: the node the
// automaton stays in or has just entered, on the state at this instant (language.md 5.6:
// an invariant holds at the instants a node is in; the overshoot before a guard is seen
// ends in the jump and is not a violation). False: a MonitorViolation fault is set.
bool Automaton::monitor_holds(std::int64_t t_ns, const State& measured) {
  if (!monitor_) return true;
  char msg[384];
  const double elapsed_s = static_cast<double>(t_ns - start_ns_) * 1e-9;
  if (monitor_->check(node_, x_, measured, msg, elapsed_s)) return true;
  set_fault(FaultKind::MonitorViolation, "%s", msg);
  return false;
}

// Channels this automaton does not drive are not its to command; a non-finite value in one it
// drives is a fault (the channel is then not written).
void Automaton::check_desired(CycleOutcome& out) {
  for (const int c : foreign_list_) desired_.set_updated(c, false);
  for (const int c : owned_list_) {
    if (!desired_.updated(c)) continue;
    for (int i = 0; i < desired_.size(c); ++i) {
      if (std::isfinite(desired_.at(c, i))) continue;
      const ir::Node& n = program_->nodes[static_cast<std::size_t>(node_)];
      set_fault(FaultKind::NonFiniteDesired,
                "node '%s' (type %s) produced a non-finite desired value %g in channel '%s'[%d]",
                n.name.c_str(), n.type.c_str(), desired_.at(c, i),
                iface_->command[static_cast<std::size_t>(c)].name.c_str(), i);
      desired_.set_updated(c, false);
      if (out.result == CycleResult::Continue) out.from = node_;
      out.result = CycleResult::Fault;
      return;
    }
  }
}

}  // namespace mmca::runtime
