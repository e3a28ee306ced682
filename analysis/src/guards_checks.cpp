// The guard pass's checks of the guards themselves and of the entry states: dead guards,
// overlaps (a note: the first enabled event is taken), shadowed events, entry_invariant.
#include <algorithm>
#include <set>

#include "guards_internal.hpp"

namespace mmca::analysis::guard_detail {

// dead_guard; returns per event whether the guard is live (true for unknown and sensor events).
std::vector<bool> check_dead(const NodeView& v, Reporter& rep) {
  std::vector<bool> live(v.node.events.size(), true);
  for (std::size_t e = 0; e < v.node.events.size(); ++e) {
    const EventModel& em = v.nm.events[e];
    if (!em.guarded) continue;
    const Dnf* dnfs[] = {&em.guard};
    const Expr* preds[] = {&*v.node.events[e].guard};
    const Answer a = ask(v, v.nm.domain, dnfs, preds, true, PointKind::Any);
    const int ev = static_cast<int>(e);
    if (a.status == Status::Empty) {
      live[e] = false;
      Finding& f =
          rep.add(FindingKind::DeadGuard,
                  "guard of event '" + event_name(v, ev) + "' (" + guard_text(v, ev) +
                      ") never holds in node '" + v.node.name +
                      "' (within the declared ranges, the invariant and the states it "
                      "is entered in)" +
                      (a.method.empty() || a.method == "exact LP" ? "" : "; proved by " + a.method),
                  event_site(v, ev));
      f.events.push_back(event_name(v, ev));
      rep.guard_note(f, ev);
      if (v.node.invariant)
        f.notes.push_back(
            {"invariant: " + ir::to_string(*v.node.invariant, v.names()), v.node.invariant->loc});
    } else if (a.status == Status::Unknown) {
      Finding& f =
          rep.unknown("dead_guard", "whether the guard of '" + event_name(v, ev) + "' can hold",
                      event_site(v, ev), a.method);
      f.events.push_back(event_name(v, ev));
    }
  }
  return live;
}

// overlap (a note: the runtime takes the first enabled event in declaration order, language.md
// 5.6); returns per event whether its guard overlaps an earlier event's.
std::vector<bool> check_overlap(const NodeView& v, Reporter& rep, const std::vector<bool>& live) {
  const std::size_t ne = v.node.events.size();
  std::vector<bool> overlapped(ne, false);
  for (std::size_t e1 = 0; e1 < ne; ++e1)
    for (std::size_t e2 = e1 + 1; e2 < ne; ++e2) {
      const EventModel& a1 = v.nm.events[e1];
      const EventModel& a2 = v.nm.events[e2];
      if (!a1.guarded || !a2.guarded || !live[e1] || !live[e2]) continue;
      const Expr& g1 = *v.node.events[e1].guard;
      const Expr& g2 = *v.node.events[e2].guard;
      const Dnf* dnfs[] = {&a1.guard, &a2.guard};
      const Expr* preds[] = {&g1, &g2};
      const Answer a = ask(v, v.nm.domain, dnfs, preds, true, PointKind::Central);
      const int i1 = static_cast<int>(e1), i2 = static_cast<int>(e2);
      if (a.status == Status::Witness) {
        overlapped[e2] = true;
        // The witness is checked by evaluating both guards at the reported (double) point.
        const bool b1 = predicate_holds(g1, a.x, a.u), b2 = predicate_holds(g2, a.x, a.u);
        std::string message = "guards of events '" + event_name(v, i1) + "' and '" +
                              event_name(v, i2) + "' overlap in node '" + v.node.name +
                              "': both hold at " + witness_text(v, a, {g1, g2}) + "; '" +
                              event_name(v, i1) + "' is taken there (declared first)";
        if (!(b1 && b2))
          message +=
              "; the exact rational witness is in the JSON output (rounded to double, "
              "a guard evaluates false)";
        Finding& f = rep.add(FindingKind::Overlap, message, event_site(v, i1));
        f.events = {event_name(v, i1), event_name(v, i2)};
        f.witness = witness_of(v, a, !a.u.empty());
        rep.guard_note(f, i1);
        rep.guard_note(f, i2);
      } else if (a.status == Status::Unknown) {
        overlapped[e2] = true;
        Finding& f = rep.unknown("overlap",
                                 "whether the guards of '" + event_name(v, i1) + "' and '" +
                                     event_name(v, i2) + "' overlap",
                                 event_site(v, i1), a.method);
        f.events = {event_name(v, i1), event_name(v, i2)};
      }
    }
  return overlapped;
}

// shadowed: an event whose guard overlaps an earlier one's is taken only where no earlier
// guard holds (g_j AND NOT g_1 ... AND NOT g_(j-1)); where that is empty it is never taken.
// Clears `live` for such an event.
void check_shadowed(const NodeView& v, Reporter& rep, std::vector<bool>& live,
                    const std::vector<bool>& overlapped) {
  for (std::size_t e = 0; e < v.node.events.size(); ++e) {
    if (!overlapped[e] || !live[e]) continue;
    std::vector<const Dnf*> dnfs{&v.nm.events[e].guard};
    std::vector<Expr> checks{*v.node.events[e].guard};
    std::vector<int> earlier;
    for (std::size_t k = 0; k < e; ++k) {
      if (!v.nm.events[k].guarded || !live[k]) continue;
      dnfs.push_back(&v.nm.events[k].not_guard);
      checks.push_back(ir::make_op(ir::Op::Not, {*v.node.events[k].guard}, v.node.events[k].loc));
      earlier.push_back(static_cast<int>(k));
    }
    std::vector<const Expr*> preds;
    preds.reserve(checks.size());
    for (const Expr& c : checks) preds.push_back(&c);
    const Answer a = ask(v, v.nm.domain, dnfs, preds, true, PointKind::Any);
    const int ev = static_cast<int>(e);
    if (a.status == Status::Empty) {
      live[e] = false;
      std::string names;
      for (int k : earlier) names += (names.empty() ? "'" : ", '") + event_name(v, k) + "'";
      Finding& f =
          rep.add(FindingKind::Shadowed,
                  "event '" + event_name(v, ev) + "' is never taken in node '" + v.node.name +
                      "': wherever its guard (" + guard_text(v, ev) + ") holds, the guard of " +
                      names + ", declared earlier, holds too (the first enabled event is taken)",
                  event_site(v, ev));
      f.events.push_back(event_name(v, ev));
      rep.guard_note(f, ev);
      for (int k : earlier) rep.guard_note(f, k);
    } else if (a.status == Status::Unknown) {
      Finding& f = rep.unknown("shadowed",
                               "whether event '" + event_name(v, ev) +
                                   "' is taken anywhere outside the earlier events' guards",
                               event_site(v, ev), a.method);
      f.events.push_back(event_name(v, ev));
    }
  }
}

// The notes of an entry_invariant finding: the node's invariant and each of its entry resets.
static void add_entry_notes(const NodeView& v, Finding& f) {
  f.notes.push_back({"invariant of '" + v.node.name + "'", v.node.invariant->loc});
  for (const ir::RangeReset& r : v.node.entry_ranges)
    f.notes.push_back({"entry reset " + v.program.variables[static_cast<std::size_t>(r.var)].name +
                           " IN [" + ir::to_string(r.lo, v.names()) + ", " +
                           ir::to_string(r.hi, v.names()) + "]",
                       r.loc});
  for (const ir::Reset& r : v.node.entry)
    f.notes.push_back({"entry reset " + v.program.variables[static_cast<std::size_t>(r.var)].name +
                           " = " + ir::to_string(r.value, v.names()),
                       r.loc});
}

// The initial node whose invariant reads a variable without VERIFY INIT: its entry set from the
// initial set is assumed inside the invariant, and that assumption must not hide a violation.
// Every initial state (after the entry resets) violates the invariant when the assumed set is
// empty; otherwise a violated atom of a conjunctive invariant that reads only variables with an
// INIT range (after the resets) is violated whatever the others start at. Returns whether an
// error or unknown was reported.
bool check_initial_assumed(const NodeView& v, Reporter& rep) {
  if (!v.nm.initial_assumed || v.nm.initial.empty() || !v.node.invariant) return false;
  const Expr not_inv = ir::make_op(ir::Op::Not, {*v.node.invariant}, v.node.invariant->loc);
  const ir::SourceLoc site = v.program.verify && !v.program.verify->init.empty()
                                 ? v.program.verify->init[0].loc
                                 : v.program.initial_loc;
  const std::string inv_text = ir::to_string(*v.node.invariant, v.names());
  const bool any_entry = std::any_of(v.nm.entry.begin(), v.nm.entry.end(),
                                     [](const DomainCell& c) { return c.source_node < 0; });
  Dnf negated{{}, true};  // the negation of the assumption-free atoms
  std::string how;
  if (!any_entry) {
    negated = v.nm.not_invariant;
    how = "every state in which node '" + v.node.name +
          "' can be entered from the VERIFY initial set (after its entry resets) violates its "
          "invariant (" +
          inv_text + "), e.g. ";
  } else if (v.nm.invariant.complete && v.nm.invariant.cells.size() == 1) {
    DomainCell c = v.nm.initial.front();
    const std::vector<LinExpr> map = c.bind_space(v.node);
    const int n = v.model.num_vars;
    for (const Atom& atom : v.nm.invariant.cells[0].atoms) {
      if (!atom.lin) continue;
      const LinExpr e = substitute(*atom.lin, map);
      bool free_of_assumption = true;
      for (const LinTerm& t : e.terms())
        if (static_cast<int>(t.var) >= n || !v.model.init_covered[t.var])
          free_of_assumption = false;
      if (!free_of_assumption) continue;
      // NOT (f <= 0) is -f < 0, NOT (f < 0) is -f <= 0, NOT (f == 0) is f < 0 or -f < 0
      const LinExpr minus = *atom.lin * Rational(-1);
      auto cell_of = [&](const LinExpr& f, Rel rel) {
        Cell cell;
        cell.atoms.push_back(Atom{rel, f, {}});
        return cell;
      };
      if (atom.rel == Rel::Eq) negated.cells.push_back(cell_of(*atom.lin, Rel::Lt));
      negated.cells.push_back(cell_of(minus, atom.rel == Rel::Lt ? Rel::Le : Rel::Lt));
    }
    if (negated.cells.empty()) return false;
    how = "node '" + v.node.name +
          "' can be entered from the VERIFY initial set in a state that violates its invariant (" +
          inv_text + "), whatever the variables without INIT start at: ";
  } else {
    return false;  // a union of pieces: the assumption stands (analysis.md)
  }
  const Dnf* dnfs[] = {&negated};
  const Expr* preds[] = {&not_inv};
  const Answer a = ask(v, v.nm.initial, dnfs, preds, false, PointKind::Any);
  if (a.status == Status::Witness) {
    Finding& f =
        rep.add(FindingKind::EntryInvariant, how + witness_text(v, a, {*v.node.invariant}), site);
    f.witness = witness_of(v, a, false);
    add_entry_notes(v, f);
    return true;
  }
  if (a.status == Status::Unknown || !any_entry) {
    rep.unknown("entry_invariant",
                "whether the states entered from the VERIFY initial set satisfy the invariant",
                site, a.method);
    return true;
  }
  return false;
}

// entry_invariant; returns whether a violation (or an undecided one) was reported.
bool check_entry(const NodeView& v, Reporter& rep) {
  if (!v.node.invariant) return false;
  bool flagged = check_initial_assumed(v, rep);
  const Expr not_inv = ir::make_op(ir::Op::Not, {*v.node.invariant}, v.node.invariant->loc);
  // one question per source (INIT or a transition): group the entry cells
  std::set<std::pair<int, int>> done;
  for (const DomainCell& cell : v.nm.entry) {
    const std::pair<int, int> source{cell.source_node, cell.source_event};
    if (cell.assumed_invariant) continue;  // the initial set was assumed inside the invariant
    if (done.count(source)) continue;
    done.insert(source);
    // the source's cells in order: a view of the entry set when they are one run (build_model
    // appends each source's cells together), else copies
    const auto from_source = [&](const DomainCell& c) {
      return c.source_node == source.first && c.source_event == source.second;
    };
    std::size_t first = 0, count = 0, last = 0;
    for (std::size_t i = 0; i < v.nm.entry.size(); ++i)
      if (from_source(v.nm.entry[i])) {
        if (count++ == 0) first = i;
        last = i;
      }
    std::vector<DomainCell> copies;
    std::span<const DomainCell> group(v.nm.entry.data() + first, count);
    if (last + 1 - first != count) {
      for (const DomainCell& c : v.nm.entry)
        if (from_source(c)) copies.push_back(c);
      group = copies;
    }
    const Dnf* dnfs[] = {&v.nm.not_invariant};
    const Expr* preds[] = {&not_inv};
    const Answer a = ask(v, group, dnfs, preds, false, PointKind::Any);
    std::string from;
    ir::SourceLoc site;
    if (source.first < 0) {
      from = "from the VERIFY initial set";
      site = v.program.verify && !v.program.verify->init.empty() ? v.program.verify->init[0].loc
                                                                 : v.program.initial_loc;
    } else {
      const ir::Node& src = v.program.nodes[static_cast<std::size_t>(source.first)];
      const std::string& ev = src.events[static_cast<std::size_t>(source.second)].name;
      from = "from '" + src.name + "' by '" + ev + "'";
      site = src.name_loc;
      for (const ir::Transition& t : src.transitions)
        if (t.event == source.second && t.target == v.index) site = t.loc;
    }
    if (a.status == Status::Witness) {
      std::string message = "node '" + v.node.name + "' can be entered " + from +
                            " in a state that violates its invariant (" +
                            ir::to_string(*v.node.invariant, v.names()) +
                            "): " + witness_text(v, a, {*v.node.invariant});
      Finding& f = rep.add(FindingKind::EntryInvariant, message, site);
      f.witness = witness_of(v, a, false);
      if (source.second >= 0)
        f.events.push_back(v.program.nodes[static_cast<std::size_t>(source.first)]
                               .events[static_cast<std::size_t>(source.second)]
                               .name);
      // the pre-state of the jump, for the JSON evidence
      if (a.cell && a.exact)
        for (std::size_t i = 0; i < a.cell->pre.size(); ++i) {
          const Rational q = a.cell->pre[i].eval(a.w);
          f.witness.push_back({"pre." + v.program.variables[i].name, to_double(q), to_string(q)});
        }
      add_entry_notes(v, f);
      flagged = true;
    } else if (a.status == Status::Unknown) {
      rep.unknown("entry_invariant",
                  "whether the states entered " + from + " satisfy the invariant", site, a.method);
      flagged = true;
    }
  }
  return flagged;
}

// entry_range: for each `ENTRY x IN [lo, hi]`, a state from which the node can be entered (the
// pre-state of the jump, or an initial state) where lo > hi. The entry set silently loses such
// states (no value satisfies lo <= x <= hi), so this is where they are reported.
bool check_entry_ranges(const NodeView& v, Reporter& rep) {
  bool flagged = false;
  for (const ir::RangeReset& r : v.node.entry_ranges) {
    const Expr empty = ir::make_op(ir::Op::Gt, {r.lo, r.hi}, r.loc);
    const Dnf dnf = to_dnf(empty, v.nm.space, false);
    const Dnf* dnfs[] = {&dnf};
    const Expr* preds[] = {&empty};
    const Answer a = ask(v, v.nm.pre_entry, dnfs, preds, false, PointKind::Any);
    const std::string what = "the ENTRY range of " +
                             v.program.variables[static_cast<std::size_t>(r.var)].name + " [" +
                             ir::to_string(r.lo, v.names()) + ", " +
                             ir::to_string(r.hi, v.names()) + "] of node '" + v.node.name + "'";
    if (a.status == Status::Witness) {
      Finding& f = rep.add(FindingKind::EntryRange,
                           what +
                               " is empty in a state from which the node can be entered "
                               "(the runtime faults there): " +
                               witness_text(v, a, {r.lo, r.hi}),
                           r.loc);
      f.witness = witness_of(v, a, false);
      flagged = true;
    } else if (a.status == Status::Unknown) {
      rep.unknown("entry_range", "whether " + what + " is non-empty on entry", r.loc, a.method);
      flagged = true;
    }
  }
  return flagged;
}

}  // namespace mmca::analysis::guard_detail
