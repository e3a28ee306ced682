// Interval branch-and-prune, and the driver of the nonlinear questions (see nonlinear.hpp).
#include <algorithm>
#include <cmath>

#include "mmca/analysis/nonlinear.hpp"

namespace mmca::analysis {

ir::Expr atom_expr(const Atom& atom, int num_vars, int num_inputs) {
  if (!atom.lin) return atom.f;
  // Rebuilt with double coefficients: only for the search, never for a decision.
  ir::Expr e = ir::make_const(to_double(atom.lin->constant));
  for (const LinTerm& t : atom.lin->terms()) {
    const Rational& c = t.c;
    const int i = static_cast<int>(t.var);
    ir::Expr leaf = i < num_vars ? ir::make_var(i, {}) : ir::make_input(i - num_vars, {});
    if (i >= num_vars + num_inputs) continue;
    e = ir::make_op(ir::Op::Add,
                    {std::move(e), ir::make_op(ir::Op::Mul, {ir::make_const(to_double(c)), leaf})});
  }
  return e;
}

namespace {

struct Box {
  std::vector<ir::Interval> iv;
};

bool holds_at(const NonlinearQuery& q, const std::vector<ir::CompiledExpr>& compiled,
              std::span<const double> p) {
  const auto x = p.subspan(0, static_cast<std::size_t>(q.num_vars));
  const auto u = p.subspan(static_cast<std::size_t>(q.num_vars));
  for (const ir::CompiledExpr& c : compiled)
    if (!c.holds(ir::EvalPoint{x, u, -1})) return false;
  return !q.accept || q.accept(x, u);
}

std::vector<double> centre(const Box& b) {
  std::vector<double> c;
  c.reserve(b.iv.size());
  for (const ir::Interval& i : b.iv) c.push_back(i.mid());
  return c;
}

// Some predicate is false on the whole box (by interval evaluation): no point of it holds.
bool pruned(const NonlinearQuery& q, const Box& b) {
  const ir::IntervalBox ib{
      std::span<const ir::Interval>(b.iv.data(), static_cast<std::size_t>(q.num_vars)),
      std::span<const ir::Interval>(b.iv.data() + q.num_vars,
                                    static_cast<std::size_t>(q.num_inputs)),
      -1};
  for (const ir::Expr& p : q.predicates)
    if (ir::eval_truth(p, ib) == ir::Truth::False) return true;
  return false;
}

// The axis to split: the widest side relative to the initial box; `dims` when every side is
// too small to split.
std::size_t split_axis(const Box& b, const std::vector<double>& width0) {
  const std::size_t dims = width0.size();
  std::size_t best = dims;
  double best_rel = 0;
  for (std::size_t i = 0; i < dims; ++i) {
    if (width0[i] <= 0) continue;
    const double rel = b.iv[i].width() / width0[i];
    if (rel > best_rel) {
      best_rel = rel;
      best = i;
    }
  }
  return best == dims || best_rel < 1e-12 ? dims : best;
}

// Largest first, by the log-volume relative to the initial box.
void sort_largest_first(std::vector<Box>& boxes, const std::vector<double>& width0) {
  std::sort(boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
    double va = 0, vb = 0;
    for (std::size_t i = 0; i < width0.size(); ++i)
      if (width0[i] > 0) {
        va += std::log(a.iv[i].width() / width0[i] + 1e-300);
        vb += std::log(b.iv[i].width() / width0[i] + 1e-300);
      }
    return va > vb;
  });
}

// Ipopt from the centres of the first `starts` boxes, per cell; a point it finds is clamped into
// the query's box and must hold by evaluation to be a witness.
bool ipopt_witness(const NonlinearQuery& q, const std::vector<ir::CompiledExpr>& compiled,
                   const std::vector<Box>& open, int starts, NonlinearResult& result) {
  const std::size_t dims = q.box.size();
  for (int s = 0; s < starts; ++s) {
    const std::vector<double> start = centre(open[static_cast<std::size_t>(s)]);
    for (const Cell& cell : q.cells) {
      std::vector<double> p;
      if (!ipopt_find_point(cell, q.num_vars, q.num_inputs, q.box, start, p)) continue;
      for (std::size_t i = 0; i < dims && i < p.size(); ++i)
        p[i] = std::clamp(p[i], q.box[i].lo, q.box[i].hi);
      if (p.size() == dims && holds_at(q, compiled, p)) {
        result.status = NonlinearStatus::Witness;
        result.point = std::move(p);
        result.method = "Ipopt, witness checked by evaluation";
        return true;
      }
    }
  }
  return false;
}

}  // namespace

NonlinearResult solve_nonlinear(const NonlinearQuery& q, const NonlinearOptions& options) {
  NonlinearResult result;
  std::vector<ir::CompiledExpr> compiled;
  for (const ir::Expr& p : q.predicates) compiled.emplace_back(p);
  const std::size_t dims = q.box.size();
  std::vector<double> width0(dims);
  for (std::size_t i = 0; i < dims; ++i) width0[i] = q.box[i].width();

  std::vector<Box> stack{Box{q.box}};
  std::vector<Box> open;  // boxes too small to split that were not decided
  while (!stack.empty() && result.boxes < options.max_boxes) {
    Box b = std::move(stack.back());
    stack.pop_back();
    ++result.boxes;
    if (pruned(q, b)) continue;
    // The centre is a candidate whatever the interval verdict: it is checked by evaluation.
    const std::vector<double> c = centre(b);
    if (holds_at(q, compiled, c)) {
      result.status = NonlinearStatus::Witness;
      result.point = c;
      result.method = "interval branch-and-prune, witness checked by evaluation";
      return result;
    }
    const std::size_t best = split_axis(b, width0);
    if (best == dims) {
      open.push_back(std::move(b));
      continue;
    }
    Box lo = b, hi = b;
    const double m = b.iv[best].mid();
    lo.iv[best].hi = m;
    hi.iv[best].lo = m;
    stack.push_back(std::move(hi));
    stack.push_back(std::move(lo));
  }
  if (stack.empty() && open.empty()) {
    result.status = NonlinearStatus::Empty;
    result.method = "interval branch-and-prune (" + std::to_string(result.boxes) + " boxes)";
    return result;
  }
  // Ipopt from the centres of the largest undecided boxes.
  open.insert(open.end(), std::make_move_iterator(stack.begin()),
              std::make_move_iterator(stack.end()));
  sort_largest_first(open, width0);
  const int starts = std::min<int>(options.ipopt_starts, static_cast<int>(open.size()));
  if (ipopt_witness(q, compiled, open, starts, result)) return result;
  result.status = NonlinearStatus::Unknown;
  result.method = "interval branch-and-prune left " + std::to_string(open.size()) +
                  " boxes undecided after " + std::to_string(result.boxes) +
                  " and Ipopt found no witness";
  return result;
}

}  // namespace mmca::analysis
