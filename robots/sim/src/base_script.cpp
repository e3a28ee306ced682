#include "mmca/sim/base_script.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmca::sim {

BaseScript::BaseScript(std::vector<BaseSegment> segments, double end_s)
    : segments_(std::move(segments)) {
  std::sort(segments_.begin(), segments_.end(),
            [](const BaseSegment& a, const BaseSegment& b) { return a.t0_s < b.t0_s; });
  end_s_ = end_s;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const auto& s = segments_[i];
    if (!(s.t1_s >= s.t0_s) || !s.twist.allFinite()) {
      throw std::invalid_argument("BaseScript: segment " + std::to_string(i) +
                                  " has an empty interval or a non-finite twist");
    }
    if (i > 0 && s.t0_s < segments_[i - 1].t1_s) {
      throw std::invalid_argument("BaseScript: segments " + std::to_string(i - 1) + " and " +
                                  std::to_string(i) + " overlap");
    }
    end_s_ = std::max(end_s_, s.t1_s);
  }
}

Vector3 BaseScript::command(double t_s) const {
  for (const auto& s : segments_) {
    if (t_s >= s.t0_s && t_s < s.t1_s) return s.twist;
  }
  return Vector3::Zero();
}

BaseScript BaseScript::translate(const ScenarioParams& p) {
  const double v = p.speed > 0.0 ? p.speed : 0.2;
  const double leg = p.leg > 0.0 ? p.leg : 0.3;
  std::vector<BaseSegment> segs;
  double t = p.start_s;
  auto add = [&](double dx, double dy) {
    const double len = std::hypot(dx, dy);
    const double dur = len / v;
    segs.push_back({t, t + dur, Vector3(v * dx / len, v * dy / len, 0.0)});
    t += dur + p.pause_s;
  };
  add(leg, 0.0);
  add(0.0, leg);
  add(-leg, -leg);
  return BaseScript(std::move(segs), t);
}

BaseScript BaseScript::rotate(const ScenarioParams& p) {
  const double w = p.speed > 0.0 ? p.speed : 0.4;
  const double leg = p.leg > 0.0 ? p.leg : 30.0 * M_PI / 180.0;
  std::vector<BaseSegment> segs;
  double t = p.start_s;
  auto add = [&](double angle) {
    const double dur = std::abs(angle) / w;
    segs.push_back({t, t + dur, Vector3(0.0, 0.0, std::copysign(w, angle))});
    t += dur + p.pause_s;
  };
  add(leg);
  add(-2.0 * leg);
  add(leg);
  return BaseScript(std::move(segs), t);
}

BaseScript BaseScript::named(const std::string& name, const ScenarioParams& p) {
  if (name == "translate") return translate(p);
  if (name == "rotate") return rotate(p);
  if (name == "none") return BaseScript({}, p.start_s);
  throw std::invalid_argument("unknown scenario '" + name +
                              "' (expected none, translate or rotate)");
}

}  // namespace mmca::sim
