// Sweeps: the samplers against independent references (scipy's unscrambled Sobol points, the
// Latin-hypercube stratification property), the classes of runs with known behaviour, and the
// byte-identical output whatever the number of threads and MPI ranks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "mmca/compiler/compiler.hpp"
#include "mmca/simulation/mpi.hpp"
#include "mmca/simulation/simulator.hpp"
#include "mmca/simulation/sweep.hpp"
#include "models.hpp"

using namespace mmca;
using namespace mmca::simulation;
using simulation::test::run_mmca;
using simulation::test::slurp;
using simulation::test::TempDir;

TEST_CASE("sobol points equal scipy.stats.qmc.Sobol(d=5, scramble=False)", "[simulation][sweep]") {
  // scipy 1.10: qmc.Sobol(d=5, scramble=False).random(16)
  const double ref[16][5] = {{0.0, 0.0, 0.0, 0.0, 0.0},
                             {0.5, 0.5, 0.5, 0.5, 0.5},
                             {0.75, 0.25, 0.25, 0.25, 0.75},
                             {0.25, 0.75, 0.75, 0.75, 0.25},
                             {0.375, 0.375, 0.625, 0.875, 0.375},
                             {0.875, 0.875, 0.125, 0.375, 0.875},
                             {0.625, 0.125, 0.875, 0.625, 0.625},
                             {0.125, 0.625, 0.375, 0.125, 0.125},
                             {0.1875, 0.3125, 0.9375, 0.4375, 0.5625},
                             {0.6875, 0.8125, 0.4375, 0.9375, 0.0625},
                             {0.9375, 0.0625, 0.6875, 0.1875, 0.3125},
                             {0.4375, 0.5625, 0.1875, 0.6875, 0.8125},
                             {0.3125, 0.1875, 0.3125, 0.5625, 0.9375},
                             {0.8125, 0.6875, 0.8125, 0.0625, 0.4375},
                             {0.5625, 0.4375, 0.0625, 0.8125, 0.1875},
                             {0.0625, 0.9375, 0.5625, 0.3125, 0.6875}};
  const auto pts = sobol_points(16, 5);
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 5; ++j)
      CHECK(pts[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] == ref[i][j]);
  // Every 2^k prefix of a (0, m, s)-net in base 2 puts one point in each dyadic interval.
  const auto many = sobol_points(1024, 10);
  for (std::size_t j = 0; j < 10; ++j) {
    std::set<int> cells;
    for (const auto& p : many) cells.insert(static_cast<int>(p[j] * 1024));
    CHECK(cells.size() == 1024);
  }
}

TEST_CASE("latin hypercube: one sample per stratum of every axis, reproducible",
          "[simulation][sweep]") {
  std::vector<Axis> axes(3);
  axes[0] = {"a", 0, "", "", 0.0, 1.0, 2};
  axes[1] = {"b", 1, "", "", -2.0, 2.0, 2};
  axes[2] = {"c", 2, "", "", 10.0, 20.0, 2};
  const auto pts = sample(axes, Sampling::Lhs, 50, 7);
  REQUIRE(pts.size() == 50);
  for (std::size_t a = 0; a < 3; ++a) {
    std::set<int> strata;
    for (const auto& p : pts) {
      const double u = (p[a] - axes[a].lo) / (axes[a].hi - axes[a].lo);
      CHECK(u >= 0.0);
      CHECK(u < 1.0);
      strata.insert(static_cast<int>(u * 50));
    }
    CHECK(strata.size() == 50);
  }
  CHECK(sample(axes, Sampling::Lhs, 50, 7) == pts);
  CHECK(sample(axes, Sampling::Lhs, 50, 8) != pts);
}

TEST_CASE("grid: the product of the axes, last axis fastest", "[simulation][sweep]") {
  std::vector<Axis> axes(2);
  axes[0] = {"a", 0, "", "", 0.0, 1.0, 3};
  axes[1] = {"b", 1, "", "", 5.0, 6.0, 2};
  const auto pts = sample(axes, Sampling::Grid, 0);
  REQUIRE(pts.size() == 6);
  CHECK(pts[0] == std::vector<double>{0.0, 5.0});
  CHECK(pts[1] == std::vector<double>{0.0, 6.0});
  CHECK(pts[2] == std::vector<double>{0.5, 5.0});
  CHECK(pts[5] == std::vector<double>{1.0, 6.0});
}

TEST_CASE("grid: whole-number steps give whole numbers and the ends are exact",
          "[simulation][sweep]") {
  // The oracle for a whole-number step: lo + i·step in integer arithmetic (exact in a double).
  // lo + (i/(n − 1))·(hi − lo) gave 7.000000000000001 at point 7 of 0:100:101 (8 of its 101
  // points off a whole number: an INT parameter axis failed there).
  for (const auto& [lo, step, n] :
       std::vector<std::array<long, 3>>{{0, 1, 101}, {-50, 10, 11}, {3, 7, 300}, {0, 1, 201}}) {
    INFO(lo << ":" << lo + step * (n - 1) << ":" << n);
    std::vector<Axis> axes(1);
    axes[0] = {"a",
               0,
               "",
               "",
               static_cast<double>(lo),
               static_cast<double>(lo + step * (n - 1)),
               static_cast<int>(n)};
    const auto pts = sample(axes, Sampling::Grid, 0);
    REQUIRE(pts.size() == static_cast<std::size_t>(n));
    for (long i = 0; i < n; ++i) CHECK(pts[static_cast<std::size_t>(i)][0] == lo + step * i);
  }
  // Any axis: exactly lo and hi at the ends (lo + (hi − lo) is 2.8999999999999995 for
  // −0.7:2.9), and inside within 4 ε·max(|lo|, |hi|) of the exact value (long double).
  for (const auto& [lo, hi, n] : std::vector<std::array<double, 3>>{
           {-0.7, 2.9, 7}, {0.1, 0.3, 3}, {1e-3, 1.0, 10}, {0.2, 20.0, 2}, {-3.0, -1e-9, 13}}) {
    INFO(lo << ":" << hi << ":" << n);
    std::vector<Axis> axes(1);
    axes[0] = {"a", 0, "", "", lo, hi, static_cast<int>(n)};
    const auto pts = sample(axes, Sampling::Grid, 0);
    REQUIRE(pts.size() == static_cast<std::size_t>(n));
    CHECK(pts.front()[0] == lo);
    CHECK(pts.back()[0] == hi);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const long double exact = static_cast<long double>(lo) + (static_cast<long double>(hi) - lo) *
                                                                   static_cast<long double>(i) /
                                                                   static_cast<long double>(n - 1);
      CHECK(std::abs(static_cast<long double>(pts[i][0]) - exact) <=
            4.0L * 2.2204460492503131e-16L * std::max(std::abs(lo), std::abs(hi)));
      CHECK(pts[i][0] == grid_point(lo, hi, i, static_cast<std::size_t>(n)));
    }
  }
  CHECK(grid_point(2.5, 9.0, 0, 1) == 2.5);  // one point: lo
}

TEST_CASE("axes: parsed and checked, and the spec's SWEEP lines and INIT ranges",
          "[simulation][sweep]") {
  const ir::Program p = simulation::test::compile(
      slurp(std::string(MMCA_SOURCE_DIR) + "/examples/simulation/oscillator.mmca"));
  const Axis c = parse_axis(p, "Swing.C=0:1:5");
  CHECK(c.node == "Swing");
  CHECK(c.param == "C");
  CHECK(c.steps == 5);
  CHECK(parse_axis(p, "x=0:2:3").var == 0);
  CHECK_THROWS_WITH(parse_axis(p, "Swing.C=0:5:5"), Catch::Contains("outside"));
  CHECK_THROWS_WITH(parse_axis(p, "q=0:1:2"), Catch::Contains("no model variable"));
  CHECK_THROWS_WITH(parse_axis(p, "x=1:0:2"), Catch::Contains("lo > hi"));
  CHECK_THROWS_WITH(parse_axis(p, "x=0:1"), Catch::Contains("lo:hi:n"));
  const auto axes = spec_axes(p, 4);
  REQUIRE(axes.size() == 3);
  CHECK(axes[0].name == "Swing.C");
  CHECK(axes[1].name == "Swing.K");
  CHECK(axes[2].name == "x");
  CHECK(axes[2].steps == 4);
}

TEST_CASE("classes: captured, oscillating, escaping, settled runs", "[simulation][sweep]") {
  TempDir dir;
  // Undamped (C = 0) never reaches the capture zone; C = 1 is captured; C = -0.3 grows as
  // exp(0.15 t) past |x| = 10 at t = ln(10)/0.15 = 15.4 s < 30 s.
  const auto a = run_mmca(dir,
                          "sweep examples/simulation/oscillator.mmca -q --format json "
                          "--axis Swing.C=-0.3:1:14 --axis x=1:1:1");
  REQUIRE(a.exit_code == 0);
  const auto j = nlohmann::json::parse(a.out);
  const auto& runs = j["runs"];
  REQUIRE(runs.size() == 14);
  CHECK(runs[0]["point"]["Swing.C"] == -0.3);
  CHECK(runs[0]["class"] == "invariant_violation");
  // |x| passes 5 at a peak of the growing swing: within half a period (pi / 0.99 s) after the
  // envelope exp(0.15 t) does.
  const double envelope = std::log(5.0) / 0.15;
  CHECK(runs[0]["safe"][0]["violated_at"].get<double>() >= envelope - 0.1);
  CHECK(runs[0]["safe"][0]["violated_at"].get<double>() <= envelope + M_PI / 0.99);
  CHECK_THAT(runs[3]["point"]["Swing.C"].get<double>(), Catch::Matchers::WithinAbs(0.0, 1e-12));
  CHECK(runs[3]["class"] == "oscillating");
  CHECK(runs[13]["class"] == "converged");
  CHECK(runs[13]["result"] == "end");
  CHECK(j["summary"]["classes"]["converged"].get<int>() > 0);
  CHECK_FALSE(j["summary"]["boundary"].empty());
  // A decay without End settles.
  std::ofstream(dir / "settle.mmca") << simulation::test::kHeader << R"(
INITNODE = D;
PRIMITIVE Relax
  PARAM K : 1/s = 2;
  VAR x : m;
  FLOW x' = -K * x;
  EVENT Never WHEN x >= 100;
END
BEGIN
  NAME = D;
  TYPE = Relax;
END
VERIFY
  INIT x IN [1, 2];
  HORIZON = 20 s;
END
)";
  const auto s = run_mmca(dir, "sweep '" + dir / "settle.mmca" + "' -q --format json");
  REQUIRE(s.exit_code == 0);
  const auto js = nlohmann::json::parse(s.out);
  CHECK(js["summary"]["classes"]["settled"] == 5);
}

TEST_CASE("sweep output is byte-identical with 1 or 2 jobs", "[simulation][sweep]") {
  TempDir dir;
  for (const std::string integrator : {"auto", "rodas"}) {
    INFO("--integrator " << integrator);
    const std::string base =
        "sweep examples/simulation/oscillator.mmca -q --method sobol "
        "--samples 24 --integrator " +
        integrator + " -o ";
    REQUIRE(run_mmca(dir, base + "'" + dir / "j1.json" + "' --jobs 1").exit_code == 0);
    REQUIRE(run_mmca(dir, base + "'" + dir / "j2.json" + "' --jobs 2").exit_code == 0);
    const std::string a = slurp(dir / "j1.json");
    CHECK(a.size() > 1000);
    CHECK(nlohmann::json::parse(a)["options"]["integrator"] == integrator);
    CHECK(a == slurp(dir / "j2.json"));
  }
}

TEST_CASE("sweep output is byte-identical under mpirun -np 2", "[simulation][sweep][mpi]") {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) {
    WARN("mpirun not found: MPI part skipped");
    return;
  }
  TempDir dir;
  const std::string base =
      "sweep examples/simulation/oscillator.mmca -q --method lhs --samples 20 -o ";
  REQUIRE(run_mmca(dir, base + "'" + dir / "threads.json" + "' --jobs 2").exit_code == 0);
  const auto r = run_mmca(dir, base + "'" + dir / "mpi.json" + "'",
                          "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                          "OMPI_MCA_rmaps_base_oversubscribe=1 mpirun -np 2 --oversubscribe");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(slurp(dir / "threads.json") == slurp(dir / "mpi.json"));
}

TEST_CASE("MPI gather: texts past 2 GiB travel in int-sized messages", "[simulation][sweep][mpi]") {
  using mpi::kMaxMessage;
  using mpi::message_plan;
  CHECK(message_plan(0).empty());
  // 5 GiB + 3 bytes from one rank (~12 million runs): five full messages and a short one, each
  // an int count, together exactly the text
  const std::uint64_t big = 5 * (std::uint64_t{1} << 30) + 3;
  const auto plan = message_plan(big);
  REQUIRE(plan.size() == 6);
  std::uint64_t next = 0;
  for (const auto& [off, count] : plan) {
    CHECK(off == next);
    CHECK(count > 0);
    CHECK(static_cast<std::size_t>(count) <= kMaxMessage);
    next += static_cast<std::uint64_t>(count);
  }
  CHECK(next == big);
  CHECK(plan.back().second == 3);
  CHECK(static_cast<long long>(INT32_MAX) >= static_cast<long long>(kMaxMessage));
  // a message size an int cannot count is refused
  CHECK_THROWS_AS(message_plan(10, std::size_t{1} << 31), std::invalid_argument);
  CHECK_THROWS_AS(message_plan(10, 0), std::invalid_argument);
  // exact boundaries: 2^31 - 1 bytes in messages of 2^31 - 1, and one byte more
  CHECK(message_plan(INT32_MAX, INT32_MAX).size() == 1);
  CHECK(message_plan(std::uint64_t{1} << 31, INT32_MAX).size() == 2);

  // rank 0's buffer: offsets are the prefix sums, past 4 GiB in 64 bits
  const std::uint64_t three_gib = 3 * (std::uint64_t{1} << 30);
  const auto [offs, total] = mpi::gather_offsets({0, three_gib, three_gib, 7}, UINT64_MAX);
  CHECK(offs == std::vector<std::uint64_t>{0, 0, three_gib, 2 * three_gib});
  CHECK(total == 2 * three_gib + 7);
  // more than rank 0 can hold, or more than 64 bits: refused with the rank and the sizes
  try {
    (void)mpi::gather_offsets({10, 20, 30}, 40);
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    CHECK(m.find("30 bytes from rank 2 after 30 bytes exceed the limit of 40") !=
          std::string::npos);
  }
  CHECK_THROWS_AS(mpi::gather_offsets({UINT64_MAX - 5, 10}, UINT64_MAX), std::runtime_error);
}

TEST_CASE("sweep: bad input exits 2 with the reason", "[simulation][sweep]") {
  TempDir dir;
  auto r = run_mmca(dir, "sweep examples/simulation/oscillator.mmca --axis nope=0:1:2");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("no model variable 'nope'") != std::string::npos);
  r = run_mmca(dir, "sweep examples/simulation/oscillator.mmca --metric max:q");
  CHECK(r.exit_code == 2);
  r = run_mmca(dir,
               "sweep examples/simulation/oscillator.mmca --method sobol --samples 4 "
               "--axis x=0:1:2 --axis x=0:1:2 --axis x=0:1:2 --axis x=0:1:2 --axis x=0:1:2 "
               "--axis x=0:1:2 --axis x=0:1:2 --axis x=0:1:2 --axis x=0:1:2 --axis x=0:1:2 "
               "--axis x=0:1:2");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("1 to 10 axes") != std::string::npos);
  std::ofstream(dir / "none.mmca") << simulation::test::kHeader
                                   << "INITNODE = A;\nPRIMITIVE P\n VAR x : m;\nEND\n"
                                      "BEGIN\n NAME = A;\n TYPE = P;\nEND\n";
  r = run_mmca(dir, "sweep '" + dir / "none.mmca" + "' -o '" + dir / "o.json" + "'");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("nothing to sweep") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "o.json"));
  // A compiled IR has its parameters folded in: a parameter axis (here the spec's own SWEEP
  // lines) is refused with the reason, and an axis over initial values still sweeps.
  REQUIRE(
      run_mmca(dir, "compile examples/simulation/oscillator.mmca -o '" + dir / "osc.ir.json" + "'")
          .exit_code == 0);
  r = run_mmca(dir, "sweep '" + dir / "osc.ir.json" + "' -q");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("a parameter axis (Swing.C) recompiles the spec's source") != std::string::npos);
  CHECK(r.err.find("is a compiled IR") != std::string::npos);
  r = run_mmca(dir, "sweep '" + dir / "osc.ir.json" + "' -q --axis x=0.5:1.5:2");
  CHECK(r.exit_code == 0);
}

// The oracle is nlohmann's own serializer: the threaded dump must give its very bytes, for
// records with nested objects and arrays (empty ones too), escaped newlines and quotes,
// non-ASCII text, doubles, nulls, and for run counts around the chunk size.
TEST_CASE("dump_document: the runs serialized on threads give doc.dump(1)'s bytes",
          "[simulation][sweep]") {
  for (const std::size_t n : {0U, 1U, 511U, 512U, 513U, 2049U}) {
    nlohmann::json runs = nlohmann::json::array();
    for (std::size_t i = 0; i < n; ++i)
      runs.push_back({{"index", i},
                      {"point", {{"A.b", 0.1 * static_cast<double>(i)}, {"x", -1e-300}}},
                      {"path", "Approach -[End_Position]-> \"Grasp\"\n\u00e9\t"},
                      {"safe", i % 3 == 0 ? nlohmann::json::array()
                                          : nlohmann::json{{{"label", "s"}, {"t", nullptr}}}},
                      {"metrics", nlohmann::json::object()},
                      {"ok", i % 2 == 0}});
    const nlohmann::json doc = {{"axes", {{{"name", "x"}}}},
                                {"command", "sweep"},
                                {"runs", runs},
                                {"summary", {{"runs", n}, {"worst", {{"runs", 1}}}}},
                                {"zzz", nlohmann::json::array()}};
    for (const int jobs : {1, 2, 3}) {
      INFO("runs " << n << " jobs " << jobs);
      CHECK(dump_document(doc, jobs) == doc.dump(1));
    }
  }
  CHECK(dump_document(nlohmann::json::array({1, 2}), 2) == nlohmann::json::array({1, 2}).dump(1));
}

// The oracle is the JSON path itself: rank 0 must get from another rank's compact records the
// same summary, the same stability-map fields and, spliced in, the same document bytes as from
// the JSON records (the door's sweep: SAFE margins, REACH deadlines, every class it takes).
TEST_CASE("compact records: decoded runs give the JSON records' summary and document",
          "[simulation][sweep][mpi]") {
  auto c = compiler::compile_file(std::string(MMCA_SOURCE_DIR) +
                                  "/examples/door_opening/door_verified.mmca");
  REQUIRE(c.program);
  const ir::Program& p = *c.program;
  SweepOptions so;
  so.sim.cycle_s = runtime_period_s(p);
  const SweepRunner runner(
      std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/door_verified.mmca", {}, p,
      spec_axes(p, 3), so);
  const auto points = sample(runner.axes(), Sampling::Lhs, 40, 3);
  const nlohmann::json records = runner.run(points);
  REQUIRE(records.size() == 40);
  REQUIRE(!records[0]["reach"].empty());
  REQUIRE(!records[0]["safe"].empty());
  // "rank 1" of 2: the odd indices, encoded by the workers
  const std::string bytes = runner.run_encoded(points, 1, 2);
  std::string by_hand;
  for (std::size_t i = 1; i < records.size(); i += 2)
    encode_run(runner.axes(), records[i], by_hand);
  CHECK(bytes == by_hand);
  std::vector<DecodedRun> decoded;
  decode_runs(runner.axes(), bytes, decoded);
  REQUIRE(decoded.size() == 20);
  nlohmann::json mixed = nlohmann::json::array();
  std::vector<std::string> texts;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const bool other = i % 2 == 1;
    if (other) {
      const auto& d = decoded[i / 2];
      CHECK(d.fields["index"] == records[i]["index"]);
      CHECK(d.fields["point"] == records[i]["point"]);
      CHECK(d.fields["class"] == records[i]["class"]);
      CHECK(d.fields["path"] == records[i]["path"]);
      CHECK(d.text == run_text(records[i]));
    }
    mixed.push_back(other ? decoded[i / 2].fields : records[i]);
    texts.push_back(other ? decoded[i / 2].text : std::string());
  }
  for (const auto m : {Sampling::Lhs, Sampling::Grid})
    CHECK(summarize(runner.axes(), m, mixed) == summarize(runner.axes(), m, records));
  const nlohmann::json doc = {{"command", "sweep"}, {"runs", records}, {"summary", 1}};
  nlohmann::json doc_mixed = doc;
  doc_mixed["runs"] = mixed;
  for (const int jobs : {1, 2}) CHECK(dump_document(doc_mixed, jobs, &texts) == doc.dump(1));
  // bytes cut short are refused, not read past their end
  std::vector<DecodedRun> cut;
  CHECK_THROWS_AS(decode_runs(runner.axes(), bytes.substr(0, bytes.size() - 3), cut),
                  std::runtime_error);
}

// The stop hook of the thread pool (an MPI rank's failure notice, polled between runs): it is
// asked on the calling thread alone, after each of its tasks and never before the first, and
// once it says stop no task starts; the count returned is the tasks that ran (counted apart).
TEST_CASE("parallel_for: stop ends the loop between tasks and counts the tasks run",
          "[simulation][sweep]") {
  const std::size_t n = 1000;
  std::atomic<std::size_t> ran{0};
  const auto task = [&](int&, std::size_t) { ++ran; };
  const auto state = [] { return 0; };
  SECTION("one thread: stop after the third task leaves exactly three run") {
    std::size_t asked = 0;
    const auto done = parallel_for<int>(n, 1, state, task, {}, [&] { return ++asked == 3; });
    CHECK(asked == 3);  // after tasks 1, 2 and 3: not before the first
    CHECK(done == 3);
    CHECK(ran == 3);
  }
  SECTION("a stop that is always true still lets the first task run") {
    CHECK(parallel_for<int>(n, 1, state, task, {}, [] { return true; }) == 1);
    CHECK(ran == 1);
  }
  SECTION("two threads: asked on the calling thread only, the other stops after its task") {
    // the other thread's tasks wait until the caller stopped, then take 1 ms each: it can take
    // one more between the caller's stop and its word to the pool, not hundreds
    const auto caller = std::this_thread::get_id();
    std::atomic<bool> stopped{false};
    const auto held = [&](int&, std::size_t) {
      if (std::this_thread::get_id() != caller) {
        while (!stopped) std::this_thread::yield();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      ++ran;
    };
    bool elsewhere = false;
    std::size_t asked = 0;
    const auto done = parallel_for<int>(n, 2, state, held, {}, [&] {
      elsewhere = elsewhere || std::this_thread::get_id() != caller;
      stopped = ++asked == 5;
      return stopped.load();
    });
    CHECK_FALSE(elsewhere);
    CHECK(asked == 5);
    CHECK(done == ran);
    CHECK(done >= 5);
    CHECK(done < 100);  // a stop ignored: all 1000
  }
  SECTION("without a stop every task runs") {
    CHECK(parallel_for<int>(n, 2, state, task) == n);
    CHECK(ran == n);
  }
}

// Two tasks that both throw, the higher-numbered one first: what is rethrown is the lower one's
// error, the one a single thread would meet (an MPI rank whose points all fail reported its
// second point's error under load, which made its report depend on timing).
TEST_CASE("parallel_for: the lowest-numbered task's error is rethrown whichever threw first",
          "[simulation][sweep]") {
  std::atomic<bool> second_threw{false};
  const auto task = [&](int&, std::size_t k) {
    if (k == 1) {
      second_threw = true;
      throw std::runtime_error("task 1");
    }
    // task 0 waits (at most 10 s) until task 1, on the other thread, is about to throw, and
    // 20 ms more: task 1's error is recorded first (the old code rethrew it)
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!second_threw && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    throw std::runtime_error("task " + std::to_string(k));
  };
  for (int round = 0; round < 20; ++round) {
    second_threw = false;
    std::string what;
    try {
      parallel_for<int>(
          8, 2, [] { return 0; }, task);
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    REQUIRE(second_threw);
    CHECK(what == "task 0");
  }
}

// A state that cannot be made ranks after every task: with no task run, its error is the one.
TEST_CASE("parallel_for: a state no thread can make is the error and no task runs",
          "[simulation][sweep]") {
  std::atomic<int> ran{0};
  std::string what;
  try {
    parallel_for<int>(
        8, 2, []() -> int { throw std::runtime_error("no state"); },
        [&](int&, std::size_t) { ++ran; });
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  CHECK(what == "no state");
  CHECK(ran == 0);
}

TEST_CASE("failure notice: a process outside mpirun hears nothing and settles at once",
          "[simulation][sweep][mpi]") {
  mpi::World alone;  // rank 0 of 1, MPI not initialised
  mpi::FailureNotice notice(alone);
  CHECK_FALSE(notice.heard());
  notice.announce();
  notice.settle({true});
  CHECK_FALSE(notice.heard());
  // the gather of one process with a notice: as without it
  CHECK(mpi::gather_bytes(alone, "abc", &notice) == std::vector<std::string>{"abc"});
}
