// End-to-end runs of `mmca run` (the executable of this build tree): the Stay experiment, the
// door sample, faults, bad input.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {
using Result = mmca::test::CommandResult;

/// Runs `mmca ARGS` from the source tree; stdout captured, stderr into a file.
Result run_mmca(const std::string& args, const std::string& err_file = "/dev/null") {
  const std::string cmd =
      std::string("cd ") + MMCA_SOURCE_DIR + " && " + MMCA_EXE + " " + args + " 2>" + err_file;
  return mmca::test::run_command(cmd);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::path(MMCA_BINARY_DIR) / "sim_tests_out" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}
}  // namespace

TEST_CASE("e2e: mmca run stay --scenario translate writes trace, plots and a JSON summary",
          "[e2e]") {
  const auto dir = scratch("translate");
  const auto trace = (dir / "t.csv").string();
  const auto plots = (dir / "plots").string();
  const Result r =
      run_mmca("run examples/stay/stay.mmca --scenario translate --duration 3 --trace " + trace +
               " --plot " + plots + " --format json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["cycles"] == 301);
  CHECK(j["overruns"] == 0);
  CHECK(j["stop_reason"] == "duration");
  for (const char* k : {"p50", "p99", "max"}) CHECK(j["jitter_us"].contains(k));
  // 100 ms odometry delay at 0.2 m/s: centimetres, as in the paper.
  CHECK(j["peak_deviation_mm"].get<double>() > 20.0);
  CHECK(j["rms_deviation_mm"].get<double>() > 1.0);
  CHECK(j["transitions"].empty());
  const std::string csv = slurp(trace);
  CHECK(csv.rfind("t,node,q1,q2,q3,q4,q5,q6,base_x,base_y,base_th,ee_x,ee_y,ee_z,", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 302);
  for (const char* f : {"base.svg", "ee.svg", "figure.svg"}) {
    const std::string svg = slurp(plots + "/" + f);
    CHECK(svg.rfind("<?xml", 0) == 0);
    CHECK(svg.find("<polyline") != std::string::npos);
    CHECK(svg.find("</svg>") != std::string::npos);
  }
}

TEST_CASE("e2e: the predictor takes the delay out (translate and rotate)", "[e2e]") {
  for (const std::string scenario : {"translate", "rotate"}) {
    const Result none = run_mmca("run examples/stay/stay.mmca --scenario " + scenario +
                                 " --duration 4 --format json");
    const Result predict = run_mmca("run examples/stay/stay.mmca --scenario " + scenario +
                                    " --duration 4 --estimator predict --format json");
    REQUIRE(none.code == 0);
    REQUIRE(predict.code == 0);
    const double a = nlohmann::json::parse(none.out)["peak_deviation_mm"];
    const double b = nlohmann::json::parse(predict.out)["peak_deviation_mm"];
    CHECK(b < a / 5.0);
  }
}

TEST_CASE("e2e: mmca run door.mmca --world none runs the model primitives to End", "[e2e]") {
  const Result text = run_mmca("run examples/door_opening/door.mmca --world none");
  REQUIRE(text.code == 0);
  CHECK(text.out.find("Approach -> Grasp  [End_Position]") != std::string::npos);
  CHECK(text.out.find("Pull -> End  [Ready]") != std::string::npos);
  // The servo error starts 4 mm off, inside the 5 mm Tolerance: End_Position at the first
  // jump, 10 ms in; 1 s of grasping; (pi/2) / 0.5 s of pulling, seen at the next 10 ms cycle.
  const Result r =
      run_mmca("run examples/door_opening/door.mmca --world none --init ex=0.004 --format json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["stop_reason"] == "all_ended");
  CHECK(j["final_node"] == "End");
  // The transition times: the engine's integer-ns clock printed in full, so 1e-12 s.
  const auto& tr = j["transitions"];
  REQUIRE(tr.size() == 3);
  CHECK(tr[0]["from"] == "Approach");
  CHECK(tr[0]["to"] == "Grasp");
  CHECK_THAT(tr[0]["t"].get<double>(), Catch::Matchers::WithinAbs(0.01, 1e-12));
  CHECK(tr[1]["to"] == "Pull");
  CHECK_THAT(tr[1]["t"].get<double>(), Catch::Matchers::WithinAbs(1.01, 1e-12));
  CHECK(tr[2]["to"] == "End");
  CHECK(tr[2]["event"] == "Ready");
  CHECK_THAT(tr[2]["t"].get<double>(), Catch::Matchers::WithinAbs(1.01 + 3.15, 1e-12));
  // 0.3 m off: Visual_Servo's model run (its inputs at 0) approaches at the nominal
  // ex' = -Min_Approach = -0.18 m/s, so End_Position holds from (0.3 - 0.005) / 0.18 = 1.639 s,
  // seen at the 1.64 s cycle; then the same 1 s of grasping and 3.15 s of pulling.
  const Result a =
      run_mmca("run examples/door_opening/door.mmca --world none --init ex=0.3 --format json");
  REQUIRE(a.code == 0);
  const auto ja = nlohmann::json::parse(a.out);
  const auto& ta = ja["transitions"];
  REQUIRE(ta.size() == 3);
  CHECK(ta[0]["event"] == "End_Position");
  // The engine's integer-ns cycle time, printed in full: 1e-12 s (1.639 s is 1.1 ms from a cycle).
  CHECK_THAT(ta[0]["t"].get<double>(),
             Catch::Matchers::WithinAbs(std::ceil((0.3 - 0.005) / 0.18 / 0.01) * 0.01, 1e-12));
  CHECK_THAT(ta[2]["t"].get<double>(),
             Catch::Matchers::WithinAbs(ta[0]["t"].get<double>() + 1.0 + 3.15, 1e-12));
  // Out_Of_Reach forced by the sensor (door.mmca maps it nowhere): the fault stop, exit 3, at
  // the cycle after the injection.
  const Result f = run_mmca(
      "run examples/door_opening/door.mmca --world none --init ex=0.3 --event Out_Of_Reach@0.5 "
      "--format json");
  CHECK(f.code == 3);
  const auto jf = nlohmann::json::parse(f.out);
  CHECK(jf["fault"]["kind"] == "fault_event");
  CHECK_THAT(jf["end_time_s"].get<double>(), Catch::Matchers::WithinAbs(0.51, 1e-12));
}

TEST_CASE("e2e: a sensor-driven event injected into the door run", "[e2e]") {
  const Result r = run_mmca(
      "run examples/door_opening/door.mmca --world none --event Lost_Grip@0.5 --format json");
  REQUIRE(r.code == 0);
  const auto tr = nlohmann::json::parse(r.out)["transitions"];
  REQUIRE(tr.size() == 5);
  CHECK(tr[1]["event"] == "Lost_Grip");
  CHECK(tr[1]["to"] == "Approach");
  CHECK_THAT(tr[1]["t"].get<double>(), Catch::Matchers::WithinAbs(0.51, 1e-12));
}

TEST_CASE("e2e: mmca run door.mmca opens the door of the default world", "[e2e][door]") {
  const auto dir = scratch("door_world");
  const auto csv = (dir / "t.csv").string();
  const Result r = run_mmca("run examples/door_opening/door.mmca --format json --trace " + csv +
                            " --plot " + dir.string());
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["final_node"] == "End");
  REQUIRE(j["transitions"].size() == 3);
  CHECK(j["transitions"][2]["event"] == "Ready");
  const auto& w = j["world"];
  CHECK_THAT(w["hinge"][0].get<double>(), Catch::Matchers::WithinAbs(2.0, 1e-12));
  CHECK_THAT(w["door_angle_deg"].get<double>(), Catch::Matchers::WithinAbs(90.0, 2.0));
  CHECK(w["max_handle_force_n"].get<double>() < 60.0);
  CHECK(w["min_base_clearance_m"].get<double>() > 0.0);
  CHECK(w["collision"] == false);
  CHECK(w["max_torque_ratio"].get<double>() < 1.0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  for (const char* c : {"t,node,q1", "ee_x,ee_y,ee_z", "door_angle,gripper,handle_force",
                        "automaton_vx", "avoid_obstacles_vx", "teleop_wz", "cmd_vx,cmd_vy,cmd_wz"})
    CHECK(header.find(c) != std::string::npos);
  CHECK(std::filesystem::exists(dir / "top.svg"));
  CHECK(std::filesystem::exists(dir / "door.svg"));
}

TEST_CASE("e2e: a locked door ends in a fault, a bad world file is an error", "[e2e][door]") {
  const auto dir = scratch("door_locked");
  const auto err = (dir / "err.txt").string();
  const Result locked =
      run_mmca("run examples/door_opening/door.mmca --sim locked=1 --format json", err);
  CHECK(locked.code == 3);
  const auto j = nlohmann::json::parse(locked.out);
  // Follow_Arc's fault event Stalled, which the paper's door.mmca does not map: the fault stop
  CHECK(j["fault"]["kind"] == "fault_event");
  CHECK(j["fault"]["message"] ==
        "node 'Pull' (type Follow_Arc): fault event 'Stalled' has no TRANSITION: safe stop");
  CHECK(j["world"]["door_angle_deg"].get<double>() < 1.0);
  const auto bad = (dir / "bad.json").string();
  std::ofstream(bad) << R"({"door": {"leaf_width": -1}})";
  CHECK(run_mmca("run examples/door_opening/door.mmca --world " + bad, err).code == 1);
  CHECK(run_mmca("run examples/door_opening/door.mmca --world " + (dir / "missing.json").string(),
                 err)
            .code == 2);
}

TEST_CASE("e2e: a blocked base ends in Visual_Servo's fault stop or the spec's path",
          "[e2e][door]") {
  const auto dir = scratch("door_blocked");
  const auto err = (dir / "err.txt").string();
  // The default world, the robot farther back and a barrier across the room: the base stops in
  // front of it, beyond the arm's reach of the handle.
  auto world = nlohmann::json::parse(
      slurp(std::string(MMCA_SOURCE_DIR) + "/examples/door_opening/world.json"));
  world["robot"]["start"] = {-0.3, 0.2, 0};
  world["obstacles"].push_back(
      {{"name", "barrier"}, {"polygon", {{0.3, -1.7}, {0.4, -1.7}, {0.4, 3.0}, {0.3, 3.0}}}});
  const auto path = (dir / "blocked.json").string();
  std::ofstream(path) << world.dump();
  const Result r =
      run_mmca("run examples/door_opening/door.mmca --world " + path + " --format json", err);
  CHECK(r.code == 3);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["fault"]["kind"] == "fault_event");
  CHECK(j["fault"]["message"] ==
        "node 'Approach' (type Visual_Servo): fault event 'Out_Of_Reach' has no TRANSITION: "
        "safe stop");
  CHECK(j["final_node"] == "Approach");
  // door_verified's Approach has Max_Error = 0.8 m: this start's error (1.67 m along x) is
  // outside its verified ENTRY range, so the run stops on the first cycle (the spec's
  // Out_Of_Reach path with a wider Max_Error: sim_tests "door: a blocked base takes*").
  const Result v = run_mmca(
      "run examples/door_opening/door_verified.mmca --world " + path + " --format json", err);
  CHECK(v.code == 3);
  const auto jv = nlohmann::json::parse(v.out);
  CHECK(jv["transitions"].empty());
  CHECK(jv["fault"]["kind"] == "entry_range");
  CHECK(jv["fault"]["message"].get<std::string>().find("outside its ENTRY range [0, 0.8]") !=
        std::string::npos);
  CHECK(jv["final_node"] == "Approach");  // where it stopped: the first entry failed there
  const Result t = run_mmca("run examples/door_opening/door_verified.mmca --world " + path, err);
  CHECK(t.code == 3);
  CHECK(t.out.find("stopped: fault at t=0.000 s in Approach\n") != std::string::npos);
}

TEST_CASE("e2e: a stalled interface ends in the safe stop with exit status 3", "[e2e]") {
  const auto dir = scratch("stall");
  const auto err = (dir / "err.txt").string();
  const Result r = run_mmca(
      "run examples/stay/stay.mmca --scenario translate --sim stall_at=1.5 --format json", err);
  CHECK(r.code == 3);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["stop_reason"] == "fault");
  CHECK(j["fault"]["kind"] == "interface_timeout");
  CHECK_THAT(j["end_time_s"].get<double>(), Catch::Matchers::WithinAbs(1.54, 1e-12));
  CHECK(slurp(err).find("safe stop taken") != std::string::npos);
}

TEST_CASE("e2e: bad input gives clear errors, no crash", "[e2e]") {
  const auto dir = scratch("bad");
  const auto err = (dir / "err.txt").string();
  CHECK(run_mmca("run examples/stay/no_such.mmca", err).code == 2);
  CHECK(slurp(err).find("cannot open") != std::string::npos);
  CHECK(run_mmca("run examples/stay/stay.mmca --estimator magic", err).code == 2);
  CHECK(run_mmca("run examples/stay/stay.mmca --sim warp=9", err).code == 2);
  CHECK(slurp(err).find("unknown sim option 'warp'") != std::string::npos);
  CHECK(run_mmca("run examples/stay/stay.mmca --init ex", err).code == 2);
  // A library file has no automaton to run.
  CHECK(run_mmca("run examples/stay/stay_lib.mmca", err).code == 1);
  // A trace that cannot be written: usage/I-O error, nothing half-written.
  CHECK(run_mmca("run examples/stay/stay.mmca --duration 0.1 --trace /nonexistent/dir/t.csv", err)
            .code == 2);
}

TEST_CASE("e2e: mmca run reads a compiled .ir.json as well", "[e2e]") {
  const auto dir = scratch("ir");
  const auto ir = (dir / "door.ir.json").string();
  REQUIRE(run_mmca("compile examples/door_opening/door.mmca -o " + ir).code == 0);
  const Result r = run_mmca("run " + ir + " --init ex=0.004 --format json");
  REQUIRE(r.code == 0);
  const auto tr = nlohmann::json::parse(r.out)["transitions"];
  REQUIRE(tr.size() == 3);
  CHECK_THAT(tr[0]["t"].get<double>(), Catch::Matchers::WithinAbs(0.01, 1e-12));
  CHECK_THAT(tr[2]["t"].get<double>(), Catch::Matchers::WithinAbs(1.01 + 3.15, 1e-12));
}

TEST_CASE("e2e: mmca run --realtime paces the run by the wall clock", "[e2e]") {
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = run_mmca("run examples/stay/stay.mmca --realtime --duration 0.5 --format json");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["mode"] == "realtime");
  CHECK(j["realtime"].contains("fifo"));
  CHECK(j["cycles"].get<int>() + j["missed_deadlines"].get<int>() == 51);
  CHECK(wall >= 0.5);
}

TEST_CASE("e2e: --compensation and --behaviors on mmca run", "[e2e][null_space]") {
  const auto dir = scratch("compensation");
  const auto err = (dir / "err.txt").string();
  double peak[2] = {0.0, 0.0};
  int k = 0;
  for (const char* mode : {"ik", "null_space"}) {
    const Result r = run_mmca(std::string("run examples/stay/stay.mmca --scenario translate "
                                          "--estimator predict --format json --compensation ") +
                                  mode,
                              err);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["stop_reason"] == "duration");
    peak[k++] = j["peak_deviation_mm"].get<double>();
  }
  std::printf(
      "mmca run stay.mmca --scenario translate: peak deviation ik %.2f mm, null_space %.2f mm\n",
      peak[0], peak[1]);
  CHECK(peak[0] < 5.0);
  CHECK(peak[1] < 5.0);
  CHECK(run_mmca("run examples/stay/stay.mmca --compensation magic", err).code == 2);
  // The arbiter's own file: a good one runs, bad content is 1 naming the key, missing is 2.
  const auto good = (dir / "good.json").string();
  std::ofstream(good)
      << R"({"arbiter": "priority", "behaviors": {"avoid_obstacles": {"priority": 9}}})";
  CHECK(
      run_mmca("run examples/door_opening/door.mmca --duration 1 --behaviors " + good, err).code ==
      0);
  const auto bad = (dir / "bad.json").string();
  std::ofstream(bad) << R"({"behaviors": {"teleop": {"gain": -2}}})";
  CHECK(run_mmca("run examples/door_opening/door.mmca --behaviors " + bad, err).code == 1);
  CHECK(slurp(err).find(bad + ": behaviors.teleop.gain: expected a finite number >= 0") !=
        std::string::npos);
  CHECK(
      run_mmca("run examples/door_opening/door.mmca --behaviors " + (dir / "no.json").string(), err)
          .code == 2);
  CHECK(
      run_mmca("run examples/door_opening/door.mmca --world none --behaviors " + good, err).code ==
      2);
}
