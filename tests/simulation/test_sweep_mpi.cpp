// Sweeps under MPI: a rank that fails reports to rank 0 instead of leaving it waiting in the
// gather, and the compact records another rank sends decode to the very fields of the JSON
// records (the oracle is the JSON path: the record the threaded run writes).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/mpi.hpp"
#include "mmca/simulation/sweep.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::run_mmca;
using simulation::test::slurp;
using simulation::test::TempDir;

namespace {
// Every key of `part` is in `whole` with an equal value (objects key by key, arrays element by
// element): the decoded fields are a part of the record, bit for bit.
void check_part_of(const nlohmann::json& part, const nlohmann::json& whole,
                   const std::string& where) {
  INFO(where);
  REQUIRE(part.type() == whole.type());
  if (part.is_object()) {
    for (const auto& [k, v] : part.items()) {
      REQUIRE(whole.contains(k));
      std::string at = where;
      at += '.';
      at += k;
      check_part_of(v, whole[k], at);
    }
  } else if (part.is_array()) {
    REQUIRE(part.size() == whole.size());
    for (std::size_t i = 0; i < part.size(); ++i) {
      std::string at = where;
      at += '[';
      at += std::to_string(i);
      at += ']';
      check_part_of(part[i], whole[i], at);
    }
  } else {
    CHECK(part == whole);
  }
}

// The oscillator with an INT parameter nothing reads: an axis Swing.Tries=0:1:3 passes the
// axis check (both ends are integers) but its middle point 0.5 does not, so with two ranks
// only rank 1 (index 1) meets the bad value; a second axis of 2 steps puts it on both ranks.
std::string int_spec(const TempDir& dir, int most = 10) {
  std::ifstream in(std::string(MMCA_SOURCE_DIR) + "/examples/simulation/oscillator.mmca");
  std::string text, line;
  while (std::getline(in, line)) {
    text += line + "\n";
    if (line.find("PARAM Limit") != std::string::npos)
      text += "  PARAM Tries : INT IN [0, " + std::to_string(most) + "] = 1;\n";
  }
  std::string path = dir / "tries.mmca";
  std::ofstream(path) << text;
  return path;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

bool have_mpirun() {
  if (std::system("command -v mpirun >/dev/null 2>&1") == 0) return true;
  WARN("mpirun not found: MPI part skipped");
  return false;
}

const char* const kMpirun =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
    "OMPI_MCA_rmaps_base_oversubscribe=1 timeout -k 5 90 mpirun -np 2 --oversubscribe";
}  // namespace

TEST_CASE("compact records: every decoded field equals the JSON record's",
          "[simulation][sweep][mpi]") {
  const std::string spec = std::string(MMCA_SOURCE_DIR) + "/examples/simulation/oscillator.mmca";
  auto c = compiler::compile_file(spec);
  REQUIRE(c.program);
  const ir::Program& p = *c.program;
  SweepOptions so;
  so.sim.horizon_s = 30.0;
  // C < 0 spirals out through |x| = 5 (SAFE "bounded" violated, at a time) and on to Limit
  const std::vector<Axis> axes = {parse_axis(p, "Swing.C=-0.3:1:5"),
                                  parse_axis(p, "Swing.K=0.5:4:4")};
  const SweepRunner runner(spec, {}, p, axes, so);
  const auto points = sample(axes, Sampling::Grid, 0);
  const nlohmann::json records = runner.run(points);
  std::vector<DecodedRun> decoded;
  decode_runs(axes, runner.run_encoded(points, 0, 1), decoded);
  REQUIRE(decoded.size() == records.size());
  std::size_t violated = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& f = decoded[i].fields;
    for (const char* key : {"index", "point", "class", "path", "safe", "reach"})
      CHECK(f.contains(key));
    CHECK(f.size() == 6);
    check_part_of(f, records[i], "run " + std::to_string(i));
    for (const auto& s : records[i]["safe"]) {
      if (s["violated_at"].is_null()) continue;
      ++violated;
      CHECK(s["violated_at"].is_number());
    }
  }
  CHECK(violated >= 4);  // the C < 0 column: the decoded times were compared above
}

TEST_CASE("sweep under mpirun: a rank that fails reports on rank 0 and ends the run",
          "[simulation][sweep][mpi]") {
  if (!have_mpirun()) return;
  TempDir dir;
  const std::string spec = int_spec(dir);
  const std::string base =
      "sweep '" + spec + "' -q --axis Swing.Tries=0:1:3 -o '" + dir / "out.json" + "'";
  const std::string reason = "Swing.Tries is an INT parameter: 0.500000";
  // the threaded run: its error and exit status are what the ranks must give
  const auto threads = run_mmca(dir, base + " --jobs 2");
  CHECK(threads.exit_code == 2);
  CHECK(threads.err.find(reason) != std::string::npos);
  SECTION("only rank 1 meets the bad point: rank 0 prints its error and exits 2") {
    const auto r = run_mmca(dir, base, kMpirun);
    INFO(r.err);
    CHECK(r.exit_code == 2);  // 124: the timeout, i.e. a rank hung
    CHECK(count(r.err, "[rank 1] mmca sweep: error: " + reason) == 1);
    CHECK(count(r.err, reason) == 1);
  }
  SECTION("both ranks have it: the one error once") {
    // each rank's second point is bad (indices 2 and 3): a rank meets its own, or stops on the
    // other's failure notice before it. Either the error is rank 0's (rank 1's, the same text,
    // is not repeated) or rank 0 was stopped: then it says so, and the error is rank 1's.
    const auto r = run_mmca(dir, base + " --axis x=0.5:1.5:2", kMpirun);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(count(r.err, "mmca sweep: error: " + reason) == 1);
    CHECK(count(r.err, "[rank 1] mmca sweep: error: " + reason) ==
          count(r.err, "mmca sweep: note: rank 0 stopped after 1 of its 3 runs"));
    CHECK(count(r.err, "[rank 0]") == 0);
  }
  SECTION("the spec is on rank 0's file system only: rank 1's error, exit 2") {
    // each rank reads only_<rank>.mmca, as on cluster nodes without a shared file system
    std::filesystem::copy_file(spec, dir / "only_0.mmca");
    std::ofstream(dir / "rank.sh") << "exec '" << MMCA_EXE
                                   << "' sweep only_$OMPI_COMM_WORLD_RANK.mmca -q "
                                      "--axis Swing.Tries=0:2:3\n";
    const std::string cmd = "cd '" + dir.path.string() + "' && " + kMpirun + " sh rank.sh > '" +
                            dir / "out" + "' 2> '" + dir / "err" + "'";
    const int status = std::system(cmd.c_str());
    const std::string err = slurp(dir / "err");
    INFO(err);
    CHECK((WIFEXITED(status) ? WEXITSTATUS(status) : -1) == 2);
    CHECK(count(err, "[rank 1] mmca sweep: error: cannot open 'only_1.mmca': no such file") == 1);
  }
  SECTION("a spec that does not compile on any rank: its diagnostics once, exit 1") {
    const std::string bad = dir / "bad.mmca";
    std::ofstream(bad) << "garbage\n";
    const auto r = run_mmca(dir, "sweep '" + bad + "' -q", kMpirun);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(count(r.err, "E0201") == 1);
    CHECK(count(r.err, "[rank") == 0);
  }
  CHECK(!std::filesystem::exists(dir / "out.json"));
}

TEST_CASE("sweep: an INT parameter axis of 101 whole values runs every point",
          "[simulation][sweep]") {
  // Swing.Tries=0:100:101: every point a whole number (the old grid gave 7.000000000000001 at
  // point 7 and 8 of the 101 runs failed "is an INT parameter").
  TempDir dir;
  const std::string spec = int_spec(dir, 100);
  const auto r = run_mmca(dir, "sweep '" + spec + "' -q --jobs 2 --axis Swing.Tries=0:100:101 " +
                                   "--horizon 1 --format json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  REQUIRE(doc["runs"].size() == 101);
  for (std::size_t i = 0; i < 101; ++i)
    CHECK(doc["runs"][i]["point"]["Swing.Tries"].get<double>() == static_cast<double>(i));
}

TEST_CASE("sweep --rank-times: a timing file that cannot be written costs no output",
          "[simulation][sweep][mpi]") {
  // Written after the sweep's output: an unwritable PREFIX is a warning on stderr, the output
  // is written and the exit status is the sweep's (before, rank 0 exited 2 and wrote nothing).
  TempDir dir;
  const std::string spec = int_spec(dir);
  const std::string args = "sweep '" + spec + "' -q --axis Swing.Tries=0:2:3 -o '" +
                           dir / "out.json" + "' --rank-times '" + dir / "no/such/dir/t" + "'";
  const std::string warning = "mmca sweep: warning: --rank-times: ";
  std::vector<std::string> launchers = {""};
  if (have_mpirun()) launchers.emplace_back(kMpirun);
  for (const auto& launcher : launchers) {
    INFO((launcher.empty() ? "one process" : "mpirun -np 2"));
    std::filesystem::remove(dir / "out.json");
    const auto r = run_mmca(dir, args, launcher);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(count(r.err, warning) == (launcher.empty() ? 1 : 2));  // each rank its own file
    REQUIRE(std::filesystem::exists(dir / "out.json"));
    CHECK(nlohmann::json::parse(slurp(dir / "out.json"))["runs"].size() == 3);
  }
}

// The runs rank 0 made before it stopped, from its note ("rank 0 stopped after D of its N
// runs"); -1 without the note.
long runs_before_stop(const std::string& err, long share) {
  const std::string head = "mmca sweep: note: rank 0 stopped after ";
  const auto at = err.find(head);
  if (at == std::string::npos) return -1;
  const long done = std::stol(err.substr(at + head.size()));
  const std::string tail = " of its " + std::to_string(share) + " runs: another rank failed";
  return err.find(tail, at) == std::string::npos ? -1 : done;
}

TEST_CASE("sweep under mpirun: a rank that fails at once cuts the other rank's long share",
          "[simulation][sweep][mpi]") {
  if (!have_mpirun()) return;
  TempDir dir;
  const std::string spec = int_spec(dir, 128);
  // Tries = 0, 0.5, 1, ..., 128: rank 0 has the 129 whole values, each a long run (C = 0, an
  // undamped swing to a horizon of 5000 s: ~65 ms, 8 s for the share), and rank 1 fails at its
  // first point (0.5) before any run. The grid's point k is 128·k/256 (sampling's grid_point):
  // every even point is a whole number.
  const std::string args = "sweep '" + spec + "' -q --axis Swing.Tries=0:128:257 " +
                           "--axis Swing.C=0:0:1 --horizon 5000 -o '" + dir / "out.json" + "'";
  const std::string reason = "Swing.Tries is an INT parameter: 0.500000";
  const auto threads = run_mmca(dir, args + " --jobs 2");
  REQUIRE(threads.exit_code == 2);
  REQUIRE(count(threads.err, reason) == 1);
  for (const int jobs : {1, 2}) {
    INFO("--jobs " << jobs);
    const auto r = run_mmca(dir, args + " --jobs " + std::to_string(jobs), kMpirun);
    INFO(r.err);
    CHECK(r.exit_code == threads.exit_code);
    CHECK(count(r.err, "[rank 1] mmca sweep: error: " + reason) == 1);
    CHECK(count(r.err, reason) == 1);
    // rank 0 heard rank 1's notice between its runs and took no more points: without the
    // notice it would have run all 129 before the gather (the count, not the time, is tested)
    const long done = runs_before_stop(r.err, 129);
    CHECK(done >= 1);   // a rank runs its first point before it listens
    CHECK(done <= 32);  // a quarter of the share: rank 1 fails within its first 2 s
    CHECK(!std::filesystem::exists(dir / "out.json"));
  }
}

// The robot sweep (run.* axes) under mpirun with a bad point on one rank: run.speed 20 m/s is
// outside the simulated base's range (the sim option speed, 1e-6 to 10 m/s), which the run of
// that point refuses, and only rank 1's points (indices 1 and 3) have it. Hidden ([.]): it is
// registered apart with a ctest TIMEOUT of its own, the guard against a hang in the gather
// (tests/simulation/CMakeLists.txt).
TEST_CASE("robot sweep under mpirun: an out-of-range speed on one rank ends the run",
          "[.][simulation][sweep][mpi][robot]") {
  if (!have_mpirun()) return;
  TempDir dir;
  const std::string args =
      "sweep examples/stay/stay.mmca -q --axis run.estimator=none,kalman "
      "--axis run.speed=0.2:20:2 -o '" +
      dir / "out.json" + "'";
  // the sim option's range (robots/sim: speed 1e-6 to 10 m/s) in the reason
  const std::string range = "speed=20: 20 is outside [1e-06, 10]";
  const auto threads = run_mmca(dir, args + " --jobs 2");
  INFO(threads.err);
  REQUIRE(threads.exit_code != 0);
  // the threaded run's one error line: what rank 1 reports under mpirun
  const auto line_end = threads.err.find('\n');
  const std::string error = threads.err.substr(0, line_end);
  REQUIRE(error.rfind("mmca sweep: error: ", 0) == 0);
  CHECK(error.find(range) != std::string::npos);
  CHECK(count(threads.err, "mmca sweep: error: ") == 1);
  const auto r = run_mmca(dir, args, kMpirun);  // timeout: a hang fails, run by name too
  INFO(r.err);
  CHECK(r.exit_code == threads.exit_code);  // 124: the timeout, i.e. a rank hung
  CHECK(count(r.err, "[rank 1] " + error + "\n") == 1);
  CHECK(count(r.err, "mmca sweep: error: ") == 1);
  // Rank 0 (indices 0 and 2) stops after its first run when rank 1's notice has arrived by
  // then, else it runs both and says nothing: which one is timing (a share of 2), so the note
  // is asserted at most once and, when there, with these counts (a rank runs its first point
  // before it listens: never "0 of").
  CHECK(count(r.err, "mmca sweep: note: rank 0 stopped after ") ==
        count(r.err,
              "mmca sweep: note: rank 0 stopped after 1 of its 2 runs: another rank "
              "failed\n"));
  CHECK(count(r.err, "mmca sweep: note: ") <= 1);
  CHECK(!std::filesystem::exists(dir / "out.json"));
}

// Each rank runs `mmca sweep only_<rank>.ir.json` (no shared file system: every node has its
// own file, or none) and writes its exit status to status_<rank>.
struct RankRun {
  int status = -1;  // mpirun's
  std::string err;
  std::vector<int> ranks;  // each rank's own exit status (-1: none written)
};

RankRun sweep_per_rank(const TempDir& dir) {
  // an initial-value axis: a parameter axis recompiles the spec's source, which an IR lacks
  std::ofstream(dir / "rank.sh") << "'" << MMCA_EXE
                                 << "' sweep only_$OMPI_COMM_WORLD_RANK.ir.json -q "
                                    "--axis x=0.5:1.5:2\n"
                                    "s=$?; echo $s > status_$OMPI_COMM_WORLD_RANK; exit $s\n";
  const std::string cmd = "cd '" + dir.path.string() + "' && " + kMpirun + " sh rank.sh < " +
                          "/dev/null > '" + dir / "out" + "' 2> '" + dir / "err" + "'";
  const int status = std::system(cmd.c_str());
  RankRun r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(dir / "err");
  for (int rank = 0; rank < 2; ++rank) {
    std::ifstream in(dir / ("status_" + std::to_string(rank)));
    int s = -1;
    in >> s;
    r.ranks.push_back(in ? s : -1);
  }
  return r;
}

TEST_CASE("sweep under mpirun: a corrupt IR on one rank and a missing spec on another",
          "[simulation][sweep][mpi]") {
  if (!have_mpirun()) return;
  TempDir dir;
  // a compiled IR that the reader refuses (IrFormatError, thrown by compile_spec)
  const std::string corrupt = "{\"not\": \"an IR\"}\n";
  const std::string reason = "(document root): missing 'schema_version'";
  std::ofstream(dir / "bad.ir.json") << corrupt;
  const auto threads = run_mmca(dir, "sweep '" + dir / "bad.ir.json" + "' -q --jobs 2");
  CHECK(threads.exit_code == 1);  // the driver's status for an exception: what the ranks give
  CHECK(count(threads.err, reason) == 1);
  SECTION("rank 0 reads a corrupt IR, rank 1 has no spec: one report from rank 0, exit 1") {
    std::ofstream(dir / "only_0.ir.json") << corrupt;
    const auto r = sweep_per_rank(dir);
    INFO(r.err);
    CHECK(r.status == 1);  // 124: the timeout, i.e. the ranks hung in different collectives
    CHECK(r.ranks == std::vector<int>{1, 0});
    CHECK(count(r.err, "mmca sweep: error: only_0.ir.json: " + reason) == 1);
    CHECK(count(r.err, "[rank 0]") == 0);
    CHECK(count(r.err, "[rank 1] mmca sweep: error: cannot open 'only_1.ir.json': no such file") ==
          1);
  }
  SECTION("only rank 1 reads a corrupt IR: rank 0 runs its share and reports rank 1's error") {
    const std::string good = dir / "only_0.ir.json";
    const auto compiled =
        run_mmca(dir, "compile '" + std::string(MMCA_SOURCE_DIR) +
                          "/examples/simulation/oscillator.mmca' -o '" + good + "'");
    REQUIRE(compiled.exit_code == 0);
    std::ofstream(dir / "only_1.ir.json") << corrupt;
    const auto r = sweep_per_rank(dir);
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK(r.ranks == std::vector<int>{1, 0});
    CHECK(count(r.err, "[rank 1] mmca sweep: error: only_1.ir.json: " + reason) == 1);
    CHECK(count(r.err, reason) == 1);
  }
  SECTION("every rank reads the same corrupt IR: the error once, without a rank") {
    const auto r = run_mmca(dir, "sweep '" + dir / "bad.ir.json" + "' -q", kMpirun);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(count(r.err, reason) == 1);
    CHECK(count(r.err, "[rank") == 0);
  }
}

TEST_CASE("sweep under mpirun: a rank bound to fewer CPUs than --jobs is warned about",
          "[simulation][sweep][mpi]") {
  if (!have_mpirun()) return;
  TempDir dir;
  const std::string args =
      "sweep examples/simulation/oscillator.mmca -q --axis Swing.C=0.2:0.3:2 --jobs 2 -o '" +
      dir / "out.json" + "'";
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout -k 5 90 mpirun -np 1 ";
  const std::string warning = "mmca sweep: warning: --jobs 2 but this rank may run on 1 CPU";
  const auto bound = run_mmca(dir, args, mpirun + "--bind-to core");
  INFO(bound.err);
  CHECK(bound.exit_code == 0);
  CHECK(bound.err.find(warning) != std::string::npos);
  // the same run without the binding, or without mpirun, says nothing of it
  if (std::thread::hardware_concurrency() >= 2) {
    const auto free = run_mmca(dir, args, mpirun + "--bind-to none");
    CHECK(free.exit_code == 0);
    CHECK(free.err.find("warning") == std::string::npos);
  }
  const auto plain = run_mmca(dir, args, "taskset -c 0");
  CHECK(plain.exit_code == 0);
  CHECK(plain.err.find("warning") == std::string::npos);
}
