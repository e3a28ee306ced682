// Findings and their rendering through the front end's diagnostics renderers.
#include "mmca/analysis/finding.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <tuple>

namespace mmca::analysis {

namespace {

struct KindRow {
  FindingKind kind;
  const char* name;
  dsl::Severity severity;
  const char* summary;
};

constexpr std::array<KindRow, kFindingKindCount> kKinds{{
    {FindingKind::Unreachable, "unreachable", dsl::Severity::Warning,
     "A node that no sequence of transitions from INITNODE reaches."},
    {FindingKind::NoPathToEnd, "no_path_to_end", dsl::Severity::Warning,
     "A node from which no sequence of transitions reaches End."},
    {FindingKind::UnmappedEvent, "unmapped_event", dsl::Severity::Warning,
     "An event the node's type declares that has no TRANSITION in the node."},
    {FindingKind::Zeno, "zeno", dsl::Severity::Warning,
     "A cycle of transitions that can fire with no time passing (a Zeno candidate)."},
    {FindingKind::DeadGuard, "dead_guard", dsl::Severity::Warning,
     "A guard that holds at no state in which the node can be."},
    {FindingKind::Overlap, "overlap", dsl::Severity::Note,
     "Guards of two events of a node hold at one state: the event declared first is taken."},
    {FindingKind::Shadowed, "shadowed", dsl::Severity::Warning,
     "An event that is never taken: wherever its guard holds, an earlier event's guard holds."},
    {FindingKind::Blocking, "blocking", dsl::Severity::Error,
     "A boundary state of the invariant where the flow points outward and no guard holds."},
    {FindingKind::EntryInvariant, "entry_invariant", dsl::Severity::Error,
     "A state in which the node can be entered violates the node's invariant."},
    {FindingKind::SampleSkip, "sample_skip", dsl::Severity::Warning,
     "A guard region thinner than the largest speed through it times the sample period."},
    {FindingKind::Unknown, "undecided", dsl::Severity::Warning,
     "A check that neither the exact nor the nonlinear procedures could decide."},
    {FindingKind::EntryRange, "entry_range", dsl::Severity::Error,
     "An ENTRY range [lo, hi] that is empty (lo > hi) in a state from which the node can be "
     "entered: no behaviour of the model enters it there, the runtime faults."},
}};

const KindRow& row(FindingKind kind) {
  return kKinds[static_cast<std::size_t>(kind)];
}

nlohmann::json loc_json(const ir::SourceLoc& loc, const LocationMap& locations) {
  std::string file;
  if (loc.valid()) {
    const dsl::SourceRange r = locations.range(loc);
    if (r.valid()) file = locations.sources().name(r.file);
  }
  return {{"file", file},
          {"line", loc.valid() ? loc.line : 0},
          {"column", loc.valid() ? loc.column : 0},
          {"end_line", loc.valid() ? loc.end_line : 0},
          {"end_column", loc.valid() ? loc.end_column : 0}};
}

}  // namespace

const char* kind_name(FindingKind kind) {
  return row(kind).name;
}
const char* kind_summary(FindingKind kind) {
  return row(kind).summary;
}
dsl::Severity default_severity(FindingKind kind) {
  return row(kind).severity;
}

std::optional<FindingKind> kind_from_name(std::string_view name) {
  for (const KindRow& r : kKinds)
    if (name == r.name) return r.kind;
  return std::nullopt;
}

LocationMap::LocationMap(const ir::Program& program, dsl::SourceManager& sources)
    : sources_(&sources) {
  for (const std::string& path : program.files) {
    std::optional<dsl::FileId> id = sources.find_file(path);
    if (!id)
      for (dsl::FileId f = 0; f < sources.file_count(); ++f)
        if (sources.name(f) == path) {
          id = f;
          break;
        }
    if (!id) {
      std::string error;
      id = sources.load_file(path, error);
    }
    if (!id) id = sources.add_buffer(path, "");
    files_.push_back(*id);
  }
}

dsl::SourceRange LocationMap::range(const ir::SourceLoc& loc) const {
  if (!loc.valid() || loc.file >= static_cast<int>(files_.size())) return {};
  const int end_line = loc.end_line > 0 ? loc.end_line : loc.line;
  const int end_column = loc.end_line > 0 ? loc.end_column : loc.column;
  auto r = sources_->range_from_line_col(files_[static_cast<std::size_t>(loc.file)], loc.line,
                                         loc.column, end_line, end_column);
  return r ? *r : dsl::SourceRange{};
}

namespace {

nlohmann::json payload(const Finding& f) {
  nlohmann::json j;
  j["kind"] = kind_name(f.kind);
  j["node"] = f.node.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.node);
  j["events"] = f.events;
  if (f.witness.empty()) {
    j["witness"] = nullptr;
  } else {
    nlohmann::json w = nlohmann::json::object();
    nlohmann::json exact = nlohmann::json::object();
    for (const WitnessValue& v : f.witness) {
      w[v.name] = v.value;
      if (!v.exact.empty()) exact[v.name] = v.exact;
    }
    j["witness"] = w;
    if (!exact.empty()) j["witness_exact"] = exact;
  }
  if (!f.cycle.empty()) j["cycle"] = f.cycle;
  if (!f.check.empty()) j["check"] = f.check;
  j["pass"] = f.pass;
  return j;
}

}  // namespace

dsl::Diagnostic to_diagnostic(const Finding& finding, const LocationMap& locations) {
  dsl::Diagnostic d;
  d.severity = finding.severity;
  d.code = kind_name(finding.kind);
  d.message = finding.message;
  d.range = locations.range(finding.loc);
  for (const FindingNote& n : finding.notes) d.note(n.message, locations.range(n.loc));
  d.extra = payload(finding);
  return d;
}

std::vector<dsl::Diagnostic> to_diagnostics(std::span<const Finding> findings,
                                            const LocationMap& locations) {
  std::vector<dsl::Diagnostic> out;
  out.reserve(findings.size());
  for (const Finding& f : findings) out.push_back(to_diagnostic(f, locations));
  return out;
}

nlohmann::json finding_to_json(const Finding& finding, const LocationMap& locations) {
  nlohmann::json j = dsl::to_json(to_diagnostic(finding, locations), locations.sources());
  j.erase("extra");
  const nlohmann::json extra = payload(finding);
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = *it;
  j["location"] = loc_json(finding.loc, locations);
  return j;
}

std::vector<dsl::RuleInfo> analysis_rules() {
  std::vector<dsl::RuleInfo> rules;
  for (const KindRow& r : kKinds) {
    std::string name = r.name;
    // a SARIF rule name is a PascalCase identifier: no_path_to_end -> NoPathToEnd
    std::string pascal;
    bool up = true;
    for (char c : name) {
      if (c == '_') {
        up = true;
        continue;
      }
      pascal += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
      up = false;
    }
    rules.push_back({name, pascal, r.summary});
  }
  return rules;
}

std::string format_number(double v) {
  // the shortest decimal that reads back as v (std::to_chars' guarantee), "100" not "1e+02"
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string format_quantity(double v, ir::Dim dim) {
  if (dim.dimensionless()) return format_number(v);
  return format_number(v) + " " + ir::to_string(dim);
}

std::string format_witness(std::span<const WitnessValue> witness) {
  std::string s;
  for (const WitnessValue& w : witness) {
    if (!s.empty()) s += ", ";
    s += w.name + " = " + format_number(w.value);
  }
  return s;
}

void sort_findings(std::vector<Finding>& findings) {
  std::stable_sort(findings.begin(), findings.end(), [](const Finding& a, const Finding& b) {
    auto key = [](const Finding& f) {
      return std::make_tuple(f.loc.file < 0 ? 1 << 30 : f.loc.file, f.loc.line, f.loc.column,
                             static_cast<int>(f.kind));
    };
    return key(a) < key(b);
  });
}

}  // namespace mmca::analysis
