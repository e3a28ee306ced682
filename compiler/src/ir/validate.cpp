// The IR's validity rules (validate.hpp).
#include "mmca/ir/validate.hpp"

#include <cmath>
#include <set>

#include "mmca/ir/limits.hpp"

namespace mmca::ir {

namespace {

class Validator {
 public:
  explicit Validator(const Program& p) : p_(p) {}

  std::vector<ValidationProblem> run() {
    interface();
    for (std::size_t t = 0; t < p_.types.size(); ++t) type(p_.types[t], at("/types", t));
    for (std::size_t v = 0; v < p_.variables.size(); ++v)
      if (p_.variables[v].range) range(*p_.variables[v].range, at("/variables", v) + "/range");
    for (std::size_t n = 0; n < p_.nodes.size(); ++n) node(p_.nodes[n], at("/nodes", n));
    if (p_.verify) verify(*p_.verify);
    return std::move(problems_);
  }

 private:
  static std::string at(const std::string& ptr, std::size_t i) {
    return ptr + "/" + std::to_string(i);
  }
  void problem(std::string ptr, std::string message) {
    problems_.push_back({std::move(ptr), std::move(message)});
  }
  void range(const Range& r, const std::string& ptr) {
    if (!(r.lo <= r.hi)) problem(ptr, "inverted range: lo exceeds hi");
  }

  void interface() {
    std::set<std::string> names;
    for (std::size_t c = 0; c < p_.interface.channels.size(); ++c) {
      const Channel& ch = p_.interface.channels[c];
      const std::string ptr = at("/interface/channels", c);
      if (!names.insert(ch.name).second) problem(ptr + "/name", "channel '" + ch.name + "' twice");
      if (ch.size < 1 || ch.size > 1024) problem(ptr + "/size", "a channel has 1 to 1024 elements");
      if (static_cast<int>(ch.units.size()) != ch.size)
        problem(ptr + "/units", "one unit per element expected");
      if (!(ch.rate_hz >= kMinRateHz && ch.rate_hz <= kMaxRateHz))
        problem(ptr + "/rate_hz", "rate outside [0.001, 100000] Hz (the representable periods)");
    }
  }

  void type(const PrimitiveType& t, const std::string& ptr) {
    std::set<std::string> names;
    for (std::size_t k = 0; k < t.params.size(); ++k) {
      if (!names.insert(t.params[k].name).second)
        problem(at(ptr + "/params", k) + "/name", "parameter '" + t.params[k].name + "' twice");
      if (t.params[k].range) range(*t.params[k].range, at(ptr + "/params", k) + "/range");
    }
    std::set<std::string> events(t.events.begin(), t.events.end());
    if (events.size() != t.events.size()) problem(ptr + "/events", "an event declared twice");
    // fault_events: a subset of events, in their declaration order, each once
    std::size_t next = 0;
    for (std::size_t k = 0; k < t.fault_events.size(); ++k) {
      while (next < t.events.size() && t.events[next] != t.fault_events[k]) ++next;
      if (next == t.events.size()) {
        problem(at(ptr + "/fault_events", k),
                "'" + t.fault_events[k] +
                    "' is not one of the type's events (or is out of their order or twice)");
        break;
      }
      ++next;
    }
  }

  // An expression: its depth, in_node only where allowed, and whether it is a condition.
  void expr(const Expr& e, const std::string& ptr, bool want_condition, bool in_node_allowed) {
    if (want_condition != e.boolean)
      problem(ptr, want_condition ? "a condition expected, found a number"
                                  : "a number expected, found a condition");
    walk(e, ptr, in_node_allowed, 1);
  }
  // `depth` is the level of `e` (the root is level 1, as expr_depth counts): the recursion is
  // over depth only, an n-ary node's arguments are a loop.
  void walk(const Expr& e, const std::string& ptr, bool in_node_allowed, int depth) {
    if (depth > kMaxExprDepth) {
      problem(ptr, "expression nested deeper than " + std::to_string(kMaxExprDepth) + " levels");
      return;
    }
    if (!arity_fits(e.op, e.args.size()))
      problem(ptr + "/args", std::string("operator '") + op_name(e.op) + "' takes " +
                                 (op_is_nary(e.op) ? "at least " : "") +
                                 std::to_string(op_arity(e.op)) + " arguments, found " +
                                 std::to_string(e.args.size()));
    const bool logic = e.op == Op::And || e.op == Op::Or || e.op == Op::Not;
    for (std::size_t i = 0; logic && i < e.args.size(); ++i)
      if (!e.args[i].boolean)
        problem(at(ptr + "/args", i), std::string("an argument of '") + op_name(e.op) +
                                          "' must be a condition, found a number");
    if (e.op == Op::InNode && !in_node_allowed)
      problem(ptr, "in_node belongs to VERIFY properties, not to a node's model");
    for (std::size_t i = 0; i < e.args.size(); ++i)
      walk(e.args[i], at(ptr + "/args", i), in_node_allowed, depth + 1);
  }

  void node(const Node& n, const std::string& ptr) {
    if (n.type_index >= 0 && static_cast<std::size_t>(n.type_index) < p_.types.size()) {
      const auto& events = p_.types[static_cast<std::size_t>(n.type_index)].events;
      bool same = events.size() == n.events.size();
      for (std::size_t e = 0; same && e < events.size(); ++e) same = events[e] == n.events[e].name;
      if (!same) problem(ptr + "/events", "the node's events are not its type's events");
      const auto& type = p_.types[static_cast<std::size_t>(n.type_index)];
      for (std::size_t e = 0; same && e < events.size(); ++e)
        if (n.events[e].fault != type.is_fault_event(static_cast<int>(e)))
          problem(at(ptr + "/events", e) + "/fault",
                  "the event's fault flag differs from its type's fault_events");
    }
    for (std::size_t k = 0; k < n.inputs.size(); ++k)
      range(n.inputs[k].range, at(ptr + "/inputs", k) + "/range");
    std::set<int> vars;
    for (std::size_t k = 0; k < n.flows.size(); ++k) {
      if (!vars.insert(n.flows[k].var).second)
        problem(at(ptr + "/flows", k), "a second flow for one variable");
      expr(n.flows[k].rhs, at(ptr + "/flows", k) + "/rhs", false, false);
    }
    vars.clear();  // the JSON's entry list: the range resets, then the assignments
    for (std::size_t k = 0; k < n.entry_ranges.size(); ++k) {
      const RangeReset& r = n.entry_ranges[k];
      if (!vars.insert(r.var).second)
        problem(at(ptr + "/entry", k), "a second entry reset for one variable");
      expr(r.lo, at(ptr + "/entry", k) + "/lo", false, false);
      expr(r.hi, at(ptr + "/entry", k) + "/hi", false, false);
    }
    for (std::size_t k = 0; k < n.entry.size(); ++k) {
      const std::size_t j = n.entry_ranges.size() + k;
      if (!vars.insert(n.entry[k].var).second)
        problem(at(ptr + "/entry", j), "a second entry reset for one variable");
      expr(n.entry[k].value, at(ptr + "/entry", j) + "/value", false, false);
    }
    if (n.invariant) expr(*n.invariant, ptr + "/invariant", true, false);
    for (std::size_t k = 0; k < n.events.size(); ++k)
      if (n.events[k].guard)
        expr(*n.events[k].guard, at(ptr + "/events", k) + "/guard", true, false);
    std::set<int> mapped;
    for (std::size_t k = 0; k < n.transitions.size(); ++k)
      if (!mapped.insert(n.transitions[k].event).second)
        problem(at(ptr + "/transitions", k), "a second transition for one event");
  }

  void verify(const Verify& v) {
    std::set<int> vars;
    for (std::size_t k = 0; k < v.init.size(); ++k) {
      if (!vars.insert(v.init[k].var).second)
        problem(at("/verify/init", k), "a second INIT for one variable");
      range(v.init[k].range, at("/verify/init", k) + "/range");
    }
    if (v.horizon_s && !(*v.horizon_s > 0.0))
      problem("/verify/horizon_s", "the horizon must be positive");
    for (std::size_t k = 0; k < v.safe.size(); ++k)
      expr(v.safe[k].predicate, at("/verify/safe", k) + "/predicate", true, true);
    for (std::size_t k = 0; k < v.reach.size(); ++k)
      if (!(v.reach[k].within_s > 0.0))
        problem(at("/verify/reach", k) + "/within_s", "the time bound must be positive");
    for (std::size_t k = 0; k < v.sweeps.size(); ++k) {
      const SweepAxis& s = v.sweeps[k];
      const std::string ptr = at("/verify/sweeps", k);
      if ((s.var >= 0) == (s.node >= 0))
        problem(ptr, "a sweep axis is either a variable or a node's parameter");
      if (s.steps < 2 || s.steps > kMaxSweepSteps)
        problem(ptr + "/steps",
                "a sweep axis takes 2 to " + std::to_string(kMaxSweepSteps) + " steps");
      range(s.range, ptr + "/range");
    }
  }

  const Program& p_;
  std::vector<ValidationProblem> problems_;
};

}  // namespace

std::vector<ValidationProblem> validate(const Program& program) {
  return Validator(program).run();
}

}  // namespace mmca::ir
