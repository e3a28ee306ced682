#include "mmca/runtime/behavior.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace mmca::runtime {

const char* arbiter_kind_name(ArbiterKind kind) {
  return kind == ArbiterKind::Sum ? "sum" : "priority";
}

ArbiterConfig parse_arbiter_config(const std::string& json_text, const std::string& where) {
  using Json = nlohmann::json;
  auto fail = [&](const std::string& key, const std::string& why) {
    throw std::invalid_argument(where + ": " + key + ": " + why);
  };
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const Json::parse_error& e) {
    throw std::invalid_argument(where + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) fail("(top)", "expected an object");
  ArbiterConfig c;
  for (const auto& [k, v] : j.items()) {
    if (k == "arbiter") {
      if (v == "sum")
        c.kind = ArbiterKind::Sum;
      else if (v == "priority")
        c.kind = ArbiterKind::Priority;
      else
        fail("arbiter", R"(expected "sum" or "priority")");
    } else if (k == "behaviors") {
      if (!v.is_object()) fail("behaviors", "expected an object of behavior names");
      for (const auto& [name, b] : v.items()) {
        const std::string key = "behaviors." + name;
        if (!b.is_object()) fail(key, "expected an object");
        BehaviorWeight w;
        for (const auto& [bk, bv] : b.items()) {
          if (bk == "gain") {
            if (!bv.is_number() || !std::isfinite(bv.get<double>()) || bv.get<double>() < 0.0)
              fail(key + ".gain", "expected a finite number >= 0");
            w.gain = bv.get<double>();
          } else if (bk == "priority") {
            if (!bv.is_number_integer() || bv.get<double>() < -1e6 || bv.get<double>() > 1e6)
              fail(key + ".priority", "expected an integer in [-1000000, 1000000]");
            w.priority = bv.get<int>();
          } else if (bk == "enabled") {
            if (!bv.is_boolean()) fail(key + ".enabled", "expected true or false");
            w.enabled = bv.get<bool>();
          } else {
            fail(std::string(key).append(".").append(bk),
                 "unknown key (known: gain priority enabled)");
          }
        }
        c.weights[name] = w;
      }
    } else if (k != "comment") {
      fail(k, "unknown key (known: arbiter behaviors)");
    }
  }
  return c;
}

Eigen::Vector3d saturate_uniform(const Eigen::Vector3d& v, const Eigen::Vector3d& limit) {
  double scale = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) > limit[i]) scale = std::min(scale, limit[i] / std::abs(v[i]));
  }
  return v * scale;
}

Arbiter::Arbiter(ArbiterConfig config, Eigen::Vector3d limit)
    : config_(std::move(config)), limit_(std::move(limit)) {
  if (!(limit_.array() > 0.0).all() || !limit_.allFinite())
    throw std::invalid_argument("Arbiter: the command limit must be finite and > 0 per axis");
}

void Arbiter::add(std::unique_ptr<Behavior> behavior) {
  if (!behavior) throw std::invalid_argument("Arbiter::add: null behavior");
  const auto it = config_.weights.find(std::string(behavior->name()));
  weights_.push_back(it == config_.weights.end() ? BehaviorWeight{} : it->second);
  behaviors_.push_back(std::move(behavior));
  outputs_.emplace_back();
}

const Eigen::Vector3d& Arbiter::tick(double t_s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  winner_ = -1;
  for (std::size_t i = 0; i < behaviors_.size(); ++i) {
    Suggestion s;
    if (weights_[i].enabled) s = behaviors_[i]->suggest(t_s);
    if (!s.active || !s.twist.allFinite()) s = Suggestion{};
    outputs_[i] = s;
    if (!s.active) continue;
    if (config_.kind == ArbiterKind::Sum) {
      sum += weights_[i].gain * s.twist;
    } else if (winner_ < 0 ||
               weights_[i].priority > weights_[static_cast<std::size_t>(winner_)].priority) {
      winner_ = static_cast<int>(i);
    }
  }
  if (config_.kind == ArbiterKind::Priority && winner_ >= 0) {
    const auto w = static_cast<std::size_t>(winner_);
    sum = weights_[w].gain * outputs_[w].twist;
  }
  command_ = saturate_uniform(sum, limit_);
  return command_;
}

}  // namespace mmca::runtime
