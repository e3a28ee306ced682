// The verify gate and its JUnit report (see verify.hpp).
#include "mmca/analysis/verify.hpp"

#include "mmca/ir/text.hpp"

#include <chrono>
#include <cstdio>
#include <sstream>

namespace mmca::analysis {

namespace {

std::string property_text(const ir::Program& program, PropertyKind kind, int index) {
  const ir::Verify& v = *program.verify;
  switch (kind) {
    case PropertyKind::Safe: {
      const ir::SafeProperty& s = v.safe[static_cast<std::size_t>(index)];
      return "SAFE " + (s.label.empty() ? "" : "\"" + s.label + "\": ") +
             ir::to_string(s.predicate, program.names());
    }
    case PropertyKind::Reach: {
      const ir::ReachProperty& r = v.reach[static_cast<std::size_t>(index)];
      return "REACH " + program.node_name(r.node) + " WITHIN " + format_number(r.within_s) + " s";
    }
    case PropertyKind::Sweep: {
      const ir::SweepAxis& s = v.sweeps[static_cast<std::size_t>(index)];
      const std::string target = s.var >= 0
                                     ? program.variables[static_cast<std::size_t>(s.var)].name
                                     : program.node_name(s.node) + "." + s.param;
      return "SWEEP " + target + " IN [" + format_number(s.range.lo) + ", " +
             format_number(s.range.hi) + "] STEPS " + std::to_string(s.steps);
    }
  }
  return "";
}

std::string not_checked_reason(PropertyKind kind) {
  switch (kind) {
    case PropertyKind::Safe:
      return "not decided by the passes that ran: the guard pass' over-approximation of the "
             "reachable states (ranges, invariants, entry states) contains a state that "
             "violates it, or a nonlinear part was undecided; it needs a reachability analysis";
    case PropertyKind::Reach:
      return "a bounded-time goal: the graph analyses only show that the node is not "
             "unreachable; it needs a reachability or simulation analysis";
    case PropertyKind::Sweep:
      return "a stability sweep needs a simulation analysis over the sweep axis";
  }
  return "";
}

std::string where(const ir::SourceLoc& loc, const LocationMap* locations) {
  if (!locations || !loc.valid()) return "";
  const dsl::SourceRange r = locations->range(loc);
  if (!r.valid()) return "";
  return locations->sources().name(r.file) + ":" + std::to_string(loc.line) + ":" +
         std::to_string(loc.column) + ": ";
}

}  // namespace

VerifyReport run_verify(const ir::Program& program, const AnalysisOptions& options) {
  return run_verify(program, options, default_passes());
}

VerifyReport run_verify(const ir::Program& program, const AnalysisOptions& options,
                        const std::vector<std::unique_ptr<Pass>>& passes) {
  VerifyReport report;
  const auto t0 = std::chrono::steady_clock::now();
  const ProgramModel model = build_model(program, options.model);
  const double model_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const AnalysisContext ctx{program, model, options};
  for (const auto& pass : passes) {
    const auto start = std::chrono::steady_clock::now();
    PassOutcome o;
    o.name = std::string(pass->name());
    o.description = std::string(pass->description());
    o.result = pass->run(ctx);
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.findings.insert(report.findings.end(), o.result.findings.begin(),
                           o.result.findings.end());
    report.passes.push_back(std::move(o));
  }
  if (!report.passes.empty()) report.passes.front().seconds += model_s;  // the shared model
  sort_findings(report.findings);

  if (program.verify) {
    auto add = [&](PropertyKind kind, std::size_t count, auto loc_of) {
      for (std::size_t i = 0; i < count; ++i) {
        PropertyOutcome p;
        p.kind = kind;
        p.index = static_cast<int>(i);
        p.text = property_text(program, kind, p.index);
        p.loc = loc_of(i);
        for (const PassOutcome& o : report.passes)
          for (const PropertyVerdict& v : o.result.properties) {
            if (v.kind != kind || v.index != p.index) continue;
            if (v.status == PropertyStatus::Failed && p.status != PropertyStatus::Failed) {
              p.status = PropertyStatus::Failed;
              p.decided_by = o.name;
              p.reason = v.reason;
              p.witness = v.witness;
              p.node = v.node;
            } else if (v.status == PropertyStatus::Passed &&
                       p.status == PropertyStatus::NotChecked) {
              p.status = PropertyStatus::Passed;
              p.decided_by = o.name;
              p.reason = v.reason;
            } else if (v.status == PropertyStatus::NotChecked &&
                       p.status == PropertyStatus::NotChecked && !v.reason.empty()) {
              // every pass that says why it could not decide
              p.reason = p.reason.empty() ? v.reason : p.reason + "; " + o.name + ": " + v.reason;
            }
          }
        if (p.status == PropertyStatus::NotChecked && p.reason.empty())
          p.reason = not_checked_reason(kind);
        report.properties.push_back(std::move(p));
      }
    };
    const ir::Verify& v = *program.verify;
    add(PropertyKind::Safe, v.safe.size(), [&](std::size_t i) { return v.safe[i].loc; });
    add(PropertyKind::Reach, v.reach.size(), [&](std::size_t i) { return v.reach[i].loc; });
    add(PropertyKind::Sweep, v.sweeps.size(), [&](std::size_t i) { return v.sweeps[i].loc; });
  }
  return report;
}

void promote_warnings(std::vector<Finding>& findings) {
  for (Finding& f : findings)
    if (f.severity == dsl::Severity::Warning) f.severity = dsl::Severity::Error;
}

dsl::Diagnostic property_diagnostic(const PropertyOutcome& p, const LocationMap& locations) {
  dsl::Diagnostic d;
  d.range = locations.range(p.loc);
  if (p.status == PropertyStatus::Failed) {
    d.severity = dsl::Severity::Error;
    d.code = "property_failed";
    d.message = "property failed: " + p.text + " (" + p.reason +
                (p.witness.empty() ? "" : ": " + format_witness(p.witness)) + ")";
  } else {
    d.severity = dsl::Severity::Note;
    d.code = p.status == PropertyStatus::Passed ? "property_passed" : "property_not_checked";
    d.message =
        (p.status == PropertyStatus::Passed ? "property passed: " : "property not checked: ") +
        p.text + " (" + p.reason + ")";
  }
  d.extra = property_to_json(p, locations);
  return d;
}

std::vector<dsl::RuleInfo> property_rules() {
  return {{"property_failed", "PropertyFailed", "A VERIFY property that an analysis refuted."},
          {"property_passed", "PropertyPassed", "A VERIFY property that an analysis proved."},
          {"property_not_checked", "PropertyNotChecked",
           "A VERIFY property that no analysis that ran can decide yet."}};
}

nlohmann::json property_to_json(const PropertyOutcome& p, const LocationMap& locations) {
  nlohmann::json j;
  j["property"] = property_kind_name(p.kind);
  j["index"] = p.index;
  j["text"] = p.text;
  j["status"] = property_status_name(p.status);
  j["decided_by"] = p.decided_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.decided_by);
  j["reason"] = p.reason;
  if (p.witness.empty()) {
    j["witness"] = nullptr;
  } else {
    nlohmann::json w = nlohmann::json::object();
    for (const WitnessValue& v : p.witness) w[v.name] = v.value;
    j["witness"] = w;
  }
  j["node"] = p.node.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.node);
  std::string file;
  const dsl::SourceRange r = locations.range(p.loc);
  if (r.valid()) file = locations.sources().name(r.file);
  j["location"] = {{"file", file},
                   {"line", p.loc.valid() ? p.loc.line : 0},
                   {"column", p.loc.valid() ? p.loc.column : 0},
                   {"end_line", p.loc.valid() ? p.loc.end_line : 0},
                   {"end_column", p.loc.valid() ? p.loc.end_column : 0}};
  return j;
}

bool gate_fails(const VerifyReport& report) {
  for (const Finding& f : report.findings)
    if (f.severity == dsl::Severity::Error) return true;
  for (const PropertyOutcome& p : report.properties)
    if (p.status == PropertyStatus::Failed) return true;
  return false;
}

namespace {

// One JUnit testcase: a failure (message and text), a skip, or the system-out of a pass.
struct JunitCase {
  std::string classname, name, failure, failure_text, skipped, out;
  double seconds = 0;
};

// A pass: its error findings are the failure, the other findings and its summary the output
// (the merged findings carry the final severities, after --werror).
JunitCase pass_case(const PassOutcome& o, const VerifyReport& report,
                    const LocationMap* locations) {
  JunitCase c{"mmca.verify.pass", o.name, "", "", "", "", o.seconds};
  int errors = 0;
  for (const Finding& f : report.findings) {
    if (f.pass != o.name) continue;
    const std::string line = where(f.loc, locations) + dsl::severity_name(f.severity) + ": " +
                             f.message + " [" + kind_name(f.kind) + "]\n";
    if (f.severity == dsl::Severity::Error) {
      ++errors;
      c.failure_text += line;
    } else {
      c.out += line;
    }
  }
  if (errors) c.failure = std::to_string(errors) + " error finding(s)";
  for (const std::string& s : o.result.summary) c.out += s + "\n";
  return c;
}

// A VERIFY property: failed (with its counterexample), not checked (skipped), or passed.
JunitCase property_case(const PropertyOutcome& p, const LocationMap* locations) {
  JunitCase c{"mmca.verify.property", p.text, "", "", "", "", 0};
  if (p.status == PropertyStatus::Failed) {
    c.failure = "failed (" + p.decided_by + "): " + p.reason;
    c.failure_text = where(p.loc, locations) + p.reason +
                     (p.witness.empty() ? "" : "\ncounterexample: " + format_witness(p.witness)) +
                     "\n";
  } else if (p.status == PropertyStatus::NotChecked) {
    c.skipped = "not checked: " + p.reason;
  } else {
    c.out = "passed (" + p.decided_by + "): " + p.reason + "\n";
  }
  return c;
}

std::string junit_xml(const std::string& spec, const std::vector<JunitCase>& cases) {
  int failures = 0, skipped = 0;
  double total = 0;
  for (const JunitCase& c : cases) {
    failures += !c.failure.empty();
    skipped += !c.skipped.empty();
    total += c.seconds;
  }
  std::ostringstream x;
  char time_buf[32];
  std::snprintf(time_buf, sizeof time_buf, "%.6f", total);
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << R"(<testsuites name="mmca verify" tests=")" << cases.size() << "\" failures=\"" << failures
    << R"(" errors="0" skipped=")" << skipped << "\" time=\"" << time_buf << "\">\n";
  x << "  <testsuite name=\"" << ir::xml_escape("mmca verify " + spec) << "\" tests=\""
    << cases.size() << "\" failures=\"" << failures << R"(" errors="0" skipped=")" << skipped
    << "\" time=\"" << time_buf << "\">\n";
  for (const JunitCase& c : cases) {
    std::snprintf(time_buf, sizeof time_buf, "%.6f", c.seconds);
    x << "    <testcase classname=\"" << ir::xml_escape(c.classname) << "\" name=\""
      << ir::xml_escape(c.name) << "\" time=\"" << time_buf << "\"";
    if (c.failure.empty() && c.skipped.empty() && c.out.empty()) {
      x << "/>\n";
      continue;
    }
    x << ">\n";
    if (!c.failure.empty())
      x << "      <failure message=\"" << ir::xml_escape(c.failure) << R"(" type="mmca">)"
        << ir::xml_escape(c.failure_text) << "</failure>\n";
    if (!c.skipped.empty())
      x << "      <skipped message=\"" << ir::xml_escape(c.skipped) << "\"/>\n";
    if (!c.out.empty()) x << "      <system-out>" << ir::xml_escape(c.out) << "</system-out>\n";
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

}  // namespace

std::string render_junit(const std::string& spec, const std::vector<std::string>& compile_errors,
                         const VerifyReport* report, const LocationMap* locations) {
  std::vector<JunitCase> cases;
  JunitCase compile{"mmca.verify", "compile", "", "", "", "", 0};
  if (!compile_errors.empty()) {
    compile.failure = std::to_string(compile_errors.size()) + " compile error(s)";
    for (const std::string& e : compile_errors) compile.failure_text += e + "\n";
  }
  cases.push_back(compile);
  if (report) {
    for (const PassOutcome& o : report->passes) cases.push_back(pass_case(o, *report, locations));
    for (const PropertyOutcome& p : report->properties)
      cases.push_back(property_case(p, locations));
  }
  return junit_xml(spec, cases);
}

nlohmann::json report_to_json(const VerifyReport& report, const LocationMap& locations) {
  nlohmann::json findings = nlohmann::json::array();
  for (const Finding& f : report.findings) findings.push_back(finding_to_json(f, locations));
  nlohmann::json properties = nlohmann::json::array();
  for (const PropertyOutcome& p : report.properties)
    properties.push_back(property_to_json(p, locations));
  nlohmann::json passes = nlohmann::json::array();
  for (const PassOutcome& o : report.passes)
    passes.push_back({{"name", o.name},
                      {"description", o.description},
                      {"seconds", o.seconds},
                      {"findings", o.result.findings.size()},
                      {"summary", o.result.summary},
                      {"details", o.result.details}});
  return {{"findings", findings}, {"properties", properties}, {"passes", passes}};
}

std::string render_text_summary(const VerifyReport& report, int errors, int warnings, bool fails) {
  std::ostringstream out;
  for (const PassOutcome& o : report.passes)
    for (const std::string& line : o.result.summary) out << line << "\n";
  int failed = 0, passed = 0, unchecked = 0;
  for (const PropertyOutcome& p : report.properties) {
    out << "property " << property_status_name(p.status) << ": " << p.text << "\n";
    failed += p.status == PropertyStatus::Failed;
    passed += p.status == PropertyStatus::Passed;
    unchecked += p.status == PropertyStatus::NotChecked;
  }
  out << "verify: " << (fails ? "FAILED" : "passed") << " (" << errors << " error"
      << (errors == 1 ? "" : "s") << ", " << warnings << " warning" << (warnings == 1 ? "" : "s")
      << "; properties: " << passed << " passed, " << failed << " failed, " << unchecked
      << " not checked)\n";
  return out.str();
}

}  // namespace mmca::analysis
