// The hardening classes of issue #9, one test case per class: each reproduction of the issue
// gives a clear error (exit 1 or 2) or a clean stop, and touches nothing outside its output.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>  // kill, SIGINT (POSIX, through glibc's signal.h)
#include <filesystem>
#include <thread>

#include "mmca/compiler/compiler.hpp"
#include "mmca/ir/ir_json.hpp"
#include "mmca/ir/output_file.hpp"
#include "test_util.hpp"
#include "wait_for.hpp"

using namespace mmca;
namespace fs = std::filesystem;

namespace {

compiler::Options opts() {
  compiler::Options o;
  o.use_mmca_path = false;
  return o;
}

// A one-node spec over the robot library's Stay-like model primitive, with `guard` as the WHEN
// of its event and `extra` declarations inside the primitive.
std::string spec_with(const std::string& primitive_body, const std::string& iface = "") {
  return "INTERFACE Arm\n" + (iface.empty() ? "  CHANNEL q[1] : m RATE 100 Hz;\n" : iface) +
         "END\nPRIMITIVE Hold\n" + primitive_body +
         "END\nINTERFACE = Arm;\nINITNODE = A;\nBEGIN\n  NAME = A;\n  TYPE = Hold;\n"
         "  TRANSITION[Done] = End;\nEND\n";
}

compiler::CompileResult compile(const std::string& text) {
  return compiler::compile_source("h.mmca", text, opts());
}

bool has_message(const compiler::CompileResult& r, const std::string& code,
                 const std::string& fragment) {
  for (const auto& d : r.diagnostics)
    if (d.code == code && d.message.find(fragment) != std::string::npos) return true;
  return false;
}

std::string all_messages(const compiler::CompileResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics) s += d.code + ": " + d.message + "\n";
  return s;
}

// Runs shell text in the source directory; the exit status (-1 if killed).
int shell(const std::string& cmd) {
  const int status = std::system(("cd '" + ::test::source_dir().string() + "' && " + cmd).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
const std::string kMmca = std::string("'") + MMCA_EXE + "'";
const std::string kDoor = "examples/door_opening/door.mmca";

std::string chain(const std::string& term, const std::string& op, int n) {
  std::string s = term;
  for (int i = 1; i < n; ++i) s.append(" ").append(op).append(" ").append(term);
  return s;
}

}  // namespace

TEST_CASE("outputs: a device is written in place, other non-regular targets refused",
          "[harden][output]") {
  struct stat before {};
  REQUIRE(::stat("/dev/zero", &before) == 0);
  CHECK(shell(kMmca + " compile " + kDoor + " -o /dev/zero > /dev/null 2>&1") == 0);
  struct stat after {};
  REQUIRE(::stat("/dev/zero", &after) == 0);
  CHECK(S_ISCHR(after.st_mode));
  CHECK(after.st_rdev == before.st_rdev);
  // A full device: its error is reported, exit 2, and it stays a device.
  CHECK(shell(kMmca + " compile " + kDoor + " -o /dev/full > /dev/null 2>&1") == 2);
  REQUIRE(::stat("/dev/full", &after) == 0);
  CHECK(S_ISCHR(after.st_mode));
  // The library call: a directory is refused, a missing directory named as such.
  const fs::path dir = ::test::scratch("harden_output");
  CHECK_THROWS_WITH(ir::write_output_file(dir.string(), "x"), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(ir::write_output_file((dir / "nope" / "x.json").string(), "x"),
                    Catch::Contains("does not exist"));
  CHECK_THROWS_AS(ir::write_output_file("", "x"), ir::OutputError);
  // A FIFO is written in place (a reader drains it), never replaced by a regular file.
  const fs::path fifo = dir / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string got;
  std::thread reader([&] { got = ::test::read_file(fifo); });
  ir::write_output_file(fifo.string(), "through the pipe");
  reader.join();
  CHECK(got == "through the pipe");
  struct stat st {};
  REQUIRE(::stat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  // A regular file is replaced whole, and no temporary file is left beside it.
  ir::write_output_file((dir / "a.txt").string(), "one");
  ir::write_output_file((dir / "a.txt").string(), "two");
  CHECK(::test::read_file(dir / "a.txt") == "two");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  CHECK(entries == 2);  // pipe, a.txt
}

TEST_CASE("stdout: a write error is exit 2, never a silent success", "[harden][stdout]") {
  CHECK(shell(kMmca + " check --format sarif " + kDoor + " > /dev/full 2>/dev/null") == 2);
  CHECK(shell(kMmca + " check --format json " + kDoor + " > /dev/full 2>/dev/null") == 2);
  CHECK(shell(kMmca + " help > /dev/full 2>/dev/null") == 2);
  CHECK(shell(kMmca + " check --format json " + kDoor + " > /dev/null 2>&1") == 0);
}

TEST_CASE("signals: SIGTERM and SIGINT exit 143 and 130 and leave no temporary file",
          "[harden][signal]") {
  const fs::path dir = ::test::scratch("harden_signal");
  // A FIFO without a reader blocks the writer in open(), so the command cannot end before the
  // signal; the signal is sent once mmca runs with its handlers installed (the first thing main
  // does).
  const fs::path fifo = dir / "out.ir.json";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  for (int sig : {SIGTERM, SIGINT}) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      const std::string spec = (::test::source_dir() / kDoor).string();
      ::execl(MMCA_EXE, "mmca", "compile", spec.c_str(), "-o", fifo.c_str(), "--format", "json",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    REQUIRE(mmca::test::wait_for([&] {
      return mmca::test::runs_with_handlers(pid, MMCA_EXE, {SIGINT, SIGTERM});
    }));
    ::kill(pid, sig);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 128 + sig);
  }
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  CHECK(entries == 1);  // the FIFO only
  // The temporary file of a write in flight is registered and removed by the handler's call.
  const fs::path big = dir / "big.txt";
  std::thread writer([&] {
    try {
      ir::write_output_file(big.string(), std::string(std::size_t{1} << 24, 'x'));
    } catch (...) {
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ir::remove_temp_files_on_signal();
  writer.join();
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

// The guard of the spec's one event.
const ir::Expr& guard_of(const ir::Program& p) {
  return *p.nodes.at(0).events.at(0).guard;
}

TEST_CASE("long operator chains are one level: 30000 terms compile flat", "[harden][chain]") {
  // x - x + x - ...: one n-ary + whose odd terms are neg; 30000 comparisons: one AND.
  std::string sum = "x";
  for (int i = 1; i < 30000; ++i) sum += i % 2 ? " - x" : " + x";
  for (const std::string& guard :
       {sum + " > 0 m", chain("x > 0 m", "AND", 30000), chain("x < 0 m", "OR", 30000),
        chain("(x / 1 m)", "*", 30000) + " > 0"}) {
    const auto r = compile(spec_with("  VAR x : m;\n  EVENT Done WHEN " + guard + ";\n"));
    INFO(all_messages(r));
    REQUIRE(r.program);
    const ir::Expr& g = guard_of(*r.program);
    CHECK(ir::expr_depth(g) <= 5);
    const ir::Expr& chain_node = g.op == ir::Op::And || g.op == ir::Op::Or ? g : g.args.at(0);
    CHECK(chain_node.args.size() == 30000);
    CHECK(ir::program_from_json(ir::to_json(*r.program)) == *r.program);
    // the guard's value against the tree walk of test_util.hpp
    for (double x : {-0.5, 0.0, 0.25}) {
      const std::vector<double> at{x};
      CHECK(ir::CompiledExpr(g).eval({at, {}}) == ::test::eval(g, at));
    }
  }
  // The sum's value at x = 0.25: 0.25 - 0.25 + 0.25 ... (30000 terms) = 0: the guard is false.
  const auto r = compile(spec_with("  VAR x : m;\n  EVENT Done WHEN " + sum + " > 0 m;\n"));
  REQUIRE(r.program);
  CHECK(ir::CompiledExpr(guard_of(*r.program)).eval({std::vector<double>{0.25}, {}}) == 0.0);
  // Products multiply units: 30000 factors of m are an exponent error, not a crash.
  const auto units =
      compile(spec_with("  VAR x : m;\n  EVENT Done WHEN " + chain("x", "*", 30000) + " > 0;\n"));
  CHECK(has_message(units, "E0606", "powers beyond 32"));
}

TEST_CASE("depth is still bounded: deep nesting and long divisions are E0205", "[harden][chain]") {
  // each / nests the product so far: 300 of them are 300 levels
  const auto div =
      compile(spec_with("  VAR x : 1;\n  EVENT Done WHEN " + chain("x", "/", 300) + " > 0;\n"));
  CHECK(has_message(div, "E0205", "nested more than 200 levels"));
  CHECK(div.diagnostics.size() < 5);
  // 150 divisions: within the limit, and the IR reader accepts what the compiler wrote
  const auto ok =
      compile(spec_with("  VAR x : 1;\n  EVENT Done WHEN " + chain("x", "/", 150) + " > 0;\n"));
  INFO(all_messages(ok));
  REQUIRE(ok.program);
  CHECK(ir::program_from_json(ir::to_json(*ok.program)) == *ok.program);
  // Nested differences: two levels each, in the source (parenthesis, chain) and in the IR (+,
  // neg). 90 fit; 130 are refused by the parser.
  auto nested = [](int levels) {
    std::string e = "x";
    for (int i = 0; i < levels; ++i) e.insert(0, "(1 - ").push_back(')');
    return compile(spec_with("  VAR x : 1;\n  EVENT Done WHEN " + e + " > 0;\n"));
  };
  const auto fits = nested(90);
  INFO(all_messages(fits));
  REQUIRE(fits.program);
  CHECK(ir::expr_depth(guard_of(*fits.program)) == 90 * 2 + 2);
  CHECK(has_message(nested(130), "E0205", "nested more than 200 levels"));
}

TEST_CASE("the IR is linear in the length of a chain", "[harden][chain]") {
  auto ir_bytes = [](int n) {
    std::string sum = "0.001 * x";
    for (int i = 1; i < n; ++i) sum += i % 2 ? " - 0.001 * x" : " + 0.001 * x";
    const auto r = compile(spec_with("  VAR x : m;\n  EVENT Done WHEN " + sum + " > 0 m;\n"));
    REQUIRE(r.program);
    return static_cast<double>(ir::to_json(*r.program).dump(2).size());
  };
  const double s100 = ir_bytes(100), s1k = ir_bytes(1000), s10k = ir_bytes(10000);
  // bytes per added term: the same from 100 to 1000 as from 1000 to 10000 (quadratic growth
  // would make the second ten times the first)
  const double first = (s1k - s100) / 900, second = (s10k - s1k) / 9000;
  INFO("bytes per term: " << first << " then " << second);
  CHECK(second == Approx(first).epsilon(0.05));
}

TEST_CASE("unit exponents beyond 32 are errors wherever units combine", "[harden][units]") {
  // In a unit as written: 5 x m^8 = m^40; 32 x m^8 = m^256 once wrapped to dimensionless.
  for (int n : {5, 32}) {
    std::string unit = "m^8";
    for (int i = 1; i < n; ++i) unit += "*m^8";
    const auto r = compile(spec_with("  VAR x : m;\n  EVENT Done WHEN x > 1 " + unit + ";\n"));
    INFO(all_messages(r));
    CHECK(has_message(r, "E0606", "powers beyond 32"));
  }
  // In expressions: a product and a power of powers.
  const auto prod =
      compile(spec_with("  VAR x : m;\n  EVENT Done WHEN " + chain("x^8", "*", 5) + " > 0;\n"));
  CHECK(has_message(prod, "E0606", "powers beyond 32"));
  const auto pow = compile(spec_with("  VAR x : m;\n  EVENT Done WHEN (x^32)^32 > 0;\n"));
  CHECK(has_message(pow, "E0606", "powers beyond 32"));
  // x ^ 33: the message says what is wrong (an integer beyond 32, not "non-integer").
  const auto big = compile(spec_with("  VAR x : m;\n  EVENT Done WHEN x ^ 33 > 0;\n"));
  CHECK(has_message(big, "E0606", "an integer beyond 32"));
}

TEST_CASE("rates the engine cannot represent are refused at check and in the IR",
          "[harden][rate]") {
  for (const std::string rate : {"1e-10 Hz", "1e9 Hz", "0 Hz"}) {
    const auto r = compile(spec_with("  EVENT Done;\n", "  CHANNEL q[1] : m RATE " + rate + ";\n"));
    CHECK(has_message(r, "E0505", "the runtime runs rates from 0.001 to 100000 Hz"));
  }
  const auto ok = compile(spec_with("  EVENT Done;\n"));
  REQUIRE(ok.program);
  auto j = ir::to_json(*ok.program);
  j["interface"]["channels"][0]["rate_hz"] = 1e-300;
  CHECK_THROWS_WITH(ir::program_from_json(j), Catch::Contains("/interface/channels/0/rate_hz"));
}

TEST_CASE("numbers that overflow in SI are errors with their location", "[harden][finite]") {
  const auto r = compile(spec_with("  PARAM P : 1/mm = 1e308;\n  EVENT Done;\n"));
  INFO(all_messages(r));
  CHECK(has_message(r, "E0505", "not representable"));
  REQUIRE(!r.diagnostics.empty());
  CHECK(r.diagnostics[0].range.valid());
  const auto lit = compile(spec_with("  VAR x : 1/m;\n  EVENT Done WHEN x > 1e308 1/mm;\n"));
  CHECK(has_message(lit, "E0505", "not representable"));
}

TEST_CASE("the IR reader applies the compiler's rules", "[harden][ir]") {
  const auto ok = compiler::compile_file(
      (::test::source_dir() / "examples/door_opening/door_verified.mmca").string(), opts());
  INFO(all_messages(ok));
  REQUIRE(ok.program);
  const nlohmann::json good = ir::to_json(*ok.program);
  CHECK_NOTHROW(ir::program_from_json(good));
  auto broken = [&](auto edit, const std::string& fragment) {
    nlohmann::json j = good;
    edit(j);
    CHECK_THROWS_WITH(ir::program_from_json(j), Catch::Contains(fragment));
  };
  broken([](auto& j) { j["verify"]["horizon_s"] = -1.0; }, "the horizon must be positive");
  broken(
      [](auto& j) {
        j["variables"][0]["range"] = {{"lo", 1.0}, {"hi", 0.0}};
      },
      "inverted range");
  broken([](auto& j) { j["interface"]["channels"].push_back(j["interface"]["channels"][0]); },
         "twice");
  broken(
      [](auto& j) {
        auto& n = j["nodes"][0];
        n["transitions"].push_back(n["transitions"][0]);
      },
      "a second transition for one event");
  broken(
      [](auto& j) {
        for (auto& n : j["nodes"])
          for (auto& e : n["events"])
            if (!e["guard"].is_null()) {
              e["guard"] = {{"op", "in_node"}, {"index", 0}, {"boolean", true}};
              return;
            }
        FAIL("the sample has no guard");
      },
      "in_node belongs to VERIFY");
  broken(
      [](auto& j) {
        for (auto& n : j["nodes"])
          for (auto& e : n["events"])
            if (!e["guard"].is_null()) {
              e["guard"] = {{"op", "const"}, {"value", 1.0}};
              return;
            }
      },
      "a condition expected");
  broken(
      [](auto& j) {
        j["nodes"][0]["events"].push_back({{"name", "Extra"}, {"guard", nullptr}});
      },
      "not its type's events");
  // Duplicate keys in the text: refused, never "last wins".
  const fs::path dir = ::test::scratch("harden_ir");
  std::string text = good.dump();
  text.insert(1, "\"initial_node\": 5, ");
  ::test::write_file(dir / "dup.ir.json", text);
  CHECK_THROWS_WITH(ir::read_ir_file((dir / "dup.ir.json").string()),
                    Catch::Contains("duplicate key 'initial_node'"));
}

TEST_CASE("messages say what is wrong", "[harden][messages]") {
  const fs::path dir = ::test::scratch("harden_messages");
  // IMPORT of a device or a directory is not "no such file".
  for (const std::string& target : {std::string("/dev/zero"), dir.string()}) {
    const auto r = compile("IMPORT \"" + target + "\";\n");
    INFO(all_messages(r));
    CHECK((has_message(r, "E0302", "not a regular file") ||
           has_message(r, "E0302", "is a directory")));
  }
  // A spec that is a device is an I/O error (exit 2).
  CHECK(shell(kMmca + " check /dev/zero > /dev/null 2>&1") == 2);
  // An IR error names the file once.
  ::test::write_file(dir / "bad.ir.json", "{\"schema_version\": 1}");
  const auto run = ::test::run_mmca("run '" + (dir / "bad.ir.json").string() + "'");
  const std::string name = (dir / "bad.ir.json").string();
  const auto first = run.err.find(name);
  REQUIRE(first != std::string::npos);
  CHECK(run.err.find(name, first + 1) == std::string::npos);
  // A long line is clipped around the caret in the echo.
  std::string line = "INITNODE = A;" + std::string(100000, ' ') + "@";
  ::test::write_file(dir / "long.mmca", line + "\n");
  const auto clipped = ::test::run_mmca("check '" + (dir / "long.mmca").string() + "'");
  CHECK(clipped.exit_code == 1);
  CHECK(clipped.err.size() < 4000);
  CHECK(clipped.err.find("...") != std::string::npos);
}
