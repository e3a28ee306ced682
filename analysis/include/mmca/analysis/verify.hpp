// The verify gate: every pass that exists, run on one program, and the VERIFY properties they
// decide; the JUnit XML report a CI server reads. `mmca verify` (tools/src/cmd_verify.cpp) is a
// thin driver around this.
//
// A property is `passed` or `failed` when some pass decided it (a failure wins over a pass),
// else `not_checked`, with the reason: never reported as passed when nothing decided it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/analysis/finding.hpp"
#include "mmca/analysis/pass.hpp"

namespace mmca::analysis {

struct PropertyOutcome {
  PropertyKind kind = PropertyKind::Safe;
  int index = 0;
  std::string text;  // "SAFE \"never pull before the grip\"", "REACH End WITHIN 30 s"
  ir::SourceLoc loc;
  PropertyStatus status = PropertyStatus::NotChecked;
  std::string decided_by;  // the pass, when decided
  std::string reason;
  std::vector<WitnessValue> witness;
  std::string node;
};

struct PassOutcome {
  std::string name;
  std::string description;
  PassResult result;
  double seconds = 0;
};

struct VerifyReport {
  std::vector<PassOutcome> passes;
  std::vector<Finding> findings;  // of every pass, sorted by location
  std::vector<PropertyOutcome> properties;
};

/// Runs every pass of default_passes() (or `passes`) and merges their property verdicts.
VerifyReport run_verify(const ir::Program& program, const AnalysisOptions& options = {});
VerifyReport run_verify(const ir::Program& program, const AnalysisOptions& options,
                        const std::vector<std::unique_ptr<Pass>>& passes);

/// --werror: every warning finding becomes an error.
void promote_warnings(std::vector<Finding>& findings);

/// A failed property as an error diagnostic (code "property_failed"), a property not checked as
/// a note ("property_not_checked"), for text and SARIF output.
dsl::Diagnostic property_diagnostic(const PropertyOutcome& p, const LocationMap& locations);
/// Rules of those two codes, for SARIF.
std::vector<dsl::RuleInfo> property_rules();

nlohmann::json property_to_json(const PropertyOutcome& p, const LocationMap& locations);

/// Whether the gate fails: an error finding or a failed property (warnings count after
/// promote_warnings).
bool gate_fails(const VerifyReport& report);

/// The report's findings, properties and passes as the JSON of `mmca verify --format json`:
/// {"findings": [...], "properties": [...], "passes": [...]} (docs/commands.md).
nlohmann::json report_to_json(const VerifyReport& report, const LocationMap& locations);

/// Text output of `mmca verify` after the diagnostics: each pass's summary lines, one line per
/// property, and the gate's verdict with the counts of errors, warnings and properties.
std::string render_text_summary(const VerifyReport& report, int errors, int warnings, bool fails);

/// JUnit XML: one testsuite "mmca verify" with a testcase "compile", one per pass (failed by
/// its error findings) and one per property (failed, passed, or skipped = not checked).
/// `compile_errors` are the compiler's error messages (empty when it compiled).
std::string render_junit(const std::string& spec, const std::vector<std::string>& compile_errors,
                         const VerifyReport* report, const LocationMap* locations);

}  // namespace mmca::analysis
