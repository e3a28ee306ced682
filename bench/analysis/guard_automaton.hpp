// The generated automaton of bench_guards (and of the analysis tests that compare the guard
// pass's findings between its two LP paths): N nodes, each with 4 guarded events over 5
// variables, an invariant, affine flows, an entry reset and transitions to other nodes.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "mmca/ir/ir.hpp"

namespace mmca::bench {

using ir::Op;

constexpr int kVars = 5;
constexpr int kGuards = 4;

inline ir::Expr var(int i) {
  return ir::make_var(i, ir::Dim::length());
}
inline ir::Expr num(double v) {
  return ir::make_const(v, ir::Dim::length());
}
inline ir::Expr op(Op o, std::vector<ir::Expr> a) {
  return ir::make_op(o, std::move(a));
}

// A random linear form sum a_i x_i over 1..3 of the variables, small integer coefficients.
inline ir::Expr linear(std::mt19937& rng, int terms) {
  std::uniform_int_distribution<int> pick(0, kVars - 1), coef(-3, 3);
  ir::Expr e = num(0);
  for (int t = 0; t < terms; ++t) {
    int a = coef(rng);
    if (a == 0) a = 1;
    e = op(Op::Add, {e, op(Op::Mul, {ir::make_const(a), var(pick(rng))})});
  }
  return e;
}

inline ir::Program guard_automaton(int nodes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> level(1, 9), width(0.05, 2);
  std::uniform_int_distribution<int> pick(0, kVars - 1), kind(0, 3), terms(1, 3),
      target(0, nodes - 1);
  ir::Program p;
  p.interface.name = "Bench";
  p.interface.channels.push_back({"s", 1, {ir::Dim::length()}, 100.0, {}});
  for (int i = 0; i < kVars; ++i)
    p.variables.push_back({"x" + std::to_string(i), ir::Dim::length(), ir::Range{0, 10}, {}});
  for (int k = 0; k < nodes; ++k) {
    ir::Node n;
    n.name = "N" + std::to_string(k);
    n.type = "T" + std::to_string(k);
    // flows: two variables move, x_a' = 1 m/s and x_b' = -0.5*x_b + 2
    const int a = pick(rng), b = (a + 1 + pick(rng) % (kVars - 1)) % kVars;
    n.flows.push_back({a, ir::make_const(1.0, ir::Dim::length() / ir::Dim::time()), {}});
    n.flows.push_back({b, op(Op::Add, {op(Op::Mul, {ir::make_const(-0.5), var(b)}), num(2)}), {}});
    // entry: the first moving variable starts at 0
    n.entry.push_back({a, num(0), {}});
    // invariant: the moving variable stays below a level, and a general half-space
    n.invariant = op(Op::And, {op(Op::Le, {var(a), num(level(rng))}),
                               op(Op::Le, {linear(rng, 2), num(10 + level(rng))})});
    for (int g = 0; g < kGuards; ++g) {
      ir::Expr guard;
      switch (kind(rng)) {
        case 0:  // threshold on one variable
          guard = op(Op::Ge, {var(pick(rng)), num(level(rng))});
          break;
        case 1:  // a half-space over several variables
          guard = op(Op::Le, {linear(rng, terms(rng)), num(level(rng))});
          break;
        case 2:  // a band: abs(form - c) <= w
          guard =
              op(Op::Le, {op(Op::Abs, {op(Op::Sub, {linear(rng, terms(rng)), num(level(rng))})}),
                          num(width(rng))});
          break;
        default:  // two thresholds
          guard = op(Op::And, {op(Op::Ge, {var(pick(rng)), num(level(rng))}),
                               op(Op::Le, {var(pick(rng)), num(level(rng))})});
      }
      n.events.push_back({"E" + std::to_string(g), guard, {}});
      const int t = g == 0 ? (k + 1) % nodes : (g == kGuards - 1 ? ir::kEndNode : target(rng));
      n.transitions.push_back({g, t, {}});
    }
    p.nodes.push_back(std::move(n));
  }
  p.initial_node = 0;
  return p;
}

}  // namespace mmca::bench
