// The guard-consistency pass (see guards.hpp for what is checked, model.hpp for the sets): the
// per-node driver and the SAFE properties. The checks are in guards_checks.cpp and
// guards_flow.cpp, the questions they ask in guards_ask.cpp.
#include "mmca/analysis/guards.hpp"

#include <algorithm>

#include "guards_internal.hpp"
#include "mmca/analysis/discrete.hpp"
#include "mmca/ir/cycle.hpp"

namespace mmca::analysis {

namespace {

using namespace guard_detail;

// ---- properties -------------------------------------------------------------------------------

// Whether some state of `cells` violates the property (its negation `neg`, bound to the node).
Status violation(const NodeView& v, std::span<const DomainCell> cells, const Dnf& neg,
                 const Expr& negated, bool domain_question, Answer* witness = nullptr) {
  if (cells.empty()) return Status::Empty;
  const Dnf* dnfs[] = {&neg};
  const Expr* preds[] = {&negated};
  Answer a = ask(v, cells, dnfs, preds, domain_question, PointKind::Any);
  const Status st = a.status;
  if (witness) *witness = std::move(a);
  return st;
}

// The states in which End is entered (source domain ∩ guard) against the property: `note` gets
// each question's status.
template <class Note>
void note_end_entries(const ir::Program& program, const ir::ProgramNames& names,
                      const ProgramModel& model, const AnalysisOptions& options,
                      const ir::SafeProperty& prop, Note&& note) {
  for (std::size_t m = 0; m < program.nodes.size(); ++m) {
    const ir::Node& src = program.nodes[m];
    const NodeModel& sm = model.nodes[m];
    for (const ir::Transition& t : src.transitions) {
      if (t.target != ir::kEndNode || sm.domain.empty()) continue;
      const NodeView v{program, model, options, static_cast<int>(m), src, sm, nullptr, names};
      const Expr bound = bind_node(prop.predicate, ir::kEndNode);
      const Dnf neg = to_dnf(bound, sm.space, true);
      const Dnf* dnfs[] = {&neg, &sm.events[static_cast<std::size_t>(t.event)].guard};
      const Expr not_bound = ir::make_op(ir::Op::Not, {bound}, prop.loc);
      std::vector<const Expr*> checks{&not_bound};
      if (src.events[static_cast<std::size_t>(t.event)].guard)
        checks.push_back(&*src.events[static_cast<std::size_t>(t.event)].guard);
      if (note(ask(v, sm.domain, dnfs, checks, true, PointKind::Any).status)) return;
    }
  }
}

// SAFE p passes only over every state a run can be in: every node's entry states (also those
// outside its invariant), its domain, and the states in which End is entered — and only when
// every entered node is known to stay inside its invariant (no entry_invariant or blocking
// finding, decided or not, and, sampled, no outward flow on its boundary), since the domains
// assume it. A violation in the initial set (after
// the entry resets) found by an exact LP is a real counterexample at time 0.
void decide_safe(const ir::Program& program, const ir::ProgramNames& names,
                 const ProgramModel& model, const AnalysisOptions& options,
                 const std::vector<bool>& trusted, PassResult& out) {
  if (!program.verify) return;
  std::string untrusted;
  int count = 0;
  for (std::size_t k = 0; k < trusted.size(); ++k)
    if (!trusted[k]) {
      untrusted += (untrusted.empty() ? "'" : ", '") + program.nodes[k].name + "'";
      ++count;
    }
  for (std::size_t p = 0; p < program.verify->safe.size(); ++p) {
    const ir::SafeProperty& prop = program.verify->safe[p];
    bool violated_somewhere = false, undecided = false;
    PropertyVerdict verdict{
        PropertyKind::Safe, static_cast<int>(p), PropertyStatus::Passed, "", {}, ""};
    auto note = [&](Status st) {  // returns whether a violation was seen (enough to decide)
      violated_somewhere |= st == Status::Witness;
      undecided |= st == Status::Unknown;
      return violated_somewhere;
    };
    for (std::size_t k = 0; k < program.nodes.size() && verdict.status != PropertyStatus::Failed;
         ++k) {
      const NodeModel& nm = model.nodes[k];
      const NodeView v{program,          model, options, static_cast<int>(k),
                       program.nodes[k], nm,    nullptr, names};
      const Expr bound = bind_node(prop.predicate, static_cast<int>(k));
      const Expr negated = ir::make_op(ir::Op::Not, {bound}, prop.loc);
      const Dnf neg = to_dnf(bound, nm.space, true);
      if (static_cast<int>(k) == program.initial_node) {
        // the initial states after the entry resets (the assumed ones when the assumption holds)
        std::vector<DomainCell> init;
        for (const DomainCell& c : nm.entry)
          if (c.source_node < 0) init.push_back(c);
        if (init.empty()) init = nm.initial;
        Answer a;
        const Status st = violation(v, init, neg, negated, false, &a);
        if (st == Status::Witness && a.exact) {
          verdict.status = PropertyStatus::Failed;
          verdict.reason = "violated at time 0 in the initial node " + program.nodes[k].name;
          verdict.witness = witness_of(v, a, false);
          verdict.node = program.nodes[k].name;
          break;
        }
        note(st);
      }
      note(violation(v, nm.entry, neg, negated, false));
      note(violation(v, nm.domain, neg, negated, true));
    }
    if (verdict.status == PropertyStatus::Failed) {
      out.properties.push_back(std::move(verdict));
      continue;
    }
    if (!violated_somewhere) note_end_entries(program, names, model, options, prop, note);
    if (!violated_somewhere && !undecided && untrusted.empty()) {
      verdict.reason =
          "holds in every state of every node's entry set and domain (declared ranges, "
          "invariants, entry states; an over-approximation of the reachable states)";
    } else {
      verdict.status = PropertyStatus::NotChecked;
      verdict.reason =
          !untrusted.empty()
              ? (count == 1 ? "node " + untrusted + " may be outside its invariant"
                            : "nodes " + untrusted + " may be outside their invariants") +
                    " (an entry_invariant, blocking or unknown finding, or a flow that crosses "
                    "the invariant between two cycle instants), and the "
                    "over-approximation of the reachable states assumes every invariant holds; "
                    "it needs a reachability analysis"
              : "";  // the generic reason
    }
    out.properties.push_back(std::move(verdict));
  }
}

// Why a node has an empty domain (the guard pass then checks nothing in it).
std::string not_checked_reason(const ir::Program& program, const NodeModel& nm,
                               const Reachability& graph, std::size_t k) {
  if (nm.entered)
    return "it can be entered, but in no state within the declared ranges and its invariant";
  if (!graph.reachable[k]) return "it is not reachable from INITNODE";
  if (static_cast<int>(k) == program.initial_node)
    return "the VERIFY initial set is empty within the declared ranges";
  return "no transition into it can fire (every incoming guard is impossible within its "
         "source's ranges and invariant)";
}

}  // namespace

PassResult GuardPass::run(const AnalysisContext& ctx) const {
  PassResult out{std::string(name()), {}, {}, {}, {}};
  const ir::Program& program = ctx.program;
  // The runtime's cycle (ir::cycle_rate_hz); an explicit rate 0 asks for continuous time.
  const double rate = ctx.options.rate_hz ? *ctx.options.rate_hz : ir::cycle_rate_hz(program);
  const Reachability graph = compute_reachability(program);
  const ir::ProgramNames names(program);
  std::vector<std::vector<bool>> live(program.nodes.size());
  // trusted[k]: node k is known to stay inside its invariant while active (or is never entered)
  std::vector<bool> trusted(program.nodes.size(), true);
  int checked = 0;
  for (std::size_t k = 0; k < program.nodes.size(); ++k) {
    const NodeModel& nm = ctx.model.nodes[k];
    DomainCache cache(program.nodes[k], nm);
    const NodeView v{program,          ctx.model, ctx.options, static_cast<int>(k),
                     program.nodes[k], nm,        &cache,      names};
    Reporter rep(out, v);
    live[k].assign(program.nodes[k].events.size(), true);
    // an initial set entirely outside the invariant is reported here (the entry set is empty)
    const bool range_flagged = check_entry_ranges(v, rep);
    const bool entry_flagged = check_entry(v, rep) || range_flagged;
    if (entry_flagged) trusted[k] = false;
    if (nm.domain.empty()) {
      // Not checked: never a silent pass (a finding, counted in the summary).
      if (!entry_flagged) {
        const std::string why = not_checked_reason(program, nm, graph, k);
        Finding& f =
            rep.add(FindingKind::Unknown,
                    "node '" + program.nodes[k].name + "' was not checked: " + why, node_site(v));
        f.check = "node";
      }
      if (nm.entered) trusted[k] = false;
      continue;
    }
    ++checked;
    live[k] = check_dead(v, rep);
    check_shadowed(v, rep, live[k], check_overlap(v, rep, live[k]));
    if (check_blocking(v, rep)) trusted[k] = false;
    // Sampled, an outward flow on the invariant's boundary runs past it until the next instant
    // (however the guards exit): the domain does not hold every state, so neither SAFE nor the
    // dead guards are decided over it (reach, which does not cut at invariants, decides them).
    if (rate > 0 && leaves_between_instants(v)) trusted[k] = false;
    check_sample_skip(v, rep, live[k], rate);
  }
  const int not_checked = static_cast<int>(program.nodes.size()) - checked;
  out.summary.push_back(
      "guards: " + std::to_string(checked) + " of " + std::to_string(program.nodes.size()) +
      " nodes checked" +
      (not_checked > 0 ? " (" + std::to_string(not_checked) + " not checked: see the findings)"
                       : "") +
      (rate > 0 ? ", sampled at " + format_number(rate) + " Hz"
                : ", continuous time (rate 0): sample_skip not checked"));
  out.details = {{"nodes_checked", checked}, {"nodes_not_checked", not_checked}, {"rate_hz", rate}};

  // REACH through live transitions only (a dead guard never fires); the dead guards are decided
  // over domains that assume the invariants, so only when every invariant is known to hold.
  const bool all_trusted = std::all_of(trusted.begin(), trusted.end(), [](bool b) { return b; });
  if (program.verify && !program.verify->reach.empty() && all_trusted) {
    const Reachability r = compute_reachability(program, [&](int m, int t) {
      const ir::Transition& tr =
          program.nodes[static_cast<std::size_t>(m)].transitions[static_cast<std::size_t>(t)];
      return tr.event < 0 || live[static_cast<std::size_t>(m)][static_cast<std::size_t>(tr.event)];
    });
    for (std::size_t i = 0; i < program.verify->reach.size(); ++i) {
      const int target = program.verify->reach[i].node;
      const bool ok =
          target == ir::kEndNode ? r.end_reachable : r.reachable[static_cast<std::size_t>(target)];
      if (!ok)
        out.properties.push_back({PropertyKind::Reach,
                                  static_cast<int>(i),
                                  PropertyStatus::Failed,
                                  "every path from INITNODE to " + program.node_name(target) +
                                      " takes a transition whose guard is dead",
                                  {},
                                  ""});
    }
  }
  decide_safe(program, names, ctx.model, ctx.options, trusted, out);
  return out;
}

}  // namespace mmca::analysis
