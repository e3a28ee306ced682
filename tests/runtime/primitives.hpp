// C++ primitive types used by the runtime tests.
#pragma once

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include "mmca/runtime/primitive.hpp"
#include "mmca/runtime/registry.hpp"

namespace mmca::runtime::test {

/// Hold: commands every arm joint to parameter Value (rad) every cycle; never jumps.
class Hold : public Primitive {
 public:
  explicit Hold(double v) : value_(v) {}
  void enter(const Context&) override { ++entries; }
  void desired_state(const Context&, State& d) override {
    for (int i = 0; i < 6; ++i) d.at(0, i) = value_;
    d.set_updated(0);
  }
  int jump(const Context&) override { return kNoEvent; }
  double value_;
  int entries = 0;
};

inline PrimitiveSpec hold_spec() {
  return {"Hold",
          {{"Value", ir::ParamKind::Quantity, ir::Dim::angle()}},
          {"Stop"},
          [](const BindContext& b) { return std::make_unique<Hold>(b.param("Value").number); }};
}

/// Arm every cycle, platform only when the platform channel is due (the paper's slow channel).
class BothChannels : public Primitive {
 public:
  void enter(const Context&) override {}
  void desired_state(const Context& ctx, State& d) override {
    d.at(0, 0) = ctx.t;
    d.set_updated(0);
    if (ctx.channel_due(1)) {
      d.at(1, 0) = ctx.t;
      d.set_updated(1);
    }
  }
  int jump(const Context&) override { return kNoEvent; }
};

/// Platform only, every cycle.
class PlatformOnly : public Primitive {
 public:
  void enter(const Context&) override {}
  void desired_state(const Context& ctx, State& d) override {
    d.at(1, 2) = ctx.t;
    d.set_updated(1);
  }
  int jump(const Context&) override { return kNoEvent; }
};

/// Reports event `event` every cycle after `after_s` in the node.
class Pinger : public Primitive {
 public:
  Pinger(int event, double after_s) : event_(event), after_(after_s) {}
  void enter(const Context&) override {}
  void desired_state(const Context&, State&) override {}
  int jump(const Context& ctx) override { return ctx.t_node >= after_ ? event_ : kNoEvent; }
  int event_;
  double after_;
};

/// Throws from desired_state once t >= at_s.
class Thrower : public Primitive {
 public:
  explicit Thrower(double at_s) : at_(at_s) {}
  void enter(const Context&) override {}
  void desired_state(const Context& ctx, State& d) override {
    if (ctx.t >= at_) throw std::runtime_error("servo amplifier reports overcurrent");
    d.at(0, 0) = 0.1;
    d.set_updated(0);
  }
  int jump(const Context&) override { return kNoEvent; }
  double at_;
};

/// Writes a NaN into arm[2] once t >= at_s.
class NanMaker : public Primitive {
 public:
  explicit NanMaker(double at_s) : at_(at_s) {}
  void enter(const Context&) override {}
  void desired_state(const Context& ctx, State& d) override {
    for (int i = 0; i < 6; ++i) d.at(0, i) = 0.2;
    if (ctx.t >= at_) d.at(0, 2) = std::numeric_limits<double>::quiet_NaN();
    d.set_updated(0);
  }
  int jump(const Context&) override { return kNoEvent; }
  double at_;
};

/// Busy for `busy_s` of wall time in every cycle once t >= from_s.
class Slow : public Primitive {
 public:
  Slow(double from_s, double busy_s) : from_(from_s), busy_(busy_s) {}
  void enter(const Context&) override {}
  void desired_state(const Context& ctx, State&) override {
    if (ctx.t >= from_) std::this_thread::sleep_for(std::chrono::duration<double>(busy_));
  }
  int jump(const Context&) override { return kNoEvent; }
  double from_, busy_;
};

/// Returns an event index the type does not declare.
class BadJump : public Primitive {
 public:
  void enter(const Context&) override {}
  void desired_state(const Context&, State&) override {}
  int jump(const Context&) override { return 7; }
};

template <class P, class... A>
PrimitiveSpec simple_spec(const std::string& type, std::vector<std::string> events, A... args) {
  return {type, {}, std::move(events), [=](const BindContext&) {
            return std::make_unique<P>(args...);
          }};
}

}  // namespace mmca::runtime::test
