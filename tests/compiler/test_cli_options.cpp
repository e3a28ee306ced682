// The validated option layer (#9.6), events by name (#9.11) and `run`'s safe stop on a signal
// (#9.7), end to end through the `mmca` binary.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>  // kill, SIGINT (POSIX, through glibc's signal.h)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "mmca/ir/bounds.hpp"
#include "temp_dir.hpp"
#include "test_util.hpp"
#include "wait_for.hpp"

namespace ir = mmca::ir;
namespace fs = std::filesystem;

namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

// Runs `mmca ARGS` in the source directory, stdout and stderr into `dir`.
Outcome mmca_in(const fs::path& dir, const std::string& args) {
  const std::string cmd = "cd '" + test::source_dir().string() + "' && '" + MMCA_EXE + "' " + args +
                          " > '" + (dir / "out").string() + "' 2> '" + (dir / "err").string() + "'";
  const int st = std::system(cmd.c_str());
  Outcome o;
  o.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  o.out = test::read_file(dir / "out");
  o.err = test::read_file(dir / "err");
  return o;
}

const std::string kDoor = "examples/door_opening/door.mmca";
const std::string kStay = "examples/stay/stay.mmca";

}  // namespace

TEST_CASE("bounds: finite numbers in a documented range", "[options][bounds]") {
  const ir::Bounds rate{1e-3, 1e5, "Hz"};
  CHECK(ir::bounds_error("100", rate).empty());
  CHECK(ir::bounds_error("1e-3", rate).empty());
  CHECK(ir::bounds_error("nan", rate) == "'nan' is not finite");
  CHECK(ir::bounds_error("inf", rate) == "'inf' is not finite");
  CHECK(ir::bounds_error("1e999", rate) == "'1e999' is not finite");
  CHECK(ir::bounds_error("", rate) == "'' is not a number");
  CHECK(ir::bounds_error("10 Hz", rate) == "'10 Hz' is not a number");
  CHECK(ir::bounds_error("1e-10", rate) == "1e-10 is outside [0.001, 100000] Hz");
  const ir::Bounds duration{0.0, 1e6, "s", true};
  CHECK(ir::bounds_error("0", duration) == "0 is outside (0, 1e+06] s");
  CHECK(ir::bounds_error("1e-300", duration).empty());
  const ir::Bounds count{1, 1000, "", false, true};
  CHECK(ir::bounds_error("2.5", count) == "2.5 is not an integer");
  CHECK(ir::bounds_error("1000", count).empty());
  CHECK(ir::bounds_text(count) == "an integer in [1, 1000]");
  CHECK_THROWS_WITH(ir::parse_bounded("sim option x", "-1", duration),
                    "sim option x=-1: -1 is outside (0, 1e+06] s");
  CHECK(ir::parse_bounded("x", "+2.5", duration) == 2.5);
}

TEST_CASE("options: non-finite, out-of-range and empty values are exit 2 naming the option",
          "[options][cli]") {
  const mmca::test::TempDir dir("cli-options");
  struct Probe {
    std::string args, says;
  };
  const Probe probes[] = {
      {"run " + kDoor + " --duration nan", "--duration: 'nan' is not finite"},
      {"run " + kDoor + " --duration 1e10", "--duration: 1e10 is outside (0, 1e+06] s"},
      {"run " + kDoor + " --duration 0", "--duration: 0 is outside"},
      {"run " + kDoor + " --rate nan", "--rate: 'nan'"},
      {"run " + kDoor + " --rate 1e-10", "--rate: 1e-10 is outside [0.001, 100000] Hz"},
      {"run " + kDoor + " --speed 1e-300", "--speed: 1e-300 is outside"},
      {"run " + kDoor + " --substeps 2.5", "--substeps: 2.5 is not an integer"},
      {"run " + kDoor + " --trace ''", "--trace: an empty path"},
      {"run " + kDoor + " --sim servo_rate=1e9", "servo_rate=1e9: 1e9 is outside [1, 100000] Hz"},
      {"run " + kDoor + " --sim stall_at=0", "stall_at=0: 0 is outside (0, 1e+06] s"},
      {"run " + kDoor + " --sim camera_latency=nan", "camera_latency=nan: 'nan'"},
      {"guards " + kDoor + " --rate inf", "--rate: 'inf' is not finite"},
      {"reach " + kDoor + " --horizon -1", "--horizon: -1 is outside"},
      {"reach " + kDoor + " --order 0", "--order: 0 is outside [1, 1000]"},
      {"simulate " + kDoor + " --horizon nan", "--horizon: 'nan'"},
      {"sweep " + kDoor + " --jobs 0", "--jobs: 0 is outside [1, 1024]"},
      {"compile " + kDoor + " -o ''", "--output: an empty path"},
      {"verify " + kDoor + " --junit ''", "--junit: an empty path"},
  };
  for (const Probe& p : probes) {
    INFO("mmca " << p.args);
    const Outcome o = mmca_in(dir.path(), p.args);
    CHECK(o.status == 2);
    CHECK_THAT(o.err, Catch::Contains(p.says));
    CHECK_THAT(o.err, Catch::StartsWith("mmca "));
  }
}

TEST_CASE("events and initial values by name: unknown names are usage errors with a hint",
          "[options][events]") {
  const mmca::test::TempDir dir("cli-events");
  Outcome o = mmca_in(dir.path(), "run " + kDoor + " --event Lost_Gripp@0.05 --duration 0.1");
  CHECK(o.status == 2);
  CHECK_THAT(o.err, Catch::Contains("no node declares an event 'Lost_Gripp'") &&
                        Catch::Contains("did you mean 'Lost_Grip'"));
  o = mmca_in(dir.path(), "run " + kDoor + " --init ezz=1 --duration 0.1");
  CHECK(o.status == 2);
  CHECK_THAT(o.err, Catch::Contains("no model variable 'ezz'"));
  // Injected into a node that does not declare it: traced with its name, in text and JSON.
  o = mmca_in(dir.path(), "run " + kDoor + " --event Lost_Grip@0.05 --duration 0.1");
  CHECK(o.status == 0);
  CHECK_THAT(o.out, Catch::Contains("Approach: event Lost_Grip (injected) has no transition"));
  o = mmca_in(dir.path(), "run " + kDoor + " --event Lost_Grip@0.05 --duration 0.1 --format json");
  REQUIRE(o.status == 0);
  const auto j = nlohmann::json::parse(o.out);
  REQUIRE(j["transitions"].size() >= 1);
  CHECK(j["transitions"][0]["event"] == "Lost_Grip");
  CHECK(j["transitions"][0]["kind"] == "ignored");
  CHECK(j["transitions"][0]["injected"] == true);
}

TEST_CASE("events: injecting a guarded event is a forced transition, said as a warning",
          "[options][events]") {
  const mmca::test::TempDir dir("cli-forced");
  // The door's Approach leaves on End_Position, a WHEN-guarded event, which does not hold at 0.05
  // s.
  const Outcome o = mmca_in(
      dir.path(), "run " + kDoor + " --event End_Position@0.05 --duration 0.1 --format json");
  REQUIRE(o.status == 0);
  CHECK_THAT(o.err, Catch::Contains("warning") && Catch::Contains("forced"));
  const auto j = nlohmann::json::parse(o.out);
  REQUIRE(j["transitions"].size() >= 1);
  CHECK(j["transitions"][0]["from"] == "Approach");
  CHECK(j["transitions"][0]["forced"] == true);
}

TEST_CASE("run: SIGINT takes the safe stop, writes the outputs and exits 130",
          "[options][signal]") {
  const mmca::test::TempDir dir("cli-signal");
  const fs::path trace = dir / "trace.csv", out = dir / "out.json", err = dir / "err.txt";
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Real time for 20 s, so the run is surely in progress when the signal comes.
    const std::string spec = (test::source_dir() / kStay).string();
    if (!std::freopen(out.c_str(), "w", stdout)) ::_exit(126);
    if (!std::freopen(err.c_str(), "w", stderr)) ::_exit(126);
    ::execl(MMCA_EXE, "mmca", "run", spec.c_str(), "--realtime", "--duration", "20", "--trace",
            trace.c_str(), "--format", "json", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The signal goes once the run says its safe stop is armed (before that it would exit at once).
  REQUIRE(mmca::test::wait_for([&] {
    return test::read_file(err).find("SIGINT or SIGTERM takes the safe stop") != std::string::npos;
  }));
  ::kill(pid, SIGINT);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  const auto j = nlohmann::json::parse(test::read_file(out));
  CHECK(j["stop_reason"] == "signal");
  CHECK(j["end_time_s"].get<double>() < 10.0);
  CHECK(fs::file_size(trace) > 100);
  for (const auto& e : fs::directory_iterator(dir.path()))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

namespace {
// A spec of n nodes over one primitive with three sensor events, each node with a next edge
// and two pseudo-random back edges (a linear congruential sequence: reproducible).
std::string random_graph_spec(int n) {
  std::string s =
      "INTERFACE Arm\n  CHANNEL q[1] : m RATE 100 Hz;\nEND\nPRIMITIVE P\n  EVENT A;\n  EVENT "
      "B;\n  EVENT C;\nEND\nINTERFACE = Arm;\nINITNODE = N0;\n";
  unsigned x = 12345;
  auto next = [&] { return (x = x * 1103515245u + 12345u) % static_cast<unsigned>(n); };
  for (int i = 0; i < n; ++i) {
    const std::string to_a = i + 1 < n ? "N" + std::to_string(i + 1) : "End";
    s += "BEGIN\n  NAME = N" + std::to_string(i) + ";\n  TYPE = P;\n  TRANSITION[A] = " + to_a +
         ";\n  TRANSITION[B] = N" + std::to_string(next()) + ";\n  TRANSITION[C] = N" +
         std::to_string(next()) + ";\nEND\n";
  }
  return s;
}
}  // namespace

TEST_CASE("graph: the layout's work is bounded by the graph's size", "[options][graph]") {
  const mmca::test::TempDir dir("cli-graph");
  {
    std::ofstream(dir / "g300.mmca") << random_graph_spec(300);
    std::ofstream(dir / "g2100.mmca") << random_graph_spec(2100);
  }
  // 300 nodes (302 with the start point and End) and 901 edges: sfdp, said in a note (dot's layers
  // took minutes here).
  Outcome o = mmca_in(dir.path(), "graph " + (dir / "g300.mmca").string() + " -o " +
                                      (dir / "g300.svg").string() + " --format json");
  REQUIRE(o.status == 0);
  CHECK(nlohmann::json::parse(o.out)["layout"] == "sfdp");
  CHECK_THAT(o.err, Catch::Contains("302 nodes") && Catch::Contains("sfdp"));
  CHECK_THAT(test::read_file(dir / "g300.svg"), Catch::Contains("<svg"));
  // The door sample keeps the layered layout.
  o = mmca_in(dir.path(),
              "graph " + kDoor + " -o " + (dir / "door.svg").string() + " --format json");
  REQUIRE(o.status == 0);
  CHECK(nlohmann::json::parse(o.out)["layout"] == "dot");
  // Above 2,000 nodes: no SVG, exit 2, nothing written; the .dot text is still available.
  o = mmca_in(dir.path(),
              "graph " + (dir / "g2100.mmca").string() + " -o " + (dir / "g2100.svg").string());
  CHECK(o.status == 2);
  CHECK_THAT(o.err, Catch::Contains("2102 nodes: no SVG above 2000"));
  CHECK_FALSE(fs::exists(dir / "g2100.svg"));
  CHECK(mmca_in(dir.path(),
                "graph " + (dir / "g2100.mmca").string() + " -o " + (dir / "g2100.dot").string())
            .status == 0);
}

TEST_CASE("robot: non-finite or absurd inputs are errors naming the argument", "[options][robot]") {
  const mmca::test::TempDir dir("cli-robot");
  Outcome o = mmca_in(dir.path(), "robot puma560 rne 1e200,0,0,0,0,0 0,0,0,0,0,0 0,0,0,0,0,0");
  CHECK(o.status == 1);
  CHECK_THAT(o.err, Catch::Contains("Q: item 1: 1e200 is outside"));
  CHECK_THAT(o.out, !Catch::Contains("nan"));
  o = mmca_in(dir.path(), "robot puma560 rne qz nan,0,0,0,0,0 0,0,0,0,0,0");
  CHECK(o.status == 1);
  CHECK_THAT(o.err, Catch::Contains("QD: item 1: 'nan' is not finite"));
  o = mmca_in(dir.path(),
              "robot puma560 ik --pose 1,0,0,0.5,0,1,0,0,0,0,1,0.3,0,0,0,1 --near 1e308,0,0,0,0,0");
  CHECK(o.status == 1);
  CHECK_THAT(o.err, Catch::Contains("--near: item 1: 1e308 is outside"));
  // Within the ranges the results are finite and printed (exit 0).
  o = mmca_in(dir.path(), "robot puma560 rne qr 1,1,1,1,1,1 0,0,0,0,0,0 --format json");
  REQUIRE(o.status == 0);
  for (const auto& t : nlohmann::json::parse(o.out)["tau"]) CHECK(std::isfinite(t.get<double>()));
}

namespace {
// The section of docs/commands.md whose heading names `mmca CMD` (up to the next heading).
std::string doc_section(const std::string& doc, const std::string& command) {
  std::size_t at = 0;
  while ((at = doc.find("\n## ", at)) != std::string::npos) {
    const std::size_t eol = doc.find('\n', at + 1);
    const std::string heading = doc.substr(at, eol - at);
    at = eol;
    const std::string name = "`mmca " + command;
    const std::size_t k = heading.find(name);
    if (k == std::string::npos) continue;
    const char next = k + name.size() < heading.size() ? heading[k + name.size()] : ' ';
    if (next != ' ' && next != '`') continue;  // `mmca run` is not `mmca runx`
    return heading + doc.substr(eol, doc.find("\n## ", eol) - eol);
  }
  return {};
}

// Whether `text` names the option `name` as a whole word ("--run", not "--runs" or "x--run").
bool mentions(const std::string& text, const std::string& name) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-'; };
  for (std::size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const std::size_t end = at + name.size();
    if ((at == 0 || !word(text[at - 1])) && (end == text.size() || !word(text[end]))) return true;
  }
  return false;
}

// The commands `mmca help` lists, and the options `mmca help CMD` lists (each with its aliases).
std::vector<std::string> listed_commands(const std::string& help) {
  std::vector<std::string> out;
  std::istringstream in(help.substr(help.find("Subcommands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line))
    if (line.size() > 2 && line[0] == ' ' && line[2] != ' ')
      out.push_back(line.substr(2, line.find(' ', 2) - 2));
  return out;
}
std::vector<std::vector<std::string>> listed_options(const std::string& help) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(help);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t b = line.find_first_not_of(' ');
    if (b != 2 || line[b] != '-') continue;  // an option line starts at column 2
    std::vector<std::string> names;
    std::istringstream spec(line.substr(b, line.find(' ', b) - b));
    for (std::string n; std::getline(spec, n, ',');) names.push_back(n);
    out.push_back(names);
  }
  return out;
}
}  // namespace

TEST_CASE("docs/commands.md documents every command and every option mmca help lists",
          "[options][docs]") {
  const mmca::test::TempDir dir("cli-docs");
  const std::string doc = test::read_file(test::source_dir() / "docs/commands.md");
  const Outcome all = mmca_in(dir.path(), "help");
  REQUIRE(all.status == 0);
  const auto commands = listed_commands(all.out);
  REQUIRE(commands.size() >= 14);
  // Documented once for all in "Options shared by the commands that read a spec".
  const std::vector<std::string> shared{"-h", "--help", "--lib", "--werror", "--format"};
  for (const std::string& command : commands) {
    if (command == "help") continue;
    INFO("mmca " << command);
    const std::string section = doc_section(doc, command);
    CHECK_FALSE(section.empty());
    const Outcome help = mmca_in(dir.path(), "help " + command);
    REQUIRE(help.status == 0);
    for (const auto& names : listed_options(help.out)) {
      if (std::find(shared.begin(), shared.end(), names.back()) != shared.end()) continue;
      INFO("option " << names.back());
      CHECK(std::any_of(names.begin(), names.end(),
                        [&](const std::string& n) { return mentions(section, n); }));
    }
  }
}
