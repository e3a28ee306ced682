#include "mmca/dsl/diagnostics.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <numeric>
#include <sstream>

namespace mmca::dsl {

namespace {
constexpr DiagInfo kTable[] = {
#define MMCA_DIAG(kind, code, severity, phase, summary) \
  {DiagKind::kind, #kind, code, Severity::severity, Phase::phase, summary},
#include "mmca/dsl/diagnostic_kinds.def"
#undef MMCA_DIAG
};
}  // namespace

const char* severity_name(Severity s) {
  switch (s) {
    case Severity::Note:
      return "note";
    case Severity::Warning:
      return "warning";
    case Severity::Error:
      return "error";
  }
  return "error";
}

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Lexical:
      return "lexical";
    case Phase::Syntax:
      return "syntax";
    case Phase::Lookup:
      return "files and lookup";
    case Phase::Names:
      return "automaton declarations and names";
    case Phase::Types:
      return "parameters, units and types";
    case Phase::Model:
      return "model expressions";
    case Phase::Verify:
      return "VERIFY block";
    case Phase::Structure:
      return "automaton structure";
  }
  return "";
}

const DiagInfo& info(DiagKind kind) {
  return kTable[static_cast<std::size_t>(kind)];
}
std::span<const DiagInfo> diagnostic_table() {
  return kTable;
}

const DiagInfo* find_diagnostic(std::string_view code) {
  for (const auto& row : kTable)
    if (code == row.code) return &row;
  return nullptr;
}

// ---- engine ----------------------------------------------------------------------------------

Diagnostic& DiagnosticEngine::push(Diagnostic d) {
  if (d.severity == Severity::Error) ++errors_;
  if (d.severity == Severity::Warning) ++warnings_;
  if (diagnostics_.size() >= limit_) {
    overflow_ = std::move(d);
    return overflow_;
  }
  diagnostics_.push_back(std::move(d));
  return diagnostics_.back();
}

Diagnostic& DiagnosticEngine::report(DiagKind kind, SourceRange range, std::string message) {
  const DiagInfo& row = info(kind);
  Diagnostic d;
  d.severity = row.severity;
  d.code = row.code;
  d.message = std::move(message);
  d.range = range;
  return push(std::move(d));
}

Diagnostic& DiagnosticEngine::report(Severity severity, std::string code, SourceRange range,
                                     std::string message) {
  Diagnostic d;
  d.severity = severity;
  d.code = std::move(code);
  d.message = std::move(message);
  d.range = range;
  return push(std::move(d));
}

int count(std::span<const Diagnostic> diagnostics, Severity severity) {
  return static_cast<int>(
      std::count_if(diagnostics.begin(), diagnostics.end(),
                    [&](const Diagnostic& d) { return d.severity == severity; }));
}

bool has_errors(std::span<const Diagnostic> diagnostics) {
  return count(diagnostics, Severity::Error) > 0;
}

void promote_warnings(std::vector<Diagnostic>& diagnostics) {
  for (auto& d : diagnostics)
    if (d.severity == Severity::Warning) d.severity = Severity::Error;
}

void sort_by_location(std::vector<Diagnostic>& diagnostics) {
  std::stable_sort(diagnostics.begin(), diagnostics.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     if (a.range.file != b.range.file) return a.range.file < b.range.file;
                     return a.range.begin < b.range.begin;
                   });
}

// ---- near misses -----------------------------------------------------------------------------

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Two-row dynamic program: row[j] = distance(a[0..i), b[0..j)).
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  std::iota(prev.begin(), prev.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t subst = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::optional<std::string> closest_match(std::string_view name,
                                         std::span<const std::string> candidates) {
  const std::size_t limit = std::max<std::size_t>(1, name.size() / 3);
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const auto& c : candidates) {
    if (c == name) continue;
    // Cheap reject: lengths further apart than the limit cannot be within it.
    const std::size_t diff =
        c.size() > name.size() ? c.size() - name.size() : name.size() - c.size();
    if (diff > limit) continue;
    const std::size_t d = edit_distance(name, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view name, std::span<const std::string> candidates) {
  if (auto m = closest_match(name, candidates)) return "; did you mean '" + *m + "'?";
  return {};
}

std::string valid_utf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const auto c = static_cast<unsigned char>(text[i]);
    // Length of the sequence c starts, and the valid range of its second byte (RFC 3629): no
    // overlong forms, no surrogates, nothing above U+10FFFF.
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c < 0x80)
      len = 1;
    else if (c >= 0xC2 && c <= 0xDF)
      len = 2;
    else if (c == 0xE0)
      len = 3, lo = 0xA0;
    else if (c == 0xED)
      len = 3, hi = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF)  // E1..EC and EE..EF (ED above)
      len = 3;
    else if (c == 0xF0)
      len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3)
      len = 4;
    else if (c == 0xF4)
      len = 4, hi = 0x8F;
    bool ok = len > 0 && i + len <= n;
    for (std::size_t k = 1; ok && k < len; ++k) {
      const auto b = static_cast<unsigned char>(text[i + k]);
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (ok) {
      out.append(text.substr(i, len));
      i += len;
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER
      ++i;
    }
  }
  return out;
}

// ---- text ------------------------------------------------------------------------------------

namespace {
struct Palette {
  const char* bold = "";
  const char* reset = "";
  const char* error = "";
  const char* warning = "";
  const char* note = "";
  const char* caret = "";
};

Palette palette(bool color) {
  if (!color) return {};
  return {"\x1b[1m", "\x1b[0m", "\x1b[1;31m", "\x1b[1;35m", "\x1b[1;36m", "\x1b[1;32m"};
}

const char* severity_color(const Palette& p, Severity s) {
  switch (s) {
    case Severity::Error:
      return p.error;
    case Severity::Warning:
      return p.warning;
    case Severity::Note:
      return p.note;
  }
  return "";
}

// The source line and a caret line under [range.begin, range.end) (clipped to the first line).
// Characters before the caret are copied as tabs where the source has tabs, spaces elsewhere, so
// the caret lands under the right character whatever the terminal's tab width. A long line is
// clipped to a window around the caret ("..." marks the cut): a 1 MB one-line spec with many
// errors prints kilobytes, not gigabytes.
constexpr std::size_t kExcerptBefore = 60;  // bytes of context before the caret
constexpr std::size_t kExcerptWidth = 160;  // bytes of the window at most

std::size_t code_point_start(std::string_view line, std::size_t i) {
  while (i > 0 && i < line.size() && (static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) --i;
  return i;
}

void print_excerpt(std::ostream& out, const SourceRange& range, const SourceManager& sources,
                   const Palette& p) {
  if (!sources.valid(range.file)) return;
  const LineCol start = sources.line_col(range.file, range.begin);
  const std::string_view full = sources.line_text(range.file, start.line);
  const std::uint32_t line_begin = sources.line_offset(range.file, start.line);
  const std::size_t caret = std::min<std::size_t>(range.begin - line_begin, full.size());
  const std::size_t from =
      caret > kExcerptBefore ? code_point_start(full, caret - kExcerptBefore + 3) : 0;
  const std::size_t to = from + kExcerptWidth >= full.size()
                             ? full.size()
                             : code_point_start(full, from + kExcerptWidth - 3);
  const std::string_view line = full.substr(from, to - from);
  const std::size_t col_bytes = caret - from;
  out << (from > 0 ? "..." : "") << line << (to < full.size() ? "..." : "") << '\n';
  std::string marks = from > 0 ? "   " : "";
  for (std::size_t i = 0; i < col_bytes; ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if ((c & 0xC0) == 0x80) continue;  // one mark per code point
    marks += c == '\t' ? '\t' : ' ';
  }
  marks += p.caret;
  marks += '^';
  // Underline the rest of the range on this line, one '~' per code point.
  const std::size_t end_bytes = std::min<std::size_t>(
      std::max<std::size_t>(std::max(range.end, range.begin) - line_begin, from) - from,
      line.size());
  bool first = true;
  for (std::size_t i = col_bytes; i < end_bytes; ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if ((c & 0xC0) == 0x80) continue;
    if (first) {
      first = false;
      continue;  // the caret stands for the first character
    }
    marks += '~';
  }
  marks += p.reset;
  out << marks << '\n';
}

void print_header(std::ostream& out, const SourceRange& range, const SourceManager& sources,
                  Severity severity, const Palette& p) {
  if (sources.valid(range.file)) {
    const LineCol lc = sources.line_col(range.file, range.begin);
    out << p.bold << sources.name(range.file) << ':' << lc.line << ':' << lc.column << ":"
        << p.reset << ' ';
  }
  out << severity_color(p, severity) << severity_name(severity) << ':' << p.reset << ' ';
}
}  // namespace

void render_text(std::ostream& out, std::span<const Diagnostic> diagnostics,
                 const SourceManager& sources, const TextOptions& options) {
  const Palette p = palette(options.color);
  for (const auto& d : diagnostics) {
    print_header(out, d.range, sources, d.severity, p);
    out << p.bold << d.message << p.reset;
    if (!d.code.empty()) out << " [" << d.code << ']';
    out << '\n';
    if (options.source_lines) print_excerpt(out, d.range, sources, p);
    for (const auto& n : d.notes) {
      print_header(out, n.range, sources, Severity::Note, p);
      out << n.message << '\n';
      if (options.source_lines) print_excerpt(out, n.range, sources, p);
    }
  }
  if (options.summary) {
    const int e = count(diagnostics, Severity::Error);
    const int w = count(diagnostics, Severity::Warning);
    if (e || w) {
      if (e) out << e << (e == 1 ? " error" : " errors");
      if (e && w) out << " and ";
      if (w) out << w << (w == 1 ? " warning" : " warnings");
      out << " generated.\n";
    }
  }
}

std::string render_text(std::span<const Diagnostic> diagnostics, const SourceManager& sources,
                        const TextOptions& options) {
  std::ostringstream out;
  render_text(out, diagnostics, sources, options);
  return out.str();
}

// ---- JSON ------------------------------------------------------------------------------------

namespace {
void put_location(nlohmann::json& j, const SourceRange& range, const SourceManager& sources) {
  if (!sources.valid(range.file)) {
    j["file"] = "";
    j["line"] = 0;
    j["column"] = 0;
    j["end_line"] = 0;
    j["end_column"] = 0;
    return;
  }
  const ResolvedRange r = sources.resolve(range);
  j["file"] = valid_utf8(sources.name(range.file));
  j["line"] = r.start.line;
  j["column"] = r.start.column;
  j["end_line"] = r.end.line;
  j["end_column"] = r.end.column;
}
}  // namespace

nlohmann::json to_json(const Diagnostic& d, const SourceManager& sources) {
  nlohmann::json j = nlohmann::json::object();
  j["severity"] = severity_name(d.severity);
  j["code"] = d.code;
  j["message"] = valid_utf8(d.message);
  put_location(j, d.range, sources);
  nlohmann::json notes = nlohmann::json::array();
  for (const auto& n : d.notes) {
    nlohmann::json jn = nlohmann::json::object();
    jn["message"] = valid_utf8(n.message);
    put_location(jn, n.range, sources);
    notes.push_back(std::move(jn));
  }
  j["notes"] = std::move(notes);
  if (!d.extra.is_null()) j["extra"] = d.extra;
  return j;
}

nlohmann::json render_json(std::span<const Diagnostic> diagnostics, const SourceManager& sources) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : diagnostics) list.push_back(to_json(d, sources));
  nlohmann::json j = nlohmann::json::object();
  j["diagnostics"] = std::move(list);
  j["errors"] = count(diagnostics, Severity::Error);
  j["warnings"] = count(diagnostics, Severity::Warning);
  return j;
}

// ---- SARIF -----------------------------------------------------------------------------------

std::vector<RuleInfo> frontend_rules() {
  std::vector<RuleInfo> rules;
  for (const auto& row : kTable) rules.push_back({row.code, row.name, row.summary});
  return rules;
}

namespace {
// A URI reference for a display path: '/' separators, RFC 3986 unreserved characters kept,
// everything else percent-encoded; absolute paths become file:// URIs.
std::string to_uri(const std::string& path) {
  std::string p = path;  // every byte outside the unreserved set is percent-encoded: valid UTF-8
  std::replace(p.begin(), p.end(), '\\', '/');
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  const bool absolute = !p.empty() && p[0] == '/';
  if (absolute) out = "file://";
  for (unsigned char c : p) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

const char* sarif_level(Severity s) {
  switch (s) {
    case Severity::Error:
      return "error";
    case Severity::Warning:
      return "warning";
    case Severity::Note:
      return "note";
  }
  return "error";
}

nlohmann::json physical_location(const SourceRange& range, const SourceManager& sources,
                                 int artifact_index) {
  const ResolvedRange r = sources.resolve(range);
  nlohmann::json region = {
      {"startLine", r.start.line},
      {"startColumn", r.start.column},
      {"endLine", r.end.line},
      // SARIF's endColumn is exclusive: one past the last character.
      {"endColumn", range.end > range.begin ? r.end.column + 1 : r.end.column}};
  return {
      {"artifactLocation", {{"uri", to_uri(sources.name(range.file))}, {"index", artifact_index}}},
      {"region", std::move(region)}};
}
}  // namespace

nlohmann::json render_sarif(std::span<const Diagnostic> diagnostics, const SourceManager& sources,
                            const SarifTool& tool) {
  // Rules: the caller's, then table rows and bare ids for codes the results use.
  std::vector<RuleInfo> rules = tool.rules;
  auto rule_index = [&](const std::string& code) -> int {
    for (std::size_t i = 0; i < rules.size(); ++i)
      if (rules[i].code == code) return static_cast<int>(i);
    if (const DiagInfo* row = find_diagnostic(code))
      rules.push_back({row->code, row->name, row->summary});
    else
      rules.push_back({code, "", ""});
    return static_cast<int>(rules.size() - 1);
  };

  // Artifacts: every file a result or a related location refers to, in file-id order.
  std::vector<int> artifact_of(static_cast<std::size_t>(sources.file_count()), -1);
  nlohmann::json artifacts = nlohmann::json::array();
  auto artifact = [&](FileId id) {
    auto& slot = artifact_of[static_cast<std::size_t>(id)];
    if (slot < 0) {
      slot = static_cast<int>(artifacts.size());
      artifacts.push_back({{"location", {{"uri", to_uri(sources.name(id))}}}});
    }
    return slot;
  };

  nlohmann::json results = nlohmann::json::array();
  for (const auto& d : diagnostics) {
    nlohmann::json r = nlohmann::json::object();
    const std::string code = d.code.empty() ? std::string("mmca") : d.code;
    r["ruleId"] = code;
    r["ruleIndex"] = rule_index(code);
    r["level"] = sarif_level(d.severity);
    r["message"] = {{"text", valid_utf8(d.message)}};
    if (sources.valid(d.range.file)) {
      nlohmann::json loc = {
          {"physicalLocation", physical_location(d.range, sources, artifact(d.range.file))}};
      r["locations"] = nlohmann::json::array({std::move(loc)});
    }
    nlohmann::json related = nlohmann::json::array();
    int related_id = 0;
    for (const auto& n : d.notes) {
      nlohmann::json rl = {{"id", related_id++}, {"message", {{"text", valid_utf8(n.message)}}}};
      if (sources.valid(n.range.file))
        rl["physicalLocation"] = physical_location(n.range, sources, artifact(n.range.file));
      related.push_back(std::move(rl));
    }
    if (!related.empty()) r["relatedLocations"] = std::move(related);
    if (!d.extra.is_null())
      r["properties"] = d.extra.is_object() ? d.extra : nlohmann::json{{"extra", d.extra}};
    results.push_back(std::move(r));
  }

  nlohmann::json jrules = nlohmann::json::array();
  for (const auto& rule : rules) {
    nlohmann::json jr = {{"id", rule.code}};
    if (!rule.name.empty()) jr["name"] = rule.name;
    if (!rule.summary.empty()) jr["shortDescription"] = {{"text", rule.summary}};
    if (const DiagInfo* row = find_diagnostic(rule.code))
      jr["defaultConfiguration"] = {{"level", sarif_level(row->severity)}};
    jrules.push_back(std::move(jr));
  }

  nlohmann::json driver = {{"name", tool.name}, {"rules", std::move(jrules)}};
  if (!tool.version.empty()) driver["version"] = tool.version;
  if (!tool.information_uri.empty()) driver["informationUri"] = tool.information_uri;

  nlohmann::json run = {{"tool", {{"driver", std::move(driver)}}},
                        {"columnKind", "unicodeCodePoints"},
                        {"artifacts", std::move(artifacts)},
                        {"results", std::move(results)}};
  return {{"$schema", "https://json.schemastore.org/sarif-2.1.0.json"},
          {"version", "2.1.0"},
          {"runs", nlohmann::json::array({std::move(run)})}};
}

}  // namespace mmca::dsl
