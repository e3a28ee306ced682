// The built-in time-in-node clock t_node (language.md 5.6): a real model variable, so that the
// runtime, the analyses and the simulations see it with no special case. The checker declares
// it in every primitive (type-local, unit s); this file completes it on the lowered program.
#include <algorithm>

#include "internal.hpp"

namespace mmca::compiler::detail {

namespace {

// Applies `f` to every expression of the program (nodes and VERIFY); P may be const.
template <class P, class F>
void for_each_expr(P& p, F&& f) {
  for (auto& n : p.nodes) {
    for (auto& fl : n.flows) f(fl.rhs);
    for (auto& r : n.entry) f(r.value);
    for (auto& r : n.entry_ranges) {
      f(r.lo);
      f(r.hi);
    }
    if (n.invariant) f(*n.invariant);
    for (auto& e : n.events)
      if (e.guard) f(*e.guard);
  }
  if (p.verify)
    for (auto& s : p.verify->safe) f(s.predicate);
}

void renumber(ir::Expr& e, const std::vector<int>& to) {
  if (e.op == ir::Op::Var && e.index >= 0 && static_cast<std::size_t>(e.index) < to.size())
    e.index = to[static_cast<std::size_t>(e.index)];
  for (ir::Expr& a : e.args) renumber(a, to);
}

// Moves variable `k` to the end (to >= 0) or removes it (its index becomes -1: never read).
void move_variable(ir::Program& p, int k, bool keep) {
  const std::size_t n = p.variables.size();
  std::vector<int> to(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int ii = static_cast<int>(i);
    to[i] = ii < k ? ii : ii - 1;
  }
  to[static_cast<std::size_t>(k)] = keep ? static_cast<int>(n) - 1 : -1;
  for_each_expr(p, [&](ir::Expr& e) { renumber(e, to); });
  auto remap = [&](int& v) {
    if (v >= 0 && static_cast<std::size_t>(v) < n) v = to[static_cast<std::size_t>(v)];
  };
  for (ir::Node& node : p.nodes) {
    for (ir::Flow& fl : node.flows) remap(fl.var);
    for (ir::Reset& r : node.entry) remap(r.var);
    for (ir::RangeReset& r : node.entry_ranges) remap(r.var);
  }
  if (p.verify) {
    for (ir::InitRange& r : p.verify->init) remap(r.var);
    for (ir::SweepAxis& s : p.verify->sweeps) remap(s.var);
  }
  ir::Variable clock = std::move(p.variables[static_cast<std::size_t>(k)]);
  p.variables.erase(p.variables.begin() + k);
  if (keep) p.variables.push_back(std::move(clock));
}

}  // namespace

bool reads_var(const ir::Expr& e, int index) {
  if (e.op == ir::Op::Var && e.index == index) return true;
  return std::any_of(e.args.begin(), e.args.end(),
                     [&](const ir::Expr& a) { return reads_var(a, index); });
}

bool program_reads_clock(const ir::Program& program) {
  const auto k = program.find_variable(ir::kClockName);
  if (!k) return false;
  bool used = false;
  for_each_expr(program, [&](const ir::Expr& e) { used = used || reads_var(e, *k); });
  if (program.verify)
    for (const ir::InitRange& r : program.verify->init) used = used || r.var == *k;
  return used;
}

void finish_clock(ir::Program& program, bool used) {
  const auto k = program.find_variable(ir::kClockName);
  if (!k) return;
  move_variable(program, *k, used);
  if (!used) return;
  const int clock = static_cast<int>(program.variables.size()) - 1;
  ir::Variable& v = program.variables.back();
  v.builtin = true;
  v.range.reset();
  for (ir::Node& node : program.nodes) {
    // t_node' = 1 (s/s) and t_node := 0 s on entry; the node's block is their location
    node.flows.push_back({clock, ir::make_const(1.0, {}, node.loc), node.loc});
    node.entry.push_back({clock, ir::make_const(0.0, ir::Dim::time(), node.loc), node.loc});
  }
}

}  // namespace mmca::compiler::detail
