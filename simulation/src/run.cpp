// Simulator::run: the hybrid loop around an integrator (integrator.hpp: CVODE, Dormand–Prince or
// auto) in one-step mode. Between events the integrator advances the active node's flows and
// watches the witnesses; at a located root (or a scheduled sensor event, or the horizon) the loop
// decides what happens: a jump, an invariant violation, a monitor's crossing, the end. In the
// sampled cycle (Options::cycle_s > 0) the decisions are taken at the cycle instants instead,
// on the integrator's dense output (run_sampled). One event logic for every integrator.
#include <algorithm>
#include <cmath>
#include <limits>
#include <ranges>
#include <sstream>
#include <stdexcept>

#include "mmca/ir/structure.hpp"
#include "mmca/simulation/simulator.hpp"
#include "sim_state.hpp"

namespace mmca::simulation {

namespace {

class Runner {
 public:
  Runner(detail::SimState& s, Result& r) : s_(s), r_(r), o_(s.options) {}

  void run(std::span<const double> x0);

 private:
  void run_continuous(double horizon);
  void run_sampled(double horizon);
  bool instant(long k, double t_k);
  bool solver_step(double t, double t_stop, double& tret, detail::StepResult& flag);
  void record_row(double t, const double* v);
  double* x() { return s_.integ->x(); }
  const detail::NodeData& nd() const { return s_.nodes[static_cast<std::size_t>(s_.node)]; }

  bool enter(int target, double t);
  bool jump(int event, double t, bool scheduled);
  bool settle(double t);
  int enabled_at_entry();
  bool check_invariant(double t);
  void violation(std::size_t conjunct, double t);
  void record(double t);
  void record_dense(double t0, double t1);
  void watch(double t);
  bool zeno(double t);
  bool on_root(double t);
  void finish(Outcome o, double t, std::string message = {});

  detail::SimState& s_;
  Result& r_;
  const Options& o_;
  double next_trace_ = 0.0;
  std::vector<double> jump_times_;
  std::size_t next_sched_ = 0;
  bool done_ = false;
};

void Runner::finish(Outcome o, double t, std::string message) {
  r_.outcome = o;
  r_.time_s = t;
  r_.message = std::move(message);
  done_ = true;
}

void Runner::record_row(double t, const double* v) {
  if (!o_.trace) return;
  r_.trace.time.push_back(t);
  r_.trace.node.push_back(s_.node);
  r_.trace.x.insert(r_.trace.x.end(), v, v + s_.nvars);
}

void Runner::record(double t) {
  record_row(t, x());
}

// Dense output: the grid points in (t0, t1] interpolated by the integrator; every step when
// trace_dt = 0.
void Runner::record_dense(double t0, double t1) {
  if (!o_.trace) return;
  if (o_.trace_dt_s <= 0.0) {
    record(t1);
    return;
  }
  while (next_trace_ <= t1) {
    if (next_trace_ > t0 && s_.integ->dense(next_trace_, s_.xtmp.data()))
      record_row(next_trace_, s_.xtmp.data());
    next_trace_ += o_.trace_dt_s;
  }
}

// Monitors sampled at every step and event; their crossings are located by root finding.
void Runner::watch(double t) {
  const ir::EvalPoint p = s_.at(x());
  for (std::size_t m = 0; m < s_.monitors.size(); ++m) {
    const double w = s_.monitors[m].eval(p);
    auto& mr = r_.monitors[m];
    if (w < mr.worst_margin) {
      mr.worst_margin = w;
      mr.worst_time_s = t;
    }
    if (w < 0.0 && !mr.first_violation_s) mr.first_violation_s = t;
  }
}

void Runner::violation(std::size_t c, double t) {
  r_.violated = nd().inv_text[c];
  r_.violated_vars = nd().inv_vars[c];
  std::string vars;
  for (int v : r_.violated_vars)
    vars += (vars.empty() ? "" : ", ") + s_.program.variables[static_cast<std::size_t>(v)].name;
  finish(Outcome::InvariantViolation, t,
         "invariant '" + r_.violated + "' of node '" +
             s_.program.nodes[static_cast<std::size_t>(s_.node)].name +
             "' violated at t = " + std::to_string(t) + " s (variables: " + vars + ")");
}

bool Runner::check_invariant(double t) {
  const ir::EvalPoint p = s_.at(x());
  for (std::size_t c = 0; c < nd().inv.size(); ++c) {
    if (nd().inv[c].eval(p) < -o_.event_tol) {
      violation(c, t);
      return false;
    }
  }
  return true;
}

// The first event (declaration order) with a transition whose guard holds on entry and does
// not merely graze (|w| <= event_tol while the flow leaves the guard).
int Runner::enabled_at_entry() {
  const ir::EvalPoint p = s_.at(x());
  const auto& d = nd();
  for (std::size_t e = 0; e < d.guard.size(); ++e) {
    if (d.guard[e].empty() || d.target[e] == detail::kNoTransition) continue;
    const double w = d.guard[e].eval(p);
    if (w < 0.0) continue;
    if (w <= o_.event_tol && s_.rate(e).eval(p) < 0.0) continue;
    return static_cast<int>(e);
  }
  return -1;
}

// More than zeno_jumps jumps within zeno_window_s: the cycle is the nodes since the current
// node was last left.
bool Runner::zeno(double t) {
  jump_times_.push_back(t);
  const auto n = jump_times_.size();
  const auto z = static_cast<std::size_t>(o_.zeno_jumps);
  if (n <= z || t - jump_times_[n - 1 - z] > o_.zeno_window_s) return false;
  const int cur = r_.events.back().to;
  std::vector<int> cycle{cur};
  std::string names;
  // An index, not std::ranges::reverse_view: clang 14 (clang-tidy) cannot check libstdc++ 12's
  // reverse_view (a clang-diagnostic-error), and modernize-loop-convert turns reverse
  // iterators back into one.
  for (std::size_t k = r_.events.size(); k-- > 0;) {
    const auto& jump = r_.events[k];
    if (jump.ignored) continue;
    cycle.push_back(jump.from);
    const auto& ev = s_.program.nodes[static_cast<std::size_t>(jump.from)].events;
    names = s_.program.nodes[static_cast<std::size_t>(jump.from)].name + " -(" +
            ev[static_cast<std::size_t>(jump.event)].name + ")-> " +
            (names.empty() ? s_.program.node_name(cur) : names);
    if (jump.from == cur) break;
  }
  std::reverse(cycle.begin(), cycle.end());
  r_.zeno_cycle = cycle;
  std::ostringstream msg;
  msg << "more than " << o_.zeno_jumps << " jumps within " << o_.zeno_window_s << " s (at t = " << t
      << " s); cycle " << names;
  finish(Outcome::Zeno, t, msg.str());
  return true;
}

// Applies the target's ENTRY resets (language.md 5.6: the range resets on the pre-state, the
// held value clamped into [lo, hi]; then the others on that state), then checks its invariant.
bool Runner::enter(int target, double t) {
  s_.node = target;
  const auto& d = nd();
  const ir::EvalPoint p = s_.at(x());
  for (std::size_t i = 0; i < d.ranges.size(); ++i) {
    const auto v = static_cast<std::size_t>(d.ranges[i].var);
    const double lo = d.ranges[i].lo.eval(p), hi = d.ranges[i].hi.eval(p);
    const auto chosen = ir::range_reset_choice(x()[v], lo, hi);
    if (!chosen) {
      std::ostringstream msg;
      msg << "node '" << s_.program.nodes[static_cast<std::size_t>(target)].name
          << "': the ENTRY range of '" << s_.program.variables[v].name << "' is empty ([" << lo
          << ", " << hi << "]): no behaviour of the model enters it";
      finish(Outcome::Fault, t, msg.str());
      return false;
    }
    s_.reset_values[i] = *chosen;
  }
  for (std::size_t i = 0; i < d.ranges.size(); ++i) x()[d.ranges[i].var] = s_.reset_values[i];
  for (std::size_t i = 0; i < d.resets.size(); ++i) s_.reset_values[i] = d.resets[i].expr.eval(p);
  for (std::size_t i = 0; i < d.resets.size(); ++i) x()[d.resets[i].var] = s_.reset_values[i];
  auto& first = r_.first_entry_s[static_cast<std::size_t>(target)];
  if (std::isnan(first)) first = t;
  record(t);
  watch(t);
  return check_invariant(t);
}

// Takes event `event` of the active node at time t. Returns false when the run stops.
bool Runner::jump(int event, double t, bool scheduled) {
  const int from = s_.node;
  const auto& d = nd();
  EventRecord rec{t, from, -1, event, scheduled, false};
  const int to = d.target[static_cast<std::size_t>(event)];
  if (to == detail::kNoTransition) {
    rec.to = -1;
    rec.ignored = true;
    r_.events.push_back(rec);
    return true;
  }
  if (to == detail::kFaultStop) {  // the runtime's safe stop, in the runtime's words
    rec.to = -1;
    rec.fault = true;
    r_.events.push_back(rec);
    finish(Outcome::Fault, t, ir::fault_stop_message(s_.program, {from, event}));
    return false;
  }
  rec.to = to;
  r_.events.push_back(rec);
  ++r_.stats.jumps;
  if (to == ir::kEndNode) {
    s_.node = from;
    r_.t_end = t;
    finish(Outcome::End, t);
    return false;
  }
  if (zeno(t)) return false;
  return enter(to, t);
}

// Zero-time jumps on entry until no guard is enabled.
bool Runner::settle(double t) {
  while (!done_) {
    const int e = enabled_at_entry();
    if (e < 0) return true;
    if (!jump(e, t, false)) return false;
  }
  return false;
}

void Runner::run(std::span<const double> x0) {
  const auto& p = s_.program;
  if (x0.size() != p.variables.size())
    throw std::invalid_argument("initial state has " + std::to_string(x0.size()) +
                                " values, the program " + std::to_string(p.variables.size()) +
                                " variables");
  const double horizon = o_.horizon_s                      ? *o_.horizon_s
                         : p.verify && p.verify->horizon_s ? *p.verify->horizon_s
                                                           : 10.0;
  r_.monitors.assign(s_.monitors.size(), {std::numeric_limits<double>::infinity(), 0.0, {}});
  r_.first_entry_s.assign(p.nodes.size(), std::numeric_limits<double>::quiet_NaN());
  r_.trace.nvars = s_.nvars;
  s_.integ->begin_run();  // the counters start from zero for this run
  std::fill(x(), x() + std::max(1, s_.nvars), 0.0);
  std::copy(x0.begin(), x0.end(), x());
  s_.node = p.initial_node;
  if (o_.cycle_s > 0.0)
    run_sampled(horizon);
  else
    run_continuous(horizon);
  r_.stats = [&] {
    Stats st = s_.integ->stats();
    st.jumps = r_.stats.jumps;
    return st;
  }();
  if (const double ts = s_.integ->stiff_switch_s(); !std::isnan(ts)) r_.stiff_switch_s = ts;
  r_.node = r_.outcome == Outcome::End ? ir::kEndNode : s_.node;
  r_.x.assign(x(), x() + s_.nvars);
  if (r_.outcome != Outcome::End) record(r_.time_s);
}

// Continuous time: events located by root finding, zero-time jumps on entry.
void Runner::run_continuous(double horizon) {
  const auto& sched = o_.schedule;
  double t = 0.0;

  if (enter(s_.program.initial_node, t)) settle(t);
  while (!done_) {
    // Scheduled sensor events due now, in order; each sees the node active at that moment.
    while (!done_ && next_sched_ < sched.size() && sched[next_sched_].time_s <= t) {
      const auto& evs = s_.program.nodes[static_cast<std::size_t>(s_.node)].events;
      const auto it = std::find_if(evs.begin(), evs.end(), [&](const ir::Event& e) {
        return e.name == sched[next_sched_].event;
      });
      ++next_sched_;
      if (it == evs.end()) {
        r_.events.push_back({t, s_.node, -1, -1, true, true});
        continue;
      }
      if (jump(static_cast<int>(it - evs.begin()), t, true)) settle(t);
    }
    if (done_) break;
    if (t >= horizon) {
      finish(Outcome::Horizon, t);
      break;
    }
    s_.integ->restart(t);
    const double t_stop =
        next_sched_ < sched.size() ? std::min(horizon, sched[next_sched_].time_s) : horizon;
    bool restart = false;
    while (!done_ && !restart) {
      double tret = t;
      detail::StepResult flag{};
      if (!solver_step(t, t_stop, tret, flag)) break;
      record_dense(t, tret);
      t = tret;
      watch(t);
      if (flag == detail::StepResult::Root) {
        restart = on_root(t);
      } else if (!check_invariant(t)) {
        // Left without a located crossing: CVODE keeps a root function that is exactly 0 at a
        // restart inactive, so a node entered on its invariant's boundary is caught here, at
        // the end of the step.
        break;
      } else if (flag == detail::StepResult::StopTime) {
        restart = true;
      }
    }
  }
}

// One integrator step towards t_stop. False (the run finished with Error) when the step budget
// is spent or the integrator failed.
bool Runner::solver_step(double t, double t_stop, double& tret, detail::StepResult& flag) {
  if (s_.integ->stats().steps >= o_.max_steps) {
    finish(Outcome::Error, t, "more than " + std::to_string(o_.max_steps) + " solver steps");
    return false;
  }
  flag = s_.integ->step(t_stop, tret);
  if (flag != detail::StepResult::Failed) return true;
  finish(Outcome::Error, t,
         std::string("the integrator (") + method_name(o_.method) +
             ") failed at t = " + std::to_string(tret) + " s in node '" +
             s_.program.nodes[static_cast<std::size_t>(s_.node)].name + "': " + s_.integ->error());
  return false;
}

// The sampled cycle (language.md 5.6): the decisions of cycle k at t_k = k·T on the state there
// (s_.xinst, the integrator's dense output). Returns true when the node was left (a jump: the
// integrator restarts at t_k) or the run finished.
bool Runner::instant(long k, double t_k) {
  double* xi = s_.xinst.data();
  const ir::EvalPoint p = s_.at(xi);
  const auto& d = nd();
  const auto& events = s_.program.nodes[static_cast<std::size_t>(s_.node)].events;
  int event = -1;
  bool injected = false;
  // One injection per cycle, consumed by the first instant after its time (the runtime compares
  // nanoseconds); an event this node does not declare is logged and the guards decide.
  const auto& sched = o_.schedule;
  const auto period_ns = std::llround(o_.cycle_s * 1e9);
  if (next_sched_ < sched.size() && std::llround(sched[next_sched_].time_s * 1e9) < k * period_ns) {
    const auto& name = sched[next_sched_++].event;
    const auto it = std::find_if(events.begin(), events.end(),
                                 [&](const ir::Event& e) { return e.name == name; });
    if (it == events.end()) {
      r_.events.push_back({t_k, s_.node, -1, -1, true, true});
    } else {
      event = static_cast<int>(it - events.begin());
      injected = true;
    }
  }
  for (std::size_t e = 0; event < 0 && e < d.guard.size(); ++e)
    if (!d.guard[e].empty() && d.guard[e].eval(p) >= 0.0) event = static_cast<int>(e);
  const bool leaves =
      event >= 0 && d.target[static_cast<std::size_t>(event)] != detail::kNoTransition;
  if (leaves) {
    record_row(t_k, xi);  // the pre-jump state
    std::copy(xi, xi + s_.nvars, x());
    watch(t_k);
    jump(event, t_k, injected);  // enter() checks the target's invariant
    return true;
  }
  if (event >= 0) jump(event, t_k, injected);  // logged and ignored: the node stays
  for (std::size_t c = 0; c < d.inv.size(); ++c) {
    if (d.inv[c].eval(p) < -o_.event_tol) {
      std::copy(xi, xi + s_.nvars, x());
      violation(c, t_k);
      return true;
    }
  }
  return false;
}

// The sampled cycle: the integrator runs freely inside a node; after every step the cycle
// instants it passed are decided in order on its dense output; a jump restarts it at its instant.
void Runner::run_sampled(double horizon) {
  const double T = o_.cycle_s;
  double t = 0.0;
  long k = 1;  // the next instant; none on the cycle of entry (k = 0)
  if (!enter(s_.program.initial_node, t)) return;
  s_.integ->restart(t);
  while (!done_) {
    if (t >= horizon) {
      finish(Outcome::Horizon, t);
      break;
    }
    double tret = t;
    detail::StepResult flag{};
    if (!solver_step(t, horizon, tret, flag)) break;
    bool restarted = false;
    // Instants in (t, tret]; k·T within a rounding of tret counts as reached.
    while (!done_ && !restarted && static_cast<double>(k) * T <= tret + 1e-9 * T) {
      const double t_k = std::min(static_cast<double>(k) * T, tret);
      if (!s_.integ->dense(t_k, s_.xinst.data())) std::copy(x(), x() + s_.nvars, s_.xinst.data());
      if (o_.trace_dt_s > 0.0) record_dense(t, t_k);
      restarted = instant(k++, t_k);
      if (!restarted) continue;
      t = t_k;
      if (!done_) s_.integ->restart(t);
    }
    if (done_ || restarted) continue;
    record_dense(t, tret);
    t = tret;
    watch(t);
    if (flag == detail::StepResult::Root) {
      const int* found = s_.integ->roots_found();
      const auto base =
          static_cast<std::size_t>(s_.ev_roots) + static_cast<std::size_t>(s_.inv_roots);
      for (std::size_t m = 0; m < s_.monitors.size(); ++m)
        if (found[base + m] != 0 && !r_.monitors[m].first_violation_s)
          r_.monitors[m].first_violation_s = t;
    }
  }
}

// A located root: an event whose guard rose (or holds), else a left invariant conjunct, else
// only a monitor crossed. Returns true when the integrator must restart (a jump happened).
bool Runner::on_root(double t) {
  const int* found = s_.integ->roots_found();
  const auto& d = nd();
  const ir::EvalPoint p = s_.at(x());
  const int base = s_.ev_roots + s_.inv_roots;
  for (std::size_t m = 0; m < s_.monitors.size(); ++m) {
    auto& mr = r_.monitors[m];
    if (found[static_cast<std::size_t>(base) + m] != 0 && !mr.first_violation_s)
      mr.first_violation_s = t;
  }
  // Events: the first in declaration order that crossed or holds now.
  for (std::size_t e = 0; e < d.guard.size(); ++e) {
    if (d.guard[e].empty()) continue;
    if (found[e] == 0 && d.guard[e].eval(p) < 0.0) continue;
    if (d.target[e] == detail::kNoTransition && found[e] == 0) continue;
    if (o_.trace_dt_s > 0.0) record(t);  // the pre-jump state (with dt = 0 the step has it)
    if (jump(static_cast<int>(e), t, false)) settle(t);
    return true;
  }
  for (std::size_t c = 0; c < d.inv.size(); ++c) {
    if (found[static_cast<std::size_t>(s_.ev_roots) + c] != 0 || d.inv[c].eval(p) < -o_.event_tol) {
      violation(c, t);
      return true;
    }
  }
  return false;
}

}  // namespace

Result Simulator::run(std::span<const double> x0) {
  Result r;
  Runner(*impl_, r).run(x0);
  return r;
}

}  // namespace mmca::simulation
