// The guard-consistency pass: per node, over the node's domain (model.hpp: declared ranges ∩
// invariant ∩ the states in which the node can be entered, freed along its flows):
//
//   dead_guard       a guard that holds nowhere in the domain;
//   overlap          guards of two events that hold at one state, with that state;
//   blocking         a point on the boundary of the invariant where the flow points outward
//                    (some admissible input makes the Lie derivative positive) and no guard holds;
//   entry_invariant  a state in which the node can be entered that violates its invariant;
//   sample_skip      a guard region whose width along one of its constraint normals is smaller
//                    than the largest speed across it times the sample period 1/rate;
//   unknown          any of these that neither the exact LP nor the nonlinear procedures decide.
//
// It also decides VERIFY properties where its over-approximation suffices: SAFE holds when no
// state of any node's domain violates it, fails when a state of the initial set does; REACH
// fails when the target is unreachable through transitions whose guards are not dead.
#pragma once

#include "mmca/analysis/pass.hpp"

namespace mmca::analysis {

class GuardPass : public Pass {
 public:
  std::string_view name() const override { return "guards"; }
  std::string_view description() const override {
    return "dead guards, overlaps, blocking, entry states, sampled guard skipping";
  }
  PassResult run(const AnalysisContext& context) const override;
};

}  // namespace mmca::analysis
