// Diagnostics: what the front end, the compiler and the analyses report, and how it is printed.
//
// A Diagnostic is a severity, a stable code ("E0403", or an analysis' own code), a message, a
// primary range in a file of a SourceManager, notes with their own ranges ("first defined here"),
// and a free-form JSON object `extra` for structured payloads (an analysis' witness point, the
// list of places searched). The front end's kinds are listed in one table
// (diagnostic_kinds.def); other phases may use codes of their own and describe them to the SARIF
// renderer with RuleInfo.
//
// Renderers take a LIST of diagnostics and the SourceManager their ranges refer to:
//   render_text   file:line:col: error: message [code], the source line, a ^~~~ line, notes
//   render_json   {"diagnostics": [{severity, code, message, file, line, column, end_line,
//                  end_column, notes: [{message, file, line, column, end_line, end_column}],
//                  extra?}], "errors": n, "warnings": n}
//   render_sarif  a SARIF 2.1.0 log with one run
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmca/dsl/source_manager.hpp"

namespace mmca::dsl {

enum class Severity : std::uint8_t { Note, Warning, Error };
const char* severity_name(Severity s);  // "note", "warning", "error"

/// Phases of the diagnostic table, in the order a compilation runs them.
enum class Phase : std::uint8_t { Lexical, Syntax, Lookup, Names, Types, Model, Verify, Structure };
const char* phase_name(Phase p);

/// Every diagnostic kind of the front end and the compiler (see diagnostic_kinds.def).
enum class DiagKind : std::uint16_t {
#define MMCA_DIAG(kind, code, severity, phase, summary) kind,
#include "mmca/dsl/diagnostic_kinds.def"
#undef MMCA_DIAG
};

/// One row of the table.
struct DiagInfo {
  DiagKind kind;
  const char* name;  // "DuplicateNode"
  const char* code;  // "E0403"
  Severity severity;
  Phase phase;
  const char* summary;
};

const DiagInfo& info(DiagKind kind);
/// The whole table, in code order.
std::span<const DiagInfo> diagnostic_table();
/// The row with this code, if the code is one of the table's.
const DiagInfo* find_diagnostic(std::string_view code);

struct DiagNote {
  std::string message;
  SourceRange range;  // may be invalid: a note without a location
};

struct Diagnostic {
  Severity severity = Severity::Error;
  std::string code;
  std::string message;
  SourceRange range;  // may be invalid: a diagnostic about no place in particular
  std::vector<DiagNote> notes;
  /// Structured payload, null unless set; copied to JSON as "extra", to SARIF as "properties".
  nlohmann::json extra;

  Diagnostic& note(std::string text, SourceRange where = {}) {
    notes.push_back({std::move(text), where});
    return *this;
  }
};

/// Collects diagnostics in report order. Stops recording past `limit` errors (a flood from a
/// garbage input says nothing more after the first thousand) but keeps counting them.
class DiagnosticEngine {
 public:
  explicit DiagnosticEngine(std::size_t limit = 1000) : limit_(limit) {}

  /// Reports a kind of the table with its default severity. The reference is valid until the
  /// next report; use it to add notes or `extra`.
  Diagnostic& report(DiagKind kind, SourceRange range, std::string message);
  /// Reports a diagnostic with a code of another phase (analyses).
  Diagnostic& report(Severity severity, std::string code, SourceRange range, std::string message);

  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  std::vector<Diagnostic> take() { return std::move(diagnostics_); }
  int error_count() const { return errors_; }
  int warning_count() const { return warnings_; }
  bool has_errors() const { return errors_ > 0; }

 private:
  Diagnostic& push(Diagnostic d);
  std::vector<Diagnostic> diagnostics_;
  std::size_t limit_;
  int errors_ = 0;
  int warnings_ = 0;
  Diagnostic overflow_;  // target of reports past the limit
};

int count(std::span<const Diagnostic> diagnostics, Severity severity);
bool has_errors(std::span<const Diagnostic> diagnostics);
/// --werror: every warning becomes an error (code and message unchanged).
void promote_warnings(std::vector<Diagnostic>& diagnostics);
/// Stable order for printing: by file, then position, then report order (notes stay attached).
void sort_by_location(std::vector<Diagnostic>& diagnostics);

// ---- near misses ------------------------------------------------------------------------------

/// Levenshtein distance (insertions, deletions and substitutions each cost 1; case matters).
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The candidate closest to `name` if it is close enough to be a likely typo: distance at most
/// max(1, |name| / 3), never `name` itself; ties go to the first candidate.
std::optional<std::string> closest_match(std::string_view name,
                                         std::span<const std::string> candidates);
/// " did you mean 'X'?" or "" (ready to append to a message).
std::string did_you_mean(std::string_view name, std::span<const std::string> candidates);

/// `text` with every invalid UTF-8 sequence replaced by U+FFFD: JSON (and so SARIF and the IR)
/// must be valid UTF-8, while source text, and so messages quoting it, may be any bytes.
std::string valid_utf8(std::string_view text);

// ---- renderers -------------------------------------------------------------------------------

struct TextOptions {
  bool color = false;        // ANSI colors (a terminal)
  bool source_lines = true;  // the source line and the ^~~~ line
  bool summary = true;       // a closing "2 errors, 1 warning generated." line when any
};

void render_text(std::ostream& out, std::span<const Diagnostic> diagnostics,
                 const SourceManager& sources, const TextOptions& options = {});
std::string render_text(std::span<const Diagnostic> diagnostics, const SourceManager& sources,
                        const TextOptions& options = {});

/// One diagnostic as a JSON object with the documented keys. A diagnostic without a location has
/// file "" and line/column 0.
nlohmann::json to_json(const Diagnostic& diagnostic, const SourceManager& sources);
/// {"diagnostics": [...], "errors": n, "warnings": n}; callers may add keys of their own.
nlohmann::json render_json(std::span<const Diagnostic> diagnostics, const SourceManager& sources);

/// A SARIF reportingDescriptor: what a code means (rules[] of the tool driver).
struct RuleInfo {
  std::string code;     // "E0403", "A0102"
  std::string name;     // "DuplicateNode"
  std::string summary;  // one sentence
};
/// The front-end table as rules.
std::vector<RuleInfo> frontend_rules();

struct SarifTool {
  std::string name = "mmca";
  std::string version;
  std::string information_uri;
  /// Rules of the run. Every code that appears in the results and is in this list gets its
  /// ruleIndex; codes missing here but in the front-end table are added from it; any other code
  /// gets a rule with just its id.
  std::vector<RuleInfo> rules;
};

/// A SARIF 2.1.0 log with one run. Artifact URIs are the file display names (relative paths
/// stay relative, so GitHub and GitLab match them against the repository); absolute paths
/// become file:// URIs. Columns count Unicode code points (run.columnKind says so).
nlohmann::json render_sarif(std::span<const Diagnostic> diagnostics, const SourceManager& sources,
                            const SarifTool& tool);

}  // namespace mmca::dsl
