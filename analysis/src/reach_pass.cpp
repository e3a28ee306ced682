// The reachability pass (reach_pass.hpp).
#include "mmca/analysis/reach_pass.hpp"

#include <exception>

#include "mmca/analysis/finding.hpp"
#include "mmca/analysis/reach/reach.hpp"
#include "mmca/analysis/reach/report.hpp"

namespace mmca::analysis {

namespace {

std::vector<WitnessValue> state_witness(const ir::Program& p, const std::vector<double>& x) {
  std::vector<WitnessValue> w;
  for (std::size_t i = 0; i < x.size() && i < p.variables.size(); ++i)
    w.push_back({p.variables[i].name, x[i], ""});
  return w;
}

PropertyVerdict to_verdict(const ir::Program& p, const reach::PropertyResult& r) {
  PropertyVerdict v;
  v.kind = r.kind == "SAFE" ? PropertyKind::Safe : PropertyKind::Reach;
  v.index = r.index;
  v.reason = r.reason;
  switch (r.verdict) {
    case reach::Verdict::Safe:
    case reach::Verdict::Reached:
      v.status = PropertyStatus::Passed;
      break;
    case reach::Verdict::Unsafe:
    case reach::Verdict::Unreached:
      v.status = PropertyStatus::Failed;
      if (r.counterexample) {
        v.witness = state_witness(p, r.counterexample->state);
        v.node = r.counterexample->node;
        v.reason +=
            "; the run starts from " + format_witness(state_witness(p, r.counterexample->initial));
      }
      break;
    case reach::Verdict::Unknown:
      v.status = PropertyStatus::NotChecked;
      break;
  }
  return v;
}

}  // namespace

PassResult ReachPass::run(const AnalysisContext& ctx) const {
  PassResult out;
  out.pass = std::string(name());
  const ir::Program& p = ctx.program;
  if (!p.verify || (p.verify->safe.empty() && p.verify->reach.empty())) return out;
  reach::ReachSettings settings;
  settings.rate_hz = ctx.options.rate_hz;
  // The gate's budget (deterministic, not a clock): a CI gate must end in seconds. Beyond it the
  // properties are not checked, with the reason; `mmca reach` has the full budgets.
  settings.max_segments = kGateMaxSegments;
  settings.max_splits = kGateMaxSplits;
  try {
    const reach::ReachResult r = reach::analyze(p, settings);
    for (const reach::PropertyResult& pr : r.properties)
      out.properties.push_back(to_verdict(p, pr));
    out.summary.push_back("reach: horizon " + format_number(r.horizon_s) + " s, step " +
                          format_number(r.step_s) + " s, " + std::to_string(r.total_segments) +
                          " segments, " + std::to_string(r.total_jumps) + " jumps" +
                          (r.complete ? "" : " (cut short: " + r.notes.front() + ")"));
    out.details = {{"horizon_s", r.horizon_s},     {"step_s", r.step_s},
                   {"segments", r.total_segments}, {"jumps", r.total_jumps},
                   {"complete", r.complete},       {"notes", r.notes},
                   {"rate_hz", r.rate_hz}};
    // The per-node bounds prove something only when no branch was cut before the horizon: then
    // they go into the certificate and the runtime monitors them (runtime/monitor.hpp).
    if (r.complete) out.details["nodes"] = reach::nodes_json(r, p);
  } catch (const std::exception& e) {
    // the analysis cannot take this program: every property stays not checked, with why
    const std::string why = std::string("the reachability analysis cannot run: ") + e.what();
    for (std::size_t i = 0; i < p.verify->safe.size(); ++i)
      out.properties.push_back(
          {PropertyKind::Safe, static_cast<int>(i), PropertyStatus::NotChecked, why, {}, ""});
    for (std::size_t i = 0; i < p.verify->reach.size(); ++i)
      out.properties.push_back(
          {PropertyKind::Reach, static_cast<int>(i), PropertyStatus::NotChecked, why, {}, ""});
    out.summary.push_back("reach: " + why);
  }
  return out;
}

}  // namespace mmca::analysis
