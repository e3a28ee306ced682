// Reconfiguration: swap_program, swap_node and inject_event prepare on the caller's thread;
// apply_mailboxes takes what they queued at the next cycle boundary on the control thread.
#include "mmca/runtime/engine.hpp"

#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine_slot.hpp"

namespace mmca::runtime {

// ---- reconfiguration ----------------------------------------------------------------------

void Engine::reclaim(Slot& s) {
  std::unique_ptr<Automaton> a;
  while (s.retired.try_pop(a)) a.reset();
  Slot::NodeSwap p;
  while (s.prim_retired.try_pop(p)) p = {};
}

void Engine::swap_program(int a, std::shared_ptr<const ir::Program> program,
                          std::shared_ptr<const VerifiedBounds> bounds) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& s = *slots_.at(static_cast<std::size_t>(a));
  reclaim(s);
  AutomatonOptions options = s.options;
  options.verified_bounds = std::move(bounds);
  auto automaton = std::make_unique<Automaton>(program, options, *s.registry, iface_.info());
  attach_monitor(*automaton);
  for (std::size_t b = 0; b < slots_.size(); ++b) {
    if (static_cast<int>(b) == a) continue;
    for (int c = 0; c < write_.channel_count(); ++c) {
      if (automaton->owns(c) && slots_[b]->latest->owns(c)) {
        throw BindError("swap_program: the new program of automaton '" + s.options.name +
                        "' drives channel '" +
                        iface_.info().command[static_cast<std::size_t>(c)].name +
                        "', which another automaton drives");
      }
    }
  }
  if (automaton->period_ns() != s.period_ns) {
    throw BindError("swap_program: the new program runs at " +
                    std::to_string(automaton->rate_hz()) +
                    " Hz; a swap keeps the automaton's rate");
  }
  const int generation = s.latest_generation + 1;
  const Automaton* raw = automaton.get();
  if (!s.swap_in.try_push(Slot::ProgramSwap{std::move(automaton), generation})) {
    throw std::runtime_error("swap_program: earlier swaps are still pending");
  }
  s.latest = raw;
  s.latest_generation = generation;
  s.programs.push_back(std::move(program));
}

void Engine::swap_node(int a, const ir::Node& replacement) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& s = *slots_.at(static_cast<std::size_t>(a));
  reclaim(s);
  const ir::Program& base = s.latest->program();
  auto index = base.find_node(replacement.name);
  if (!index || *index < 0) {
    throw BindError("swap_node: automaton '" + s.options.name + "' has no node '" +
                    replacement.name + "'");
  }
  const ir::Node& old = base.nodes[static_cast<std::size_t>(*index)];
  if (old.type != replacement.type || old.type_index != replacement.type_index) {
    throw BindError("swap_node: node '" + old.name + "' is of type '" + old.type +
                    "'; a node swap keeps the type (got '" + replacement.type + "')");
  }
  if (old.transitions.size() != replacement.transitions.size()) {
    throw BindError("swap_node: node '" + old.name + "': a node swap keeps the transitions");
  }
  for (std::size_t t = 0; t < old.transitions.size(); ++t) {
    if (old.transitions[t].event != replacement.transitions[t].event ||
        old.transitions[t].target != replacement.transitions[t].target) {
      throw BindError("swap_node: node '" + old.name + "': a node swap keeps the transitions");
    }
  }
  ir::Program modified = base;
  modified.nodes[static_cast<std::size_t>(*index)] = replacement;
  // The primitive and the entry-range checks both from the replacement: a swap that changes a
  // parameter in a range bound (folded into it) is checked against the new bound.
  Slot::NodeSwap request{s.latest->bind_node(modified, *index),
                         s.latest->entry_checks(modified, *index), *index, s.latest_generation};
  if (!s.node_in.try_push(std::move(request))) {
    throw std::runtime_error("swap_node: earlier node swaps are still pending");
  }
}

bool Engine::inject_event(int a, const std::string& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  Slot& s = *slots_.at(static_cast<std::size_t>(a));
  Slot::Injection inj;
  if (event.size() >= inj.name.size()) return false;
  std::memcpy(inj.name.data(), event.c_str(), event.size() + 1);
  return s.events_in.try_push(inj);
}

void Engine::apply_mailboxes(std::size_t index, std::int64_t t_ns) {
  Slot& s = *slots_[index];
  Slot::ProgramSwap ps = std::move(s.deferred);
  s.deferred = {};
  while (ps.automaton != nullptr || s.swap_in.try_pop(ps)) {
    ps.automaton->adopt_desired(s.current->desired());
    if (!s.retired.try_push(std::move(s.current))) {  // not reclaimed yet: retry next cycle
      s.deferred = std::move(ps);
      break;
    }
    s.current = std::move(ps.automaton);
    s.generation = ps.generation;
    s.ended = false;
    s.last_event = -1;
    s.last_event_node = -1;
    if (sink_) {
      TraceRecord r;
      r.kind = TraceKind::Swap;
      r.automaton = static_cast<std::uint8_t>(index);
      r.generation = s.generation;
      r.t_ns = t_ns;
      push_trace(r);
    }
    ps = {};
  }
  Slot::NodeSwap ns;
  while (s.node_in.try_pop(ns)) {
    if (ns.generation == s.generation)
      s.current->exchange_primitive(ns.node, ns.primitive, ns.checks);
    // The replaced (or stale) primitive and checks are freed off the control thread; when that
    // queue is full they are freed here, as a last resort, when `ns` is next reassigned.
    (void)s.prim_retired.try_push(std::move(ns));
  }
}

}  // namespace mmca::runtime
