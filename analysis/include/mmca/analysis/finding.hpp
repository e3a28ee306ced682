// Findings: what an analysis pass reports, and how findings are printed.
//
// A finding is a kind (one of eleven, below), a severity, a message, the source location it speaks
// of, the node and events concerned, and evidence: a witness point (variable -> value) where
// there is one, and notes pointing at related places (the guard's text in the library...).
// Findings are printed through the front end's diagnostics renderers (dsl/diagnostics.hpp), so
// they read like compiler diagnostics: `file:line:col: warning: message [overlap]`, the source
// line, a caret line, notes. JSON and SARIF come from the same renderers with the structured
// payload (kind, node, events, witness) added; see docs/analysis.md for every key.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/dsl/diagnostics.hpp"
#include "mmca/dsl/source_manager.hpp"
#include "mmca/ir/ir.hpp"

namespace mmca::analysis {

enum class FindingKind : std::uint8_t {
  Unreachable,     // node not reachable from INITNODE
  NoPathToEnd,     // End cannot be reached from the node
  UnmappedEvent,   // declared event without a TRANSITION in the node
  Zeno,            // a cycle of transitions that can fire with no time passing
  DeadGuard,       // a guard that holds nowhere in the node's domain
  Overlap,         // guards of two events hold at one state (a note: the first declared wins)
  Shadowed,        // an event never taken: wherever its guard holds an earlier one's does
  Blocking,        // a boundary state of the invariant, flow outward, no guard enabled
  EntryInvariant,  // a state in which the node is entered violates its invariant
  SampleSkip,      // a guard region thin enough for a sampled runtime to step over it
  Unknown,         // a check that could not be decided (never a guess)
  EntryRange,      // an ENTRY x IN [lo, hi] that is empty where the node can be entered
};
inline constexpr int kFindingKindCount = 12;

/// "unreachable", "no_path_to_end", ... (the JSON `kind` and the diagnostic code).
const char* kind_name(FindingKind kind);
std::optional<FindingKind> kind_from_name(std::string_view name);
/// One sentence: what the kind means (SARIF rule descriptions, docs).
const char* kind_summary(FindingKind kind);
dsl::Severity default_severity(FindingKind kind);

/// One coordinate of a witness point, in SI.
struct WitnessValue {
  std::string name;  // a variable ("ex"), an input ("u.w"), a pre-state ("pre.g")
  double value = 0.0;
  std::string exact;  // the exact rational ("1/3") when the witness came from the exact LP
};

struct FindingNote {
  std::string message;
  ir::SourceLoc loc;
};

struct Finding {
  FindingKind kind = FindingKind::Unknown;
  dsl::Severity severity = dsl::Severity::Warning;
  std::string message;
  ir::SourceLoc loc;
  std::string node;                 // the node concerned ("" for none)
  std::vector<std::string> events;  // events concerned, in order (a Zeno cycle's events)
  std::vector<WitnessValue> witness;
  std::vector<FindingNote> notes;
  std::vector<std::string> cycle;  // Zeno: the nodes of the cycle, first repeated at the end
  std::string pass;                // the pass that reported it
  /// For kind Unknown: which check was not decided ("overlap", "blocking", ...).
  std::string check;
};

/// Maps IR locations (index into Program::files) to the files of a SourceManager. Files the
/// manager does not hold yet are loaded (or, if unreadable, added as empty buffers so that the
/// file name still prints).
class LocationMap {
 public:
  LocationMap(const ir::Program& program, dsl::SourceManager& sources);
  dsl::SourceRange range(const ir::SourceLoc& loc) const;
  const dsl::SourceManager& sources() const { return *sources_; }

 private:
  dsl::SourceManager* sources_;
  std::vector<dsl::FileId> files_;
};

/// A finding as a diagnostic (code = kind_name, extra = the structured payload).
dsl::Diagnostic to_diagnostic(const Finding& finding, const LocationMap& locations);
std::vector<dsl::Diagnostic> to_diagnostics(std::span<const Finding> findings,
                                            const LocationMap& locations);

/// The JSON object of one finding: the diagnostic's keys (severity, code, message, file, line,
/// column, end_line, end_column, notes) plus kind, node, events, witness (object var -> value,
/// null when there is none), witness_exact, location {file, line, column, end_line, end_column},
/// cycle, pass.
nlohmann::json finding_to_json(const Finding& finding, const LocationMap& locations);

/// SARIF rules for the kinds.
std::vector<dsl::RuleInfo> analysis_rules();

/// Shortest decimal that reads back as the same double ("0.005", "1e-06", "0.1").
std::string format_number(double v);
/// A number with its SI unit: "0.01 m", "5 m/s", "2" (dimensionless).
std::string format_quantity(double v, ir::Dim dim);
/// "ex = 0, ey = 0.0025" (no unit) for messages.
std::string format_witness(std::span<const WitnessValue> witness);

/// Sorts findings by file and position, then kind (stable for equal places).
void sort_findings(std::vector<Finding>& findings);

}  // namespace mmca::analysis
