// Golden diagnostic files: each tests/compiler/golden/*.mmca states in `% expect:` comments the
// diagnostics it must produce, exactly:
//   % expect: [FILE:]LINE:COL: error|warning [CODE] optional message text
//   % expect-note: [LINE:COL: ]optional note text          (a note of the preceding expect)
// FILE (for diagnostics in a library) matches the end of the diagnostic's file name. LINE is a
// number or @+N / @-N, relative to the expectation's own line (as lit's [[@LINE-1]]), so an
// expectation can sit beside the code it is about. scripts/update_golden.py regenerates them
// (the update mode). One test reads them all; others check that every code of the table has a
// sample and is documented.
#include <catch2/catch.hpp>

#include <map>
#include <regex>
#include <set>

#include "mmca/compiler/compiler.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace mmca;

namespace {

struct ExpectedNote {
  int line = 0, column = 0;  // 0: any
  std::string text;
};
struct Expected {
  std::string file;  // suffix; empty: the sample itself
  int line = 0, column = 0;
  std::string severity, code, text;
  std::vector<ExpectedNote> notes;
  int source_line = 0;
};

std::vector<Expected> read_expectations(const fs::path& path) {
  static const std::regex expect(
      R"(^% expect: (?:(\S+\.mmca):)?(@?[+-]?\d+):(\d+): (error|warning) \[(\w+)\]\s*(.*?)\s*$)");
  static const std::regex note(R"(^% expect-note: (?:(@?[+-]?\d+):(\d+): )?(.*?)\s*$)");
  // LINE, or @+N / @-N relative to line `at`
  const auto line_of = [](const std::string& ref, int at) {
    return ref[0] == '@' ? at + std::stoi(ref.substr(1)) : std::stoi(ref);
  };
  std::vector<Expected> out;
  std::istringstream in(test::read_file(path));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    if (std::regex_match(line, m, expect)) {
      Expected e;
      e.file = m[1];
      e.line = line_of(m[2], n);
      e.column = std::stoi(m[3]);
      e.severity = m[4];
      e.code = m[5];
      e.text = m[6];
      e.source_line = n;
      out.push_back(e);
    } else if (std::regex_match(line, m, note)) {
      REQUIRE_FALSE(out.empty());
      ExpectedNote en;
      if (m[1].matched) {
        en.line = line_of(m[1], n);
        en.column = std::stoi(m[2]);
      }
      en.text = m[3];
      out.back().notes.push_back(en);
    } else if (line.rfind("% expect", 0) == 0) {
      FAIL(path.string() << ":" << n << ": malformed expectation: " << line);
    }
  }
  return out;
}

std::vector<fs::path> golden_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(test::source_dir() / "tests/compiler/golden"))
    if (entry.is_regular_file() && entry.path().extension() == ".mmca")
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

compiler::Options golden_options() {
  compiler::Options o;
  o.lib_dirs = {(test::source_dir() / "tests/compiler/golden/lib").string()};
  o.use_mmca_path = false;  // deterministic: the environment plays no part
  return o;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

TEST_CASE("golden samples produce exactly the diagnostics they state", "[golden]") {
  const auto files = golden_files();
  REQUIRE(files.size() >= 20);
  for (const auto& path : files) {
    INFO("sample " << path.filename().string());
    const auto expected = read_expectations(path);
    CHECK_FALSE(expected.empty());
    const auto result = compiler::compile_file(path.string(), golden_options());
    const auto& sm = result.sources;
    std::vector<bool> used(result.diagnostics.size(), false);
    for (const auto& e : expected) {
      INFO("expectation on line " << e.source_line << ": " << e.line << ":" << e.column << " ["
                                  << e.code << "] " << e.text);
      bool found = false;
      for (std::size_t i = 0; i < result.diagnostics.size() && !found; ++i) {
        const auto& d = result.diagnostics[i];
        if (used[i] || !sm.valid(d.range.file)) continue;
        const auto lc = sm.line_col(d.range.file, d.range.begin);
        const std::string& file = sm.name(d.range.file);
        const bool file_ok = e.file.empty() ? file == path.string() : ends_with(file, e.file);
        if (!file_ok || lc.line != e.line || lc.column != e.column || d.code != e.code ||
            dsl::severity_name(d.severity) != e.severity ||
            d.message.find(e.text) == std::string::npos)
          continue;
        bool notes_ok = true;
        for (const auto& en : e.notes) {
          bool note_found = false;
          for (const auto& n : d.notes) {
            if (n.message.find(en.text) == std::string::npos) continue;
            if (en.line > 0) {
              if (!sm.valid(n.range.file)) continue;
              const auto nlc = sm.line_col(n.range.file, n.range.begin);
              if (nlc.line != en.line || nlc.column != en.column) continue;
            }
            note_found = true;
          }
          notes_ok = notes_ok && note_found;
        }
        if (!notes_ok) continue;
        used[i] = true;
        found = true;
      }
      CHECK(found);
    }
    for (std::size_t i = 0; i < result.diagnostics.size(); ++i) {
      if (used[i]) continue;
      const auto& d = result.diagnostics[i];
      const auto lc =
          sm.valid(d.range.file) ? sm.line_col(d.range.file, d.range.begin) : dsl::LineCol{};
      FAIL_CHECK("unexpected diagnostic " << lc.line << ":" << lc.column << ": " << d.code << " "
                                          << d.message);
    }
    // A sample with errors yields no program; one with only warnings does.
    const bool any_error = std::any_of(expected.begin(), expected.end(),
                                       [](const Expected& e) { return e.severity == "error"; });
    CHECK(result.program.has_value() == !any_error);
  }
}

TEST_CASE("every code of the diagnostic table has a golden sample", "[golden]") {
  std::set<std::string> covered;
  for (const auto& path : golden_files())
    for (const auto& e : read_expectations(path)) covered.insert(e.code);
  for (const auto& row : dsl::diagnostic_table()) {
    // E0300 (the spec itself cannot be read) cannot be a sample file: test_sema.cpp covers it
    // ("an unreadable spec is diagnostic E0300") and test_e2e.cpp its exit code 2.
    if (std::string(row.code) == "E0300") continue;
    INFO("code " << row.code << " (" << row.name << ")");
    CHECK(covered.count(row.code) == 1);
  }
  // And no sample expects a code the table does not have.
  for (const auto& c : covered) {
    INFO("code " << c);
    CHECK(dsl::find_diagnostic(c) != nullptr);
  }
}

TEST_CASE("docs/diagnostics.md documents every code of the table", "[golden]") {
  const std::string doc = test::read_file(test::source_dir() / "docs/diagnostics.md");
  REQUIRE_FALSE(doc.empty());
  for (const auto& row : dsl::diagnostic_table()) {
    INFO("code " << row.code);
    CHECK(doc.find(std::string("`") + row.code + "`") != std::string::npos);
  }
}
