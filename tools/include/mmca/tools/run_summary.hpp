// The summary of `mmca run` (docs/runtime.md): text, or the JSON object whose keys the docs
// list; what the session did, the world's ground truth, the hardware round trips and the
// verification state.
#pragma once

#include <string>
#include <vector>

#include "mmca/runtime/session.hpp"
#include "mmca/sim/run_setup.hpp"

namespace mmca::tools {

/// What the command line said about the run.
struct RunFacts {
  std::string spec;
  std::string backend;
  bool realtime = false;
  bool monitors = false;  // invariant monitors on
  sim::RunScenario scenario;
};

/// What `mmca run` knows of the program's verification (summary and trace).
struct RunVerification {
  bool required = false;  // a backend other than sim
  std::string certificate;
  std::string ir_sha256;
  bool unverified = false;        // run under --allow-unverified
  bool bounds_monitored = false;  // the certificate's reach bounds are checked every cycle
  double bounds_horizon_s = 0.0;
  std::string bounds_note;  // why not, when a certificate was given
};

/// What a run did, for the summary.
struct RunSummary {
  const RunFacts& facts;
  runtime::Session& session;
  const runtime::RunResult& result;
  std::string stop_reason;  // stop_reason_name, or "signal"
  const sim::Deviation& dev;
  double duration_s;
  int warnings;
  const std::vector<std::string>& written;
  const RunVerification& verification;
};

void print_json_summary(const RunSummary& s);
void print_text_summary(const RunSummary& s);
/// v with `precision` digits after the point ("0.100").
std::string format_fixed(double v, int precision = 3);

}  // namespace mmca::tools
