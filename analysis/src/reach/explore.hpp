// The exploration state of one reachability run (explore.cpp).
#pragma once

#include <algorithm>
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "internal.hpp"

namespace mmca::analysis::reach::detail {

struct Frame {
  double horizon = 10, step = 0.01, period = 0.01;
  int sink = -3;       // REACH target: its entries are not explored (-3: none)
  bool widen = false;  // a node entered again explores the hull of its entry sets
};

/// A SAFE property in set coordinates: per node, the predicate bound to the node and the cells
/// of its negation (the bad set).
struct SafeCheck {
  struct PerNode {
    ir::Expr predicate;
    std::vector<LinCell> bad;
  };
  std::vector<PerNode> per_node;
  bool possibly_violated = false;
  int node = -1;
  double time = 0;
};

struct Branch {
  int node = 0;
  Zonotope x0;
  int jumps = 0;
  // bounds valid for every true entry state, kept apart from the zonotope (whose rounding blurs
  // a bound like g >= 1 that a guard made exact); used for the variables still in the node
  Box exact;
};

/// Bounds of the variables that stay constant in node `d` as atoms in joint coordinates.
std::vector<LinAtom> still_atoms(const NodeDyn& d, const Box& exact);
/// Tightens `box` by the atoms of one variable (x_i <= c, x_i >= c), outward rounded.
void clamp(Box& box, std::span<const LinAtom> atoms, int n);

/// Whether the segment may meet the cell (and the extra atoms, true of every state).
bool cell_meets(const Zonotope& js, const Box& jbox, const LinCell& cell, const NodeDyn& d,
                std::span<const LinAtom> extra = {});
bool cell_holds(const Zonotope& js, const LinCell& cell);

class Explorer {
 public:
  Explorer(const ir::Program& program, const ReachSettings& settings,
           const std::vector<NodeDyn>& dyn, const Frame& frame, ReachResult& out);
  void keep_segments(bool keep) { keep_ = keep; }
  std::vector<SafeCheck>& safe() { return safe_; }
  void run(const Zonotope& x0);

  bool all_must() const { return all_must_; }  // every flowpipe ended by a must-jump
  bool fixpoint() const { return fixpoint_; }  // some branch was closed by containment
  bool end_entered() const { return end_entered_; }
  bool horizon_cut() const { return horizon_cut_; }
  double latest() const { return latest_; }  // latest segment time outside the sink
  bool jump_bound_hit() const { return jump_bound_hit_; }
  /// The fault stops (unmapped fault events) whose guard the reach set meets, "Node.Event".
  const std::vector<std::string>& faults() const { return faults_; }
  /// Records a fault stop "Node.what" (once).
  void add_fault(const std::string& stop);

 private:
  void flow(const Branch& b, std::deque<Branch>& work);
  // What one segment's jump sets say: an unmapped event may win (blocked), the segment lies
  // inside the union of the mapped guards (inside_any).
  struct GuardHits {
    bool blocked = false, inside_any = false;
  };
  GuardHits guard_hits(const Branch& b, const NodeDyn& d, const Zonotope& js, const Box& jbox,
                       const Box& hull, std::span<const LinAtom> still, std::vector<Box>& pre);
  void jump(const Branch& b, std::size_t e, const Box& pre, std::deque<Branch>& work);
  void on_segment(int node, const Zonotope& seg, const Box& hull, const Zonotope& js,
                  const Box& jbox, std::span<const LinAtom> still);
  bool cycle_instant(double tau, double h) const;
  // Entry times are rounded: an entry up to this much earlier than an explored one is covered
  // by it, and every flowpipe runs this much past the horizon (so the time shift stays sound).
  double time_slack() const { return 1e-9 * std::max(1.0, f_.horizon); }
  void cut(const std::string& why);
  bool covered_by_seen(int target, const Box& zb) const;
  Box widen(int target, const Box& zb) const;

  const ir::Program& p_;
  const ReachSettings& s_;
  const std::vector<NodeDyn>& dyn_;
  Frame f_;
  ReachResult& out_;
  bool keep_ = false;
  std::vector<SafeCheck> safe_;
  std::vector<std::vector<Box>> seen_;
  bool all_must_ = true, fixpoint_ = false, end_entered_ = false, horizon_cut_ = false;
  bool jump_bound_hit_ = false;
  double latest_ = 0;
  std::vector<std::string> faults_;
};

}  // namespace mmca::analysis::reach::detail
