// Helpers of the analysis tests: compile an in-memory spec, run passes, pick findings, and
// evaluate an IR predicate at a witness (the independent check of a reported point).
#pragma once

#include <catch2/catch.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mmca/analysis/discrete.hpp"
#include "mmca/analysis/guards.hpp"
#include "mmca/analysis/verify.hpp"
#include "mmca/compiler/compiler.hpp"

namespace mmca::analysis::test {

/// The one-channel 100 Hz interface most of the suite's specs run on (the header before
/// INITNODE).
inline constexpr const char* kSimInterface = R"(
INTERFACE Sim
  CHANNEL s[1] : m RATE 100 Hz;
END
INTERFACE = Sim;
)";

inline ir::Program compile(const std::string& text) {
  compiler::CompileResult r = compiler::compile_source("test.mmca", text);
  if (!r.program) {
    std::string msg;
    for (const auto& d : r.diagnostics) msg += d.message + "\n";
    FAIL("spec does not compile:\n" << msg << text);
  }
  return std::move(*r.program);
}

/// Runs the given passes (default: all) and returns the merged report.
inline VerifyReport analyze(const ir::Program& p, const AnalysisOptions& options = {}) {
  return run_verify(p, options);
}

/// Runs the guard pass alone.
inline VerifyReport guards_only(const ir::Program& p, const AnalysisOptions& options = {}) {
  std::vector<std::unique_ptr<Pass>> passes;
  passes.push_back(std::make_unique<GuardPass>());
  return run_verify(p, options, passes);
}

inline std::vector<Finding> of_kind(const VerifyReport& r, FindingKind kind) {
  std::vector<Finding> out;
  for (const Finding& f : r.findings)
    if (f.kind == kind) out.push_back(f);
  return out;
}

/// The outcome of the pass called `name`, or null when the report has none.
inline const PassOutcome* pass_named(const VerifyReport& r, const std::string& name) {
  for (const PassOutcome& o : r.passes)
    if (o.name == name) return &o;
  return nullptr;
}

inline std::string dump(const VerifyReport& r) {
  std::string s;
  for (const Finding& f : r.findings) s += std::string(kind_name(f.kind)) + ": " + f.message + "\n";
  return s;
}

/// The state (program variables) of a witness; inputs of `node` in `u`.
inline std::vector<double> state_of(const ir::Program& p, const Finding& f) {
  std::vector<double> x(p.variables.size(), 0.0);
  std::map<std::string, double> w;
  for (const WitnessValue& v : f.witness) w[v.name] = v.value;
  for (std::size_t i = 0; i < p.variables.size(); ++i) {
    REQUIRE(w.count(p.variables[i].name));
    x[i] = w[p.variables[i].name];
  }
  return x;
}

inline const ir::Event& event(const ir::Program& p, const std::string& node,
                              const std::string& name) {
  const ir::Node& n = p.nodes[static_cast<std::size_t>(*p.find_node(node))];
  for (const ir::Event& e : n.events)
    if (e.name == name) return e;
  FAIL("no event " << name);
  return n.events.front();
}

/// Evaluates a predicate of node `node` at state x (inputs all 0 unless given).
inline bool holds(const ir::Expr& predicate, const std::vector<double>& x,
                  const std::vector<double>& u = std::vector<double>(8, 0.0)) {
  return ir::CompiledExpr(predicate).holds(ir::EvalPoint{x, u, -1});
}

}  // namespace mmca::analysis::test
