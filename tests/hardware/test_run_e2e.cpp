// End to end with the `mmca` executable: keygen, verify --certificate, hw-server, run --backend
// net; the loopback trace against the in-process one, verified-only execution, a killed client.
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <csignal>  // kill, SIGKILL, SIGTERM (POSIX, through glibc's signal.h)
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "support.hpp"
#include "wait_for.hpp"

using namespace mmca::hardware;
using namespace std::chrono_literals;

namespace {
struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

Result run_mmca(const std::string& args, const std::filesystem::path& dir) {
  const auto err = dir / "cmd.err";
  const std::string cmd =
      std::string("cd ") + MMCA_SOURCE_DIR + " && " + MMCA_EXE + " " + args + " 2>" + err.string();
  auto [code, out] = mmca::test::run_command(cmd);
  return {code, std::move(out), test::slurp(err)};
}

/// A `mmca hw-server` child; killed (SIGTERM) and reaped on destruction.
struct ServerProcess {
  int pid = -1;
  std::string endpoint;
  std::filesystem::path log;
  ServerProcess(const std::filesystem::path& dir, const std::string& extra) {
    log = dir / "server.err";
    pid = test::spawn_shell(
        "exec " + std::string(MMCA_EXE) + " hw-server --keys " + (dir / "keys").string() +
        " --listen 'tcp://127.0.0.1:*' --duration 120 " + extra + " 2>" + log.string());
    REQUIRE(pid > 0);
    endpoint = test::wait_for_endpoint(log);
    REQUIRE_FALSE(endpoint.empty());
  }
  ~ServerProcess() {
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
};

// Every column but the timing ones (latency_us, exec_us: wall-clock measurements).
std::vector<std::string> rows_without_timing(const std::string& csv) {
  std::vector<std::string> rows;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (int k = 0; k < 2; ++k) line = line.substr(0, line.rfind(','));
    rows.push_back(line);
  }
  return rows;
}

bool eventually_log(const std::filesystem::path& log, const std::string& text) {
  return mmca::test::wait_for([&] { return test::slurp(log).find(text) != std::string::npos; },
                              10s);
}

std::filesystem::path setup(const std::string& name) {
  auto dir = test::scratch(name);
  std::filesystem::create_directories(dir / "keys");
  test::write_keys(dir / "keys");
  return dir;
}
}  // namespace

TEST_CASE("e2e: a certified spec on hw-server's sim over CURVE matches the in-process trace",
          "[e2e]") {
  const auto dir = setup("e2e_loopback");
  const std::string cert = (dir / "stay.cert.json").string();
  const Result v = run_mmca("verify examples/stay/stay.mmca --certificate " + cert, dir);
  REQUIRE(v.code == 0);
  CHECK_THAT(v.out, Catch::Contains("wrote certificate"));

  ServerProcess server(dir,
                       "--option scenario=translate --require-certificate --certificate " + cert);
  const Result net =
      run_mmca("run examples/stay/stay.mmca --backend net --connect " + server.endpoint +
                   " --keys " + (dir / "keys").string() + " --certificate " + cert +
                   " --duration 2 --format json --trace " + (dir / "net.csv").string(),
               dir);
  INFO(net.err);
  REQUIRE(net.code == 0);
  const auto j = nlohmann::json::parse(net.out);
  CHECK(j["backend"] == "net");
  CHECK(j["verification"]["unverified"] == false);
  CHECK(j["round_trip"]["count"] == j["cycles"]);
  CHECK(j["round_trip"]["driver"] == "sim");
  CHECK(j["round_trip"]["p50_us"].get<double>() > 0.0);
  CHECK(j["monitors"] == true);

  const Result local = run_mmca(
      "run examples/stay/stay.mmca --scenario translate --duration 2 "
      "--format json --trace " +
          (dir / "sim.csv").string(),
      dir);
  REQUIRE(local.code == 0);
  const auto a = rows_without_timing(test::slurp(dir / "net.csv"));
  const auto b = rows_without_timing(test::slurp(dir / "sim.csv"));
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() > 100);
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("row " << k);
    REQUIRE(a[k] == b[k]);  // tolerance 0: the same doubles, printed with 9 digits
  }
}

TEST_CASE("e2e: an unverified or mismatched program is refused on backend net", "[e2e]") {
  const auto dir = setup("e2e_refuse");
  const std::string keys = " --keys " + (dir / "keys").string();
  ServerProcess server(dir, "--require-certificate");
  const std::string base = "run examples/stay/stay.mmca --backend net --connect " +
                           server.endpoint + keys + " --duration 0.2";

  Result r = run_mmca(base, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("runs only verified programs"));

  // A certificate of another spec does not match this IR.
  const std::string door_cert = (dir / "door.cert.json").string();
  REQUIRE(run_mmca("verify examples/door_opening/door.mmca --certificate " + door_cert, dir).code ==
          0);
  r = run_mmca(base + " --certificate " + door_cert, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("re-run mmca verify"));

  // --allow-unverified passes the client's check, is printed, and this server still refuses.
  r = run_mmca(base + " --allow-unverified", dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("UNVERIFIED") && Catch::Contains("certificate is required"));

  // No key directory: a usage error before any connection (a session is never unauthenticated).
  r = run_mmca("run examples/stay/stay.mmca --backend net --connect " + server.endpoint +
                   " --allow-unverified --duration 0.2",
               dir);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Catch::Contains("--backend net needs --keys DIR"));

  // The sim backend needs none.
  CHECK(run_mmca("run examples/stay/stay.mmca --duration 0.2", dir).code == 0);
}

TEST_CASE("e2e: --allow-unverified is recorded in the summary and the trace", "[e2e]") {
  const auto dir = setup("e2e_unverified");
  ServerProcess server(dir, "");
  const Result r = run_mmca("run examples/stay/stay.mmca --backend net --connect " +
                                server.endpoint + " --keys " + (dir / "keys").string() +
                                " --allow-unverified --duration 0.3 --format json --trace " +
                                (dir / "t.csv").string(),
                            dir);
  REQUIRE(r.code == 0);
  CHECK(nlohmann::json::parse(r.out)["verification"]["unverified"] == true);
  CHECK_THAT(test::slurp(dir / "t.csv"), Catch::StartsWith("# UNVERIFIED program"));
}

TEST_CASE("e2e: killing the client makes hw-server hold within its watchdog window", "[e2e]") {
  const auto dir = setup("e2e_kill_client");
  ServerProcess server(dir, "--watchdog 20");  // 20 cycles of the client's 100 Hz: 200 ms
  const int client = test::spawn_shell(
      std::string("cd ") + MMCA_SOURCE_DIR + " && exec " + MMCA_EXE +
      " run examples/stay/stay.mmca --backend net --realtime --duration 60 --allow-unverified "
      "--connect " +
      server.endpoint + " --keys " + (dir / "keys").string() + " >/dev/null 2>&1");
  REQUIRE(client > 0);
  REQUIRE(eventually_log(server.log, "driver activated"));
  std::this_thread::sleep_for(300ms);
  ::kill(client, SIGKILL);
  int status = 0;
  ::waitpid(client, &status, 0);
  const auto t0 = std::chrono::steady_clock::now();
  bool held = false;
  while (!held && std::chrono::steady_clock::now() - t0 < 3s) {
    held = test::slurp(server.log).find("watchdog: no valid command for 20 cycles") !=
           std::string::npos;
    std::this_thread::sleep_for(2ms);
  }
  REQUIRE(held);
  CHECK(std::chrono::steady_clock::now() - t0 < 200ms + 400ms);
}

TEST_CASE("e2e: the certificate's reach bounds are monitored and narrowed ones stop the run",
          "[e2e][monitor]") {
  // One servo node with a contracting model declared in the spec (e' = -Gain e, Gain 2, no
  // invariant; the library's Visual_Servo is a rate interval, whose model run does not move):
  // the model run.
  const auto dir = test::scratch("e2e_bounds");
  const std::string spec = (dir / "servo.mmca").string();
  std::ofstream(spec)
      << "INTERFACE = Puma560_XR4000;\nINITNODE = Approach;\n"
         "BEGIN NAME = Approach; TYPE = Decay;\n"
         "  TRANSITION[End_Position] = End; END\n"
         "PRIMITIVE Decay PARAM Gain : 1/s = 2; VAR ex : m; VAR ey : m; VAR ez : m;\n"
         "  FLOW ex' = -Gain*ex; FLOW ey' = -Gain*ey; FLOW ez' = -Gain*ez;\n"
         "  EVENT End_Position WHEN abs(ex) <= 0.005 AND abs(ey) <= 0.005 AND\n"
         "    abs(ez) <= 0.005; END\n"
         "VERIFY INIT ex IN [-0.3, 0.3]; INIT ey IN [-0.3, 0.3];\n"
         "  INIT ez IN [0.2, 0.5]; HORIZON = 10 s;\n"
         "  SAFE \"bounded\": ez <= 0.6; REACH End WITHIN 10 s; END\n";
  const std::string cert = (dir / "servo.cert.json").string();
  REQUIRE(run_mmca("verify " + spec + " --certificate " + cert, dir).code == 0);
  nlohmann::json c = nlohmann::json::parse(test::slurp(cert));
  REQUIRE(c.contains("reach_bounds"));
  CHECK(c["reach_bounds"]["rate_hz"] == 100.0);
  const std::string base = "run " + spec + " --invariant-monitors --format json --certificate ";

  // The model run (RK4 in the engine) stays inside the zonotope analysis' bounds to the End.
  Result r = run_mmca(base + cert, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["verification"]["bounds_monitored"] == true);
  CHECK(j["verification"]["bounds_horizon_s"] == 10.0);
  CHECK(j["final_node"] == "End");

  // Approach's ez narrowed to [0.3, 0.5]: ez(t) = 0.35 e^{-2t} (the INIT midpoint) leaves it
  // at ln(0.35 / 0.3) / 2 = 0.0771 s: exit 3 naming node, variable and bound.
  for (auto& n : c["reach_bounds"]["nodes"])
    if (n["node"] == "Approach") n["bounds"]["ez"] = {0.3, 0.5};
  const std::string narrow = (dir / "narrow.cert.json").string();
  std::ofstream(narrow) << c.dump();
  r = run_mmca(base + narrow, dir);
  CHECK(r.code == 3);
  CHECK_THAT(r.err, Catch::Contains("monitor_violation") &&
                        Catch::Contains("node Approach left its verified bounds") &&
                        Catch::Contains("ez = 0.29") && Catch::Contains("bound [0.3, 0.5]"));
  j = nlohmann::json::parse(r.out);
  CHECK_THAT(j["fault"]["t"].get<double>(),
             Catch::Matchers::WithinAbs(std::log(0.35 / 0.3) / 2, 0.011));

  // At another rate the bounds prove nothing about the run: not used, and said so.
  r = run_mmca(base + cert + " --rate 50", dir);
  CHECK(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("reach bounds not monitored: proved for 100.000 Hz"));
  CHECK(nlohmann::json::parse(r.out)["verification"]["bounds_monitored"] == false);

  // Bounds naming a node the program lacks: a clear error, nothing run.
  c["reach_bounds"]["nodes"][0]["node"] = "Nowhere";
  const std::string bad = (dir / "bad.cert.json").string();
  std::ofstream(bad) << c.dump();
  r = run_mmca(base + bad, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("no node 'Nowhere'"));
}
