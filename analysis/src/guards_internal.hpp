// Internal to the guard pass (guards.cpp, guards_ask.cpp, guards_checks.cpp, guards_flow.cpp):
// the questions over a node's sets and their answers, the per-node cache of the bound domain,
// the reporter, and the checks.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/model.hpp"
#include "mmca/ir/program_names.hpp"

namespace mmca::analysis::guard_detail {

using ir::Expr;

// ---- questions over a node's sets ----------------------------------------------------------

enum class Status : std::uint8_t { Empty, Witness, Unknown };

struct Answer {
  Status status = Status::Empty;
  std::vector<double> x, u;      // the witness (SI)
  std::vector<Rational> xq, uq;  // exact, when it came from the exact LP
  bool exact = false;
  const DomainCell* cell = nullptr;  // the cell the witness lies in
  std::vector<Rational> w;           // its base point (exact)
  std::string method;
};

// A DNF's cells with their linear atoms bound into one domain cell: [dnf cell] -> atoms.
using BoundDnf = std::vector<std::vector<LinAtom>>;
BoundDnf bind_dnf(const Dnf& dnf, std::span<const LinExpr> map);

// The node's domain with its inputs bound (one base variable per input) and the node's own
// DNFs (guards, their negations, the invariant) bound into every cell: built once per node and
// shared by its checks, which ask about the same guards again and again.
class DomainCache {
 public:
  DomainCache(const ir::Node& node, const NodeModel& nm) : nm_(nm) {
    for (const DomainCell& c : nm.domain) {
      if (node.inputs.empty()) {
        cells_.push_back(&c);
        maps_.push_back(c.x);
      } else {
        bound_.push_back(c);
        maps_.push_back(bound_.back().bind_space(node));
      }
    }
    if (!node.inputs.empty())
      for (const DomainCell& c : bound_) cells_.push_back(&c);
  }
  std::size_t size() const { return cells_.size(); }
  const DomainCell& cell(std::size_t i) const { return *cells_[i]; }
  const std::vector<LinExpr>& map(std::size_t i) const { return maps_[i]; }
  /// Whether `dnf` is one of the node model's own (only those are cached: a caller's local DNF
  /// may reuse an address).
  bool owns(const Dnf* dnf) const {
    if (dnf == &nm_.invariant || dnf == &nm_.not_invariant) return true;
    for (const EventModel& em : nm_.events)
      if (dnf == &em.guard || dnf == &em.not_guard) return true;
    return false;
  }
  /// `dnf` (owned) bound into domain cell i.
  const BoundDnf& bound(const Dnf* dnf, std::size_t i) {
    auto& per_cell = subs_[dnf];
    if (per_cell.empty()) {
      per_cell.resize(size());
      for (std::size_t c = 0; c < size(); ++c) per_cell[c] = bind_dnf(*dnf, maps_[c]);
    }
    return per_cell[i];
  }

 private:
  const NodeModel& nm_;
  std::vector<DomainCell> bound_;  // copies, only when the node has inputs
  std::vector<const DomainCell*> cells_;
  std::vector<std::vector<LinExpr>> maps_;
  std::map<const Dnf*, std::vector<BoundDnf>> subs_;
};

struct NodeView {
  const ir::Program& program;
  const ProgramModel& model;
  const AnalysisOptions& options;
  int index;
  const ir::Node& node;
  const NodeModel& nm;
  DomainCache* cache = nullptr;           // the node's domain, bound (set by the pass)
  const ir::ProgramNames& program_names;  // the pass's snapshot (one per pass, not per node)
  ir::ExprNames node_names = program_names.of(index);  // spans into program_names
  const ir::ExprNames& names() const { return node_names; }
  // guard_text's strings, per event, built on first use (every finding notes its guards)
  mutable std::vector<std::optional<std::string>> guard_texts{};
};

// ---- helpers (guards_ask.cpp) ---------------------------------------------------------------

/// Marks the variables and inputs `e` reads.
void mark_used(const Expr& e, std::vector<bool>& used_x, std::vector<bool>& used_u);
/// "x + 2*y" (rationals exact) for messages.
std::string lin_text(const LinExpr& e, const ir::Program& program);
bool predicate_holds(const Expr& p, std::span<const double> x, std::span<const double> u);

/// The source expressions of a question, by address (the caller's, which outlive the question:
/// an expression tree is never copied to be asked about).
using Preds = std::span<const Expr* const>;

/// Is there a point of `cells` (x and the node's inputs) where a cell of each DNF holds (and,
/// for a domain question, the node's invariant)? Exact for linear data; the nonlinear procedure
/// otherwise. `predicates` are the DNFs' source expressions, evaluated to check a witness that
/// did not come from an exact linear system.
Answer ask(const NodeView& v, std::span<const DomainCell> cells, std::span<const Dnf* const> dnfs,
           Preds predicates, bool domain_question, PointKind kind);

std::vector<WitnessValue> witness_of(const NodeView& v, const Answer& a, bool with_inputs);
/// Only the coordinates that matter to the finding, for the message: the variables the
/// expressions read (all of them when none).
std::string witness_text(const NodeView& v, const Answer& a, const std::vector<Expr>& about);
ir::SourceLoc event_site(const NodeView& v, int event);
ir::SourceLoc node_site(const NodeView& v);
const std::string& event_name(const NodeView& v, int e);
std::string guard_text(const NodeView& v, int e);

class Reporter {
 public:
  Reporter(PassResult& out, const NodeView& v) : out_(out), v_(v) {}
  Finding& add(FindingKind kind, std::string message, ir::SourceLoc loc) {
    Finding f;
    f.kind = kind;
    f.severity = default_severity(kind);
    f.message = std::move(message);
    f.loc = loc;
    f.node = v_.node.name;
    f.pass = out_.pass;
    out_.findings.push_back(std::move(f));
    return out_.findings.back();
  }
  Finding& unknown(std::string check, const std::string& message, ir::SourceLoc loc,
                   const std::string& method) {
    Finding& f = add(FindingKind::Unknown,
                     check + " not decided in node '" + v_.node.name + "': " + message +
                         (method.empty() ? "" : " (" + method + ")"),
                     loc);
    f.check = std::move(check);
    return f;
  }
  void guard_note(Finding& f, int e) {
    const ir::Event& ev = v_.node.events[static_cast<std::size_t>(e)];
    f.notes.push_back(
        {"guard of '" + ev.name + "': " + guard_text(v_, e), ev.guard ? ev.guard->loc : ev.loc});
  }

 private:
  PassResult& out_;
  const NodeView& v_;
};

// ---- the checks (guards_checks.cpp, guards_flow.cpp) ------------------------------------------

/// dead_guard; returns per event whether the guard is live (true for unknown and sensor events).
std::vector<bool> check_dead(const NodeView& v, Reporter& rep);
/// overlap (a note); returns per event whether its guard overlaps an earlier event's.
std::vector<bool> check_overlap(const NodeView& v, Reporter& rep, const std::vector<bool>& live);
/// shadowed; clears `live` for an event that is never taken.
void check_shadowed(const NodeView& v, Reporter& rep, std::vector<bool>& live,
                    const std::vector<bool>& overlapped);
/// entry_invariant; returns whether a violation (or an undecided one) was reported.
bool check_entry(const NodeView& v, Reporter& rep);
/// entry_range (an empty ENTRY range where the node is entered); returns whether reported.
bool check_entry_ranges(const NodeView& v, Reporter& rep);
/// blocking; returns whether a blocking point (or an undecided check) was reported.
bool check_blocking(const NodeView& v, Reporter& rep);
/// Sampled cycle: whether the flow can cross the invariant's boundary outward between two
/// cycle instants (guards_flow.cpp); such a node's states are not all inside its invariant.
bool leaves_between_instants(const NodeView& v);
/// sample_skip.
void check_sample_skip(const NodeView& v, Reporter& rep, const std::vector<bool>& live,
                       double rate_hz);

}  // namespace mmca::analysis::guard_detail
