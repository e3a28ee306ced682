// analyze(): settings, the initial set, the explorations and the verdicts (reach.hpp).
#include "mmca/analysis/reach/reach.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>

#include "explore.hpp"
#include "mmca/analysis/finding.hpp"
#include "mmca/analysis/predicate.hpp"
#include "mmca/ir/cycle.hpp"

namespace mmca::analysis::reach {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::Safe:
      return "safe";
    case Verdict::Unsafe:
      return "unsafe";
    case Verdict::Reached:
      return "reached";
    case Verdict::Unreached:
      return "unreached";
    case Verdict::Unknown:
      return "unknown";
  }
  return "?";
}

namespace {

using detail::Explorer;
using detail::Frame;
using detail::NodeDyn;

// VERIFY INIT, else the declared range, else 0 (where the runtime starts a variable); then t = 0
// and the constant 1.
Box initial_box(const ir::Program& p) {
  const int n = static_cast<int>(p.variables.size());
  Box b(Eigen::VectorXd::Zero(n + 2), Eigen::VectorXd::Zero(n + 2));
  b.lo()[n + 1] = b.hi()[n + 1] = 1.0;
  for (int i = 0; i < n; ++i) {
    const auto& r = p.variables[static_cast<std::size_t>(i)].range;
    if (r) {
      b.lo()[i] = r->lo;
      b.hi()[i] = r->hi;
    }
  }
  if (p.verify)
    for (const ir::InitRange& init : p.verify->init) {
      b.lo()[init.var] = init.range.lo;
      b.hi()[init.var] = init.range.hi;
    }
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(b.lo()[i]) || !std::isfinite(b.hi()[i]))
      throw std::invalid_argument("the initial value of " +
                                  p.variables[static_cast<std::size_t>(i)].name +
                                  " is unbounded: give it a VERIFY INIT range");
  return b;
}

std::vector<detail::SafeCheck> safe_checks(const ir::Program& p, const std::vector<NodeDyn>& dyn) {
  std::vector<detail::SafeCheck> out;
  if (!p.verify) return out;
  const int n = static_cast<int>(p.variables.size());
  for (const ir::SafeProperty& s : p.verify->safe) {
    detail::SafeCheck sc;
    for (std::size_t k = 0; k < p.nodes.size(); ++k) {
      detail::SafeCheck::PerNode pn;
      pn.predicate = bind_node(s.predicate, static_cast<int>(k));
      const int m = dyn[k].m;
      pn.bad = detail::cells_of(to_dnf(pn.predicate, Space{n, m}, true), n, m);
      sc.per_node.push_back(std::move(pn));
    }
    out.push_back(std::move(sc));
  }
  return out;
}

struct Context {
  const ir::Program& p;
  const ReachSettings& s;
  std::vector<NodeDyn>& dyn;
  Frame frame;
};

Zonotope start_set(const Context& c, const Box& init, bool* range_may_be_empty = nullptr) {
  const NodeDyn& d = c.dyn[static_cast<std::size_t>(c.p.initial_node)];
  return detail::apply_reset(c.p, d, c.p.initial_node, init, range_may_be_empty);
}

// Random and corner points of the initial box (program variables only).
std::vector<std::vector<double>> sample_points(const Box& init, int n, int count, unsigned seed) {
  std::vector<std::vector<double>> pts;
  std::vector<int> free;
  for (int i = 0; i < n; ++i)
    if (init.hi()[i] > init.lo()[i]) free.push_back(i);
  std::vector<double> mid(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    mid[static_cast<std::size_t>(i)] = 0.5 * (init.lo()[i] + init.hi()[i]);
  pts.push_back(mid);
  if (free.size() <= 6)
    for (int mask = 0; mask < (1 << free.size()); ++mask) {
      std::vector<double> x = mid;
      for (std::size_t k = 0; k < free.size(); ++k)
        x[static_cast<std::size_t>(free[k])] =
            (mask >> k) & 1 ? init.hi()[free[k]] : init.lo()[free[k]];
      pts.push_back(x);
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  while (static_cast<int>(pts.size()) < count) {
    std::vector<double> x = mid;
    for (int i : free)
      x[static_cast<std::size_t>(i)] = init.lo()[i] + u01(rng) * (init.hi()[i] - init.lo()[i]);
    pts.push_back(x);
  }
  return pts;
}

std::vector<double> input_choice(const ir::Program& p, std::mt19937& rng, int variant) {
  std::size_t slots = 0;
  for (const ir::Node& node : p.nodes) slots += node.inputs.size();
  std::vector<double> c(slots, 0.5);
  std::uniform_int_distribution<int> bit(0, 1);
  if (variant > 0)
    for (double& v : c) v = bit(rng);
  return c;
}

Counterexample to_counterexample(const ir::Program& p, const detail::SimTrace& tr,
                                 const std::vector<double>& x0) {
  Counterexample c;
  c.time = tr.t.back();
  c.node = tr.ended ? "End" : p.node_name(tr.node.back());
  c.initial = x0;
  c.state = tr.x.back();
  c.jumps = tr.jumps;
  c.fault = tr.fault;
  const std::size_t stride = std::max<std::size_t>(1, tr.t.size() / 400);
  for (std::size_t k = 0; k < tr.t.size(); k += stride) c.samples.emplace_back(tr.t[k], tr.x[k]);
  c.samples.emplace_back(tr.t.back(), tr.x.back());
  return c;
}

detail::SimOptions sim_options(const Context& c, double horizon) {
  detail::SimOptions o;
  o.period = c.frame.period;  // > 0: can_search_counterexamples
  o.horizon = horizon;
  return o;
}

// Counterexamples are runs of the sampled cycle (simulate.cpp). In the continuous-time
// idealization (rate 0) such a run is not a run of the semantics asked for (it sees guards only
// at its instants), so no counterexample is claimed there.
bool can_search_counterexamples(const Context& c) {
  return c.frame.period > 0;
}
const char* const kNoContinuousSearch =
    " (in continuous time no simulated run is a counterexample: they sample the guards)";

std::optional<Counterexample> find_unsafe(const Context& c, const Box& init, int index) {
  if (!can_search_counterexamples(c)) return std::nullopt;
  const ir::CompiledExpr pred(c.p.verify->safe[static_cast<std::size_t>(index)].predicate);
  const int n = static_cast<int>(c.p.variables.size());
  std::mt19937 rng(c.s.seed);
  const auto pts = sample_points(init, n, c.s.simulations, c.s.seed);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    detail::SimOptions o = sim_options(c, c.frame.horizon);
    o.input_choice = input_choice(c.p, rng, static_cast<int>(k % 3));
    o.inject_sensor = k % 2 == 1;
    const auto tr =
        detail::simulate(c.p, pts[k], o, [&](double, int node, const std::vector<double>& x) {
          return !pred.holds(ir::EvalPoint{x, {}, node});
        });
    // checked by evaluation: the predicate is false at the last sample of the run
    if (!tr.ended && !pred.holds(ir::EvalPoint{tr.x.back(), {}, tr.node.back()}))
      return to_counterexample(c.p, tr, pts[k]);
  }
  return std::nullopt;
}

std::optional<Counterexample> find_unreached(const Context& c, const Box& init, int target,
                                             double within) {
  if (!can_search_counterexamples(c)) return std::nullopt;
  const int n = static_cast<int>(c.p.variables.size());
  std::mt19937 rng(c.s.seed);
  const auto pts = sample_points(init, n, c.s.simulations, c.s.seed);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    detail::SimOptions o = sim_options(c, within);
    o.input_choice = input_choice(c.p, rng, static_cast<int>(k % 3));
    o.inject_sensor = k % 2 == 1;
    bool entered = false;
    const auto tr =
        detail::simulate(c.p, pts[k], o, [&](double t, int node, const std::vector<double>&) {
          entered = entered || (node == target && t <= within);
          return entered;
        });
    if (target == ir::kEndNode) entered = tr.ended && tr.end_time <= within;
    if (!entered) return to_counterexample(c.p, tr, pts[k]);
  }
  return std::nullopt;
}

// SAFE proofs on a bisection of the initial box: true when every leaf proves property `index`.
bool prove_by_splitting(const Context& c, const Box& init, int index, int& budget) {
  if (budget <= 0) return false;
  --budget;
  ReachResult scratch;
  scratch.nodes.resize(c.p.nodes.size(), NodeBounds{Box::empty(c.dyn[0].dim), 0, 0});
  scratch.bounds = Box::empty(c.dyn[0].dim);
  Explorer ex(c.p, c.s, c.dyn, c.frame, scratch);
  auto checks = safe_checks(c.p, c.dyn);
  ex.safe().push_back(std::move(checks[static_cast<std::size_t>(index)]));
  ex.run(start_set(c, init));
  if (scratch.complete && !ex.safe()[0].possibly_violated) return true;
  // not proved on this part (met the bad set, or the remainder did not close): bisect
  // bisect the widest initial dimension (relative to the box's own widths)
  const int n = static_cast<int>(c.p.variables.size());
  int best = -1;
  double w = 0;
  for (int i = 0; i < n; ++i)
    if (init.hi()[i] - init.lo()[i] > w) {
      w = init.hi()[i] - init.lo()[i];
      best = i;
    }
  if (best < 0) return false;
  Box lo = init, hi = init;
  const double mid = 0.5 * (init.lo()[best] + init.hi()[best]);
  lo.hi()[best] = mid;
  hi.lo()[best] = mid;
  return prove_by_splitting(c, lo, index, budget) && prove_by_splitting(c, hi, index, budget);
}

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string seconds_text(double s) {
  return format_number(s) + " s";
}

void decide_safe(const Context& c, const Box& init, Explorer& ex, ReachResult& r) {
  const ir::Verify& v = *c.p.verify;
  for (std::size_t i = 0; i < v.safe.size(); ++i) {
    PropertyResult pr;
    pr.kind = "SAFE";
    pr.index = static_cast<int>(i);
    pr.label = v.safe[i].label;
    const detail::SafeCheck& sc = ex.safe()[i];
    const std::string scope = " up to the horizon " + seconds_text(c.frame.horizon);
    if (!sc.possibly_violated && r.complete) {
      pr.verdict = Verdict::Safe;
      pr.reason = "the reach set lies inside it" + scope + " (" + std::to_string(r.total_segments) +
                  " flowpipe segments)";
    } else if (auto cex = find_unsafe(c, init, static_cast<int>(i))) {
      pr.verdict = Verdict::Unsafe;
      pr.reason = "a simulated run from a point of the initial set violates it at t = " +
                  seconds_text(cex->time) + " in " + cex->node + " (checked by evaluation)";
      pr.counterexample = std::move(cex);
    } else {
      int budget = c.s.max_splits;
      // (also when the whole box was cut short: a part's flowpipe grows less)
      if (c.s.max_splits > 0 && prove_by_splitting(c, init, static_cast<int>(i), budget)) {
        pr.verdict = Verdict::Safe;
        pr.reason = "the reach sets of " + std::to_string(c.s.max_splits - budget) +
                    " parts of the initial set lie inside it" + scope;
      } else {
        pr.reason = !r.complete
                        ? "the analysis was cut short: " + r.notes.front()
                        : "the over-approximation meets the violating set (first in " +
                              c.p.node_name(sc.node) + " near t = " + seconds_text(sc.time) +
                              ") and no simulated run violates it" +
                              (can_search_counterexamples(c) ? "" : kNoContinuousSearch);
      }
    }
    r.properties.push_back(std::move(pr));
  }
}

void decide_reach(Context& c, const Box& init, ReachResult& r) {
  const ir::Verify& v = *c.p.verify;
  for (std::size_t i = 0; i < v.reach.size(); ++i) {
    const ir::ReachProperty& rp = v.reach[i];
    PropertyResult pr;
    pr.kind = "REACH";
    pr.index = static_cast<int>(i);
    pr.label = "REACH " + c.p.node_name(rp.node) + " WITHIN " + seconds_text(rp.within_s);
    if (rp.node == c.p.initial_node) {
      pr.verdict = Verdict::Reached;
      pr.time = 0;
      pr.reason = "it is the initial node";
      r.properties.push_back(std::move(pr));
      continue;
    }
    ReachResult scratch;
    scratch.nodes.resize(c.p.nodes.size(), NodeBounds{Box::empty(c.dyn[0].dim), 0, 0});
    scratch.bounds = Box::empty(c.dyn[0].dim);
    Frame f = c.frame;
    f.horizon = rp.within_s;
    f.sink = rp.node;
    f.widen = false;  // the hull forgets how often a loop ran: unroll each entry (time bounds)
    Explorer ex(c.p, c.s, c.dyn, f, scratch);
    ex.run(start_set(c, init));
    const bool proved = scratch.complete && ex.all_must() && !ex.fixpoint() && !ex.horizon_cut() &&
                        !(rp.node != ir::kEndNode && ex.end_entered()) && ex.faults().empty() &&
                        ex.latest() <= rp.within_s;
    if (proved) {
      pr.verdict = Verdict::Reached;
      pr.time = ex.latest();
      // an upper bound: rounded up to 0.1 ms
      pr.reason = "every flowpipe outside " + c.p.node_name(rp.node) +
                  " ends in a must-jump by t = " + seconds_text(std::ceil(ex.latest() * 1e4) / 1e4);
    } else if (auto cex = find_unreached(c, init, rp.node, rp.within_s)) {
      pr.verdict = Verdict::Unreached;
      pr.reason =
          "a simulated run from a point of the initial set " +
          std::string(cex->jumps.empty() ? ""
                                         : "(" + std::to_string(cex->jumps.size()) + " jumps) ") +
          (cex->fault.empty() ? "is in " + cex->node + " at t = " + seconds_text(cex->time)
                              : "takes the fault stop " + cex->node + "." + cex->fault +
                                    " at t = " + seconds_text(cex->time)) +
          " without having entered " + c.p.node_name(rp.node);
      pr.counterexample = std::move(cex);
    } else {
      pr.reason = !scratch.complete ? "the analysis was cut short: " + scratch.notes.front()
                  : ex.fixpoint()   ? "a cycle of jumps may repeat (closed by containment), "
                                      "so a bound on the time to reach it is not proved"
                  : !ex.faults().empty()
                      ? "the fault stop " + join_names(ex.faults()) +
                            " (a fault event without a TRANSITION) may be taken first"
                  : ex.end_entered() ? "End may be entered first"
                  : !ex.all_must()   ? "some trajectories may stay in a node up to the deadline"
                                     : "the latest time is not below the deadline";
    }
    r.properties.push_back(std::move(pr));
  }
}

}  // namespace

ReachResult analyze(const ir::Program& program, const ReachSettings& settings, bool keep_segments) {
  const auto t0 = std::chrono::steady_clock::now();
  if (program.initial_node < 0 || program.nodes.empty())
    throw std::invalid_argument("the program has no initial node");
  const ProgramModel model = build_model(program);
  std::vector<NodeDyn> dyn = detail::build_dynamics(program, model);
  Frame f;
  f.horizon = settings.horizon_s.value_or(
      program.verify && program.verify->horizon_s ? *program.verify->horizon_s : 10.0);
  double reach_max = f.horizon;
  if (program.verify)
    for (const auto& rp : program.verify->reach) reach_max = std::max(reach_max, rp.within_s);
  // The runtime's instants k·T (ir::cycle_period_s, whole nanoseconds); rate 0 = continuous time.
  const double rate = settings.rate_hz.value_or(ir::cycle_rate_hz(program));
  f.period = rate > 0 ? ir::cycle_period_s(rate) : 0.0;
  f.step =
      settings.step_s.value_or(std::min(reach_max / 1000.0, f.period > 0 ? f.period / 2 : 1e300));
  if (!(f.step > 0) || !(f.horizon > 0))
    throw std::invalid_argument("horizon and step must be positive");
  for (NodeDyn& d : dyn)
    if (d.affine) {
      try {
        d.ops = step_operators(d.a, d.b, d.u_radius, f.step, settings.taylor_terms);
      } catch (const std::domain_error&) {
        throw std::invalid_argument(
            "the step " + format_number(f.step) +
            " s is too large for the flow's Taylor series: give a smaller --step");
      }
    }
  const Box init = initial_box(program);
  const Eigen::Index dim = static_cast<Eigen::Index>(program.variables.size()) + 2;
  Context c{program, settings, dyn, f};
  // First every entry explored as it is (a loop that a counter bounds unrolls exactly); when a
  // branch runs into the jump bound, again with widening (re-entered nodes explore the hull of
  // their entries, so a loop closes by containment).
  ReachResult r;
  std::optional<Explorer> ex;
  for (const bool widen : {false, true}) {
    r = ReachResult{};
    r.nodes.resize(program.nodes.size(), NodeBounds{Box::empty(dim), 0, 0});
    r.bounds = Box::empty(dim);
    r.horizon_s = f.horizon;
    r.step_s = f.step;
    r.rate_hz = rate;
    c.frame.widen = widen;
    ex.emplace(program, settings, dyn, c.frame, r);
    ex->keep_segments(keep_segments);
    ex->safe() = safe_checks(program, dyn);
    bool may_fault = false;
    const Zonotope x0 = start_set(c, init, &may_fault);
    if (may_fault)
      ex->add_fault(program.nodes[static_cast<std::size_t>(program.initial_node)].name + "." +
                    detail::kEmptyEntryRange);
    ex->run(x0);
    if (r.complete || !ex->jump_bound_hit()) break;
  }
  if (program.verify) {
    decide_safe(c, init, *ex, r);
    decide_reach(c, init, r);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace mmca::analysis::reach
