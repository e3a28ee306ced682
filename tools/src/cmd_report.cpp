// mmca report SPEC -o report.html: one self-contained HTML page (report/, docs/report.md) with
// the automaton graph, the verify findings and verdicts, and — where computed — the reach
// sets, the stability map and the run's time line. It reads the other commands' JSON (and
// trace CSV) given with --from, runs `mmca verify` and `mmca run` (simulated time; not with
// --no-run) itself when their documents are not given, and with --reach/--simulate/--sweep
// runs those commands (this same executable) for their JSON. Exit status: 0 written, 1 errors in
// the spec or a malformed --from document, 2 usage or I/O (an unreadable --from file, -o not .html
// or not writable).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "mmca/report/graph.hpp"
#include "mmca/report/page.hpp"
#include "mmca/tools/command.hpp"
#include "mmca/tools/frontend_options.hpp"
#include "mmca/tools/option_checks.hpp"

extern char** environ;

namespace mmca::tools {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  FrontendOptions front;
  std::string output;
  std::vector<std::string> from;
  bool run = false, no_run = false, reach = false, simulate = false, sweep = false;
};

bool read_text(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return true;
}

// Runs this executable with `args`, its stdout into `out`; the exit code (-1 when it could not
// be run or died on a signal). stderr passes through (progress lines), or into `err`.
int run_self(const std::vector<std::string>& args, const fs::path& out, std::string& text,
             const fs::path& err = {}) {
  std::vector<std::string> argv{"/proc/self/exe"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargs;
  cargs.reserve(argv.size() + 1);
  for (auto& a : argv) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  if (!err.empty())
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0600);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, cargs.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) return -1;
  read_text(out.string(), text);
  return WEXITSTATUS(status);
}

// Files the page lists: the spec and every file a node is declared in.
void add_sources(const compiler::CompileResult& r, report::PageInput& in) {
  std::set<int> ids{0};
  if (r.program)
    for (const auto& n : r.program->nodes)
      if (n.loc.valid()) ids.insert(n.loc.file);
  const int count = r.sources.file_count();
  for (int id = 0; id < count; ++id) {
    if (ids.count(id)) {
      in.files.push_back({r.sources.name(id), std::string(r.sources.text(id))});
    } else {
      in.files.push_back({r.sources.name(id), ""});  // keeps indices aligned with SourceLoc
    }
  }
}

void add_graph(const compiler::CompileResult& r, const std::string& spec, report::PageInput& in) {
  if (!r.program) {
    in.graph_error = "the spec does not compile (see the findings).";
    return;
  }
  for (const auto& n : r.program->nodes) in.nodes.push_back(n.name);
  try {
    const std::string dot =
        report::to_dot(*r.program, r.sources, fs::path(spec).stem().string(), {true, true});
    in.graph_svg = report::svg_element(report::render_svg(dot));
  } catch (const std::exception& e) {
    in.graph_error = e.what();
  }
}

// Stores a --from document by its "command" key (a .csv is a trace). kExitUsage when it cannot
// be read, kExitErrors when it is malformed.
int add_document(const std::string& path, report::PageInput& in) {
  std::string text;
  if (!read_text(path, text)) {
    std::cerr << "mmca report: error: cannot open '" << path << "'\n";
    return kExitUsage;
  }
  try {
    if (fs::path(path).extension() == ".csv") {
      in.trace = report::parse_trace_csv(text);
      in.notes.push_back("trace read from " + path);
      return kExitOk;
    }
    nlohmann::json j = nlohmann::json::parse(text);
    const std::string cmd = j.is_object() ? j.value("command", "") : "";
    std::optional<nlohmann::json>* slot = cmd == "verify"     ? &in.verify
                                          : cmd == "run"      ? &in.run
                                          : cmd == "reach"    ? &in.reach
                                          : cmd == "simulate" ? &in.simulate
                                          : cmd == "sweep"    ? &in.sweep
                                                              : nullptr;
    if (!slot) {
      std::cerr << "mmca report: error: " << path
                << ": not the JSON of verify, run, reach, simulate or sweep (its \"command\" is '"
                << cmd << "')\n";
      return kExitErrors;
    }
    *slot = std::move(j);
    in.notes.push_back(cmd + " read from " + path);
  } catch (const std::exception& e) {
    std::cerr << "mmca report: error: " << path << ": " << e.what() << "\n";
    return kExitErrors;
  }
  return kExitOk;
}

// Runs `mmca CMD SPEC --format json [extra]` for a missing document. False on failure.
// A command computed by default (not asked for) that fails is a note with its first error
// line, its stderr kept out of the user's way.
bool compute(const std::string& cmd, const ReportArgs& a, const fs::path& dir,
             std::vector<std::string> extra, report::PageInput& in, bool by_default = false) {
  std::vector<std::string> args{cmd, a.front.spec, "--format", "json"};
  for (const auto& l : a.front.lib_dirs) args.insert(args.end(), {"--lib", l});
  args.insert(args.end(), extra.begin(), extra.end());
  std::string text, err;
  const fs::path err_file = by_default ? dir / (cmd + ".err") : fs::path();
  const int code = run_self(args, dir / (cmd + ".json"), text, err_file);
  if (code < 0 || code == kExitUsage || text.empty()) {
    if (by_default && read_text(err_file.string(), err)) {
      const std::string first = err.substr(0, err.find('\n'));
      std::cerr << "mmca report: note: `mmca " << cmd << "` did not run the spec (exit " << code
                << (first.empty() ? "" : ": " + first) << "); its section says so\n";
      in.notes.push_back(cmd + " not computed: `mmca " + cmd + "` exit " + std::to_string(code) +
                         (first.empty() ? "" : ": " + first));
      return false;
    }
    std::cerr << "mmca report: error: `mmca " << cmd << "` failed (exit " << code
              << "); its section says how to get it\n";
    return false;
  }
  if (add_document((dir / (cmd + ".json")).string(), in) != kExitOk) return false;
  in.notes.back() = cmd + " computed by `mmca " + cmd + "` (exit " + std::to_string(code) + ")";
  return true;
}

int run(const ReportArgs& a) {
  if (fs::path(a.output).extension() != ".html") {
    std::cerr << "mmca report: error: -o must name a .html file\n";
    return kExitUsage;
  }
  if (!spec_readable(a.front, "report")) return kExitUsage;
  report::PageInput in;
  in.spec = a.front.spec;
  in.title = fs::path(a.front.spec).filename().string();
  in.generator = std::string("mmca ") + MMCA_VERSION;
  const compiler::CompileResult result = compile_spec(a.front);
  add_sources(result, in);
  add_graph(result, a.front.spec, in);
  for (const auto& f : a.from)
    if (const int code = add_document(f, in); code != kExitOk) return code;
  char tmpl[] = "/tmp/mmca-report-XXXXXX";
  if (!mkdtemp(tmpl)) {
    std::cerr << "mmca report: error: cannot create a temporary directory\n";
    return kExitUsage;
  }
  const fs::path dir(tmpl);
  if (!in.verify) compute("verify", a, dir, {}, in);
  if (!a.no_run && !in.run && result.program) {
    compute("run", a, dir, {"--trace", (dir / "trace.csv").string()}, in, !a.run);
    std::string csv;
    if (!in.trace && read_text((dir / "trace.csv").string(), csv)) {
      try {
        in.trace = report::parse_trace_csv(csv);
      } catch (const std::exception&) {
      }
    }
  }
  if (a.reach && !in.reach) compute("reach", a, dir, {}, in);
  if (a.simulate && !in.simulate) compute("simulate", a, dir, {}, in);
  if (a.sweep && !in.sweep) compute("sweep", a, dir, {}, in);
  std::error_code ec;
  fs::remove_all(dir, ec);
  try {
    write_file_atomically(a.output, report::render_page(in));
  } catch (const std::exception& e) {
    std::cerr << "mmca report: error: " << e.what() << "\n";
    return kExitUsage;
  }
  std::cout << "wrote " << a.output << "\n";
  return result.program ? kExitOk : kExitErrors;
}

CommandAction setup(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  add_frontend_options(app, a->front, false);
  app.add_option("-o,--output", a->output, "the page (.html)")
      ->required()
      ->type_name("FILE")
      ->check(non_empty_path());
  app.add_option("--from", a->from,
                 "JSON of verify/run/reach/simulate/sweep (--format json) and trace CSVs, "
                 "comma-separated or repeated")
      ->delimiter(',')
      ->type_name("FILE,...");
  auto* run_flag = app.add_flag("--run", a->run,
                                "run the spec (mmca run, simulated time) for the time line (the "
                                "default when no run document is given)");
  app.add_flag("--no-run", a->no_run, "do not run the spec: the time line only from --from")
      ->excludes(run_flag);
  app.add_flag("--reach", a->reach, "compute the reach sets (mmca reach)");
  app.add_flag("--simulate", a->simulate, "simulate the spec (mmca simulate)");
  app.add_flag("--sweep", a->sweep, "compute the stability sweep (mmca sweep)");
  app.footer("Exit status: 0 written, 1 errors in the spec or a --from document, 2 usage or I/O.");
  return [a] { return run(*a); };
}

const bool registered = register_command(
    {"report", "Write one self-contained HTML page: graph, findings, verdicts, plots", setup});

}  // namespace
}  // namespace mmca::tools
