// The base-pose estimators against the simulated base as ground truth (a different integration:
// the sim steps the base's velocity controller at 1 kHz, the estimator models it per cycle).
#include <catch2/catch.hpp>

#include <cmath>

#include "mmca/sim/base_estimator.hpp"
#include "mmca/sim/sim_interface.hpp"

using namespace mmca;
using namespace mmca::sim;

namespace {
struct Errors {
  double max_m = 0.0;
  double rms_m = 0.0;
  double max_th = 0.0;  // heading, rad
};

/// Runs the sim's base under `script`, feeding the estimator at 100 Hz; position errors of the
/// estimate against the true base pose (m), from t_from on.
Errors run(EstimatorKind kind, const BaseScript& script, double delay, double rate, double noise,
           double duration, double assumed_latency = -1.0, double t_from = 0.0) {
  SimConfig c;
  c.script = script;
  c.odometry_delay_s = delay;
  c.odometry_rate_hz = rate;
  c.odometry_noise_xy_m = noise;
  c.odometry_noise_th_rad = noise;  // rad, same number
  c.seed = 3;
  SimInterface s(c);
  EstimatorConfig e;
  e.kind = kind;
  e.latency_s = assumed_latency >= 0.0 ? assumed_latency : delay;
  e.max_acceleration = c.base.max_acceleration;
  e.odometry_xy_m = std::max(noise, 1e-3);
  e.odometry_th_rad = std::max(noise, 1e-3);
  BaseEstimator est(e);
  runtime::State m(s.info().sensors);
  est.reset(0.0, s.base_pose());
  Errors out;
  double sum2 = 0.0;
  int n = 0;
  const int cycles = static_cast<int>(std::lround(duration * 100));
  for (int k = 0; k <= cycles; ++k) {
    const double t = 0.01 * k;
    s.advance_to(t);
    s.read(t, m);
    est.update(t, Vector3(m.at(2, 0), m.at(2, 1), m.at(2, 2)), m.stamp(2), m.updated(1),
               Vector3(m.at(1, 0), m.at(1, 1), m.at(1, 2)), m.stamp(1));
    if (t < t_from) continue;
    const double err = (est.pose().head<2>() - s.base_pose().head<2>()).norm();
    out.max_m = std::max(out.max_m, err);
    out.max_th = std::max(out.max_th,
                          std::abs(std::remainder(est.pose().z() - s.base_pose().z(), 2 * M_PI)));
    sum2 += err * err;
    ++n;
  }
  out.rms_m = std::sqrt(sum2 / n);
  return out;
}

BaseScript first_leg() {
  // +x at 0.2 m/s from 0.5 s to 2.0 s: the command switches on the 100 Hz grid.
  return BaseScript({{0.5, 2.0, Vector3(0.2, 0.0, 0.0)}}, 2.5);
}
}  // namespace

TEST_CASE("estimator none: the error is the base's travel over the odometry's age", "[estimator]") {
  const Errors e = run(EstimatorKind::None, first_leg(), 0.1, 10.0, 0.0, 3.0);
  // Age between delay and delay + 1/rate: at 0.2 m/s, 20 .. 40 mm.
  CHECK(e.max_m > 0.2 * 0.1);
  CHECK(e.max_m < 0.2 * 0.2 + 1e-3);
}

TEST_CASE("estimator predict: carries the delayed odometry forward with the command model",
          "[estimator]") {
  const Errors e = run(EstimatorKind::Predict, first_leg(), 0.1, 10.0, 0.0, 3.0);
  // What remains is the difference between the 1 kHz staircase of the sim's velocity controller
  // and the model's continuous ramp: below a millimetre.
  CHECK(e.max_m < 1e-3);
  const Errors none = run(EstimatorKind::None, first_leg(), 0.1, 10.0, 0.0, 3.0);
  CHECK(e.max_m < none.max_m / 20.0);
}

TEST_CASE("estimator predict: rotations are carried forward too", "[estimator]") {
  ScenarioParams sp;
  sp.start_s = 0.5;
  const BaseScript rot = BaseScript::rotate(sp);
  const Errors e = run(EstimatorKind::Predict, rot, 0.1, 10.0, 0.0, rot.end_s());
  const Errors none = run(EstimatorKind::None, rot, 0.1, 10.0, 0.0, rot.end_s());
  CHECK(none.max_th > 0.4 * 0.1);  // 0.4 rad/s for at least the 100 ms delay
  CHECK(e.max_th < 2e-3);
  CHECK(e.max_m < 1e-9);  // a pure rotation about the base axis
}

TEST_CASE("estimator: a wrong latency leaves a velocity-proportional error", "[estimator]") {
  // Assuming no latency when there are 100 ms: the prediction starts 100 ms too late.
  const Errors wrong = run(EstimatorKind::Predict, first_leg(), 0.1, 10.0, 0.0, 3.0, 0.0);
  CHECK(wrong.max_m > 0.2 * 0.1 * 0.8);
}

TEST_CASE("estimator kalman: filters odometry noise better than predict", "[estimator]") {
  const double sigma = 0.003;  // 3 mm, 3 mrad per sample
  const Errors kalman = run(EstimatorKind::Kalman, first_leg(), 0.1, 10.0, sigma, 3.0, -1.0, 0.3);
  const Errors predict = run(EstimatorKind::Predict, first_leg(), 0.1, 10.0, sigma, 3.0, -1.0, 0.3);
  const Errors none = run(EstimatorKind::None, first_leg(), 0.1, 10.0, sigma, 3.0, -1.0, 0.3);
  CHECK(kalman.rms_m < predict.rms_m);
  CHECK(predict.rms_m < none.rms_m);
  // Predict takes each sample as the truth: its error is about the noise.
  CHECK(predict.rms_m == Approx(sigma * std::sqrt(2.0)).epsilon(0.6));
}

TEST_CASE("estimator: names", "[estimator]") {
  CHECK(estimator_kind("kalman") == EstimatorKind::Kalman);
  CHECK(std::string(estimator_name(EstimatorKind::Predict)) == "predict");
  CHECK_THROWS_WITH(estimator_kind("magic"), Catch::Contains("unknown estimator 'magic'"));
}
