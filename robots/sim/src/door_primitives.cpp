#include "mmca/sim/door_primitives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "door_robot.hpp"
#include "mmca/sim/stay.hpp"

namespace mmca::sim {

namespace {
using namespace door_detail;  // the shared robot state and its types (door_robot.hpp)

constexpr double kDeg = M_PI / 180.0;
constexpr double kForceLimit = 60.0;  // N: Follow_Arc holds its reference above this force
// N: ... and above this tangential force (the door holding the handle back) it stops advancing
// and moves back along the arc at (f_t - kForceHold) / kTangentDamping: a tangential admittance
// that makes the reference follow a stuck door, so the force settles at kForceHold
constexpr double kForceHold = 40.0;
constexpr double kTangentDamping = 300;  // N s/m
constexpr double kRadialDamping = 300;   // N s/m: the radial admittance of Follow_Arc
constexpr double kLead = 0.15;           // m: how far the servo reference may lead the tool
constexpr double kRateSlack = 10.0;      // rad/s: |phi' - Speed| in Follow_Arc's library model
// m/s: Visual_Servo's library model e_i' = -Min_Approach + w_i, w_i in [kApproachLo, kApproachHi]
constexpr double kApproachLo = -0.57, kApproachHi = 0.93;
constexpr double kHandleFilter = 0.25;  // the servo's handle estimate: weight of a new sample

// Indices of the model variables a primitive exposes (-1: not in the program).
int variable(const BindContext& b, const char* name) {
  for (std::size_t v = 0; v < b.program.variables.size(); ++v) {
    if (b.program.variables[v].name == name) return static_cast<int>(v);
  }
  return -1;
}

class Exposed {
 public:
  Exposed(const BindContext& b, std::initializer_list<const char*> names) : x_(b.model_state) {
    for (const char* n : names) idx_.push_back(variable(b, n));
  }
  void set(std::size_t k, double v) {
    if (idx_[k] >= 0) x_[static_cast<std::size_t>(idx_[k])] = v;
  }

 private:
  std::span<double> x_;
  std::vector<int> idx_;
};

// The time over which a primitive's exposed value last changed (s): from the previous cycle's
// t to this one's. In simulated time that is the cycle period; against the wall clock a late
// wake-up makes it longer, and the interface has advanced the world by that much, so a measured
// rate is the change over this time (its mean over the interval lies in a model's rate set
// whenever the derivative does), not over the nominal period ctx.dt.
class RateClock {
 public:
  void start(const Context& ctx) { t_prev_ = ctx.t; }
  double elapsed(const Context& ctx) {
    const double h = ctx.t - t_prev_;
    t_prev_ = ctx.t;
    return h > 0.0 ? h : ctx.dt;  // a second call at the same t: no time, no change
  }

 private:
  double t_prev_ = 0.0;
};

[[noreturn]] void fault(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char msg[256];
  std::snprintf(msg, sizeof msg, fmt, a, b, c);
  throw std::runtime_error(msg);
}

// Position-based visual servoing of the grasp point (shared by Visual_Servo and Grasp_Object).
class Servo {
 public:
  void enter(DoorRobot& r) {
    ref_ = r.tool();
    lost_since_ = -1.0;
    sensed_ = false;
  }
  // Reads the latest camera sample into the handle's world estimate; false when there is none
  // or the handle is not visible (the estimate keeps the last one). The handle does not move
  // while the door is closed, so each new sample is low-pass filtered into the estimate (the
  // first one after entry taken as it is): camera noise then moves the servo error by
  // kHandleFilter of a sample's error, not all of it, in the cycle the sample arrives.
  bool sense(DoorRobot& r, double t) {
    robots::Vector3 h;
    double st = -1.0;
    if (!r.handle(t, h, leaf_, nullptr, &st)) return false;
    if (!sensed_ || st != sample_t_)
      handle_ = sensed_ ? handle_ + kHandleFilter * (h - handle_) : h;
    sample_t_ = st;
    sensed_ = true;
    return true;
  }
  // Returns false while the handle is not visible.
  bool cycle(DoorRobot& r, const Context& ctx, State& desired, double gain) {
    if (!sense(r, ctx.t)) {
      if (lost_since_ < 0.0) lost_since_ = ctx.t;
      if (ctx.t - lost_since_ > 1.0)
        fault("the handle is not visible to the camera (for %.1f s at t=%.2f s)",
              ctx.t - lost_since_, ctx.t);
      return false;
    }
    lost_since_ = -1.0;
    robots::Vector3 v = gain * (handle_ - ref_.topRightCorner<3, 1>());
    if (v.norm() > kServoSpeed) v *= kServoSpeed / v.norm();
    ref_.topRightCorner<3, 1>() += v * ctx.dt;
    // The reference leads the tool by at most kLead: out of reach it waits for the base.
    const robots::Vector3 lead = ref_.topRightCorner<3, 1>() - r.tool().topRightCorner<3, 1>();
    if (lead.norm() > kLead)
      ref_.topRightCorner<3, 1>() = r.tool().topRightCorner<3, 1>() + lead * (kLead / lead.norm());
    const bool arm_ok = r.solve_arm(ref_, desired);  // else hold: the base brings it closer
    Matrix4 at_handle = ref_;
    at_handle.topRightCorner<3, 1>() = handle_;
    r.help_with_base(ctx, desired, at_handle, arm_ok);
    return true;
  }
  // The servo error now (world axes, m): the handle's estimate minus the tool's current position
  // (the camera's latency compensated by the tool's motion since the sample).
  robots::Vector3 error_now(const DoorRobot& r) const {
    return handle_ - r.tool().topRightCorner<3, 1>();
  }

 private:
  Matrix4 ref_ = Matrix4::Identity();
  robots::Vector3 handle_ = robots::Vector3::Zero();
  Vector2 leaf_ = Vector2::UnitX();
  double lost_since_ = -1.0, sample_t_ = -1.0;
  bool sensed_ = false;  // a sample since entry
};

// The library's model (robots/lib/Puma560_XR4000.mmca): the exposed state is the servo error's
// magnitudes along the world axes (ex, ey, ez) = |e| and e0 = ex + ey + ez at entry; each moves at
// a rate -Min_Approach + w, w in [kApproachLo, kApproachHi] (else a fault: the run left the
// model), End_Position when every one is within Tolerance, then Out_Of_Reach when one of them is
// above e0 - Min_Approach (t_node - Grace), in that order, on the state the guards see.
class VisualServo final : public runtime::Primitive {
 public:
  VisualServo(std::shared_ptr<DoorRobot> r, const BindContext& b)
      : r_(std::move(r)),
        x_(b, {"ex", "ey", "ez", "e0"}),
        gain_(b.param("Gain").number),
        tol_(b.param("Tolerance").number),
        min_approach_(b.param("Min_Approach").number),
        grace_(b.param("Grace").number) {}
  void enter(const Context& ctx) override {
    r_->update(ctx);
    r_->world().command_gripper(0.0);
    servo_.enter(*r_);
    if (!servo_.sense(*r_, ctx.t))
      fault("Visual_Servo: the camera does not see the handle at entry (t=%.2f s)", ctx.t);
    e_ = servo_.error_now(*r_).cwiseAbs();
    e0_ = e_.sum();  // the model's ENTRY e0 = ex + ey + ez
    clock_.start(ctx);
    expose();
  }
  void desired_state(const Context& ctx, State& desired) override {
    r_->update(ctx);
    servo_.cycle(*r_, ctx, desired, gain_);
    const robots::Vector3 before = e_;
    e_ = servo_.error_now(*r_).cwiseAbs();
    // The model's rate set over this cycle, w_i = e_i' + Min_Approach in [kApproachLo,
    // kApproachHi] (at the default Min_Approach, |e_i'| <= 0.75 m/s): outside it the model does
    // not describe this run, so it stops here.
    const robots::Vector3 w =
        (e_ - before) / clock_.elapsed(ctx) + robots::Vector3::Constant(min_approach_);
    for (Eigen::Index axis = 0; axis < 3; ++axis)
      if (w[axis] < kApproachLo || w[axis] > kApproachHi)
        fault(
            "Visual_Servo: the servo error's magnitude moved at %.2f m/s along axis %.0f (0 x, "
            "1 y, 2 z), outside its model's rate set -Min_Approach + [-0.57, 0.93] m/s (t=%.2f "
            "s)",
            w[axis] - min_approach_, static_cast<double>(axis), ctx.t);
    expose();
  }
  // End_Position, then Out_Of_Reach (the model's guard: one magnitude above the progress bound
  // e0 - Min_Approach (t_node - Grace)), in the declared order. Out_Of_Reach is a
  // fault event: unmapped, the runtime stops.
  int jump(const Context& ctx) override {
    if (e_.x() <= tol_ && e_.y() <= tol_ && e_.z() <= tol_) return 0;
    if (e_.maxCoeff() > e0_ - min_approach_ * (ctx.t_node - grace_)) return 1;
    return runtime::kNoEvent;
  }

 private:
  void expose() {
    for (int i = 0; i < 3; ++i) x_.set(static_cast<std::size_t>(i), e_[i]);
    x_.set(3, e0_);
  }
  std::shared_ptr<DoorRobot> r_;
  Exposed x_;
  double gain_, tol_, min_approach_, grace_;
  Servo servo_;
  RateClock clock_;
  robots::Vector3 e_ = robots::Vector3::Zero();  // |servo error| per world axis, m
  double e0_ = 0.0;
};

class GraspObject final : public runtime::Primitive {
 public:
  GraspObject(std::shared_ptr<DoorRobot> r, const BindContext& b)
      : r_(std::move(r)), x_(b, {"g"}), rate_(b.param("Close_Rate").number) {}
  void enter(const Context& ctx) override {
    r_->update(ctx);
    servo_.enter(*r_);
    g_ = 0.0;
    closed_at_ = -1.0;
    had_grip_ = false;
  }
  void desired_state(const Context& ctx, State& desired) override {
    r_->update(ctx);
    if (!r_->world().grip()) servo_.cycle(*r_, ctx, desired, 2.0);  // stay on the handle
    g_ = std::min(1.0, g_ + rate_ * ctx.dt);
    if (g_ >= 1.0 && closed_at_ < 0.0) closed_at_ = ctx.t;
    r_->world().command_gripper(g_);
    x_.set(0, g_);
  }
  int jump(const Context& ctx) override {
    const bool grip = r_->world().grip();
    if (had_grip_ && !grip) return 1;  // Lost_Grip: it slipped
    had_grip_ = had_grip_ || grip;
    if (g_ >= 1.0 && grip) return 0;                                       // Got_Grip
    if (closed_at_ >= 0.0 && ctx.t - closed_at_ > 0.3 && !grip) return 1;  // closed on nothing
    return runtime::kNoEvent;
  }

 private:
  std::shared_ptr<DoorRobot> r_;
  Exposed x_;
  double rate_;
  Servo servo_;
  double g_ = 0.0, closed_at_ = -1.0;
  bool had_grip_ = false;
};

class FollowArc final : public runtime::Primitive {
 public:
  FollowArc(std::shared_ptr<DoorRobot> r, const BindContext& b)
      : r_(std::move(r)),
        x_(b, {"phi"}),
        radius_(b.param("Radius").number),
        angle_(b.param("Angle").number),
        speed_(b.param("Speed").number),
        min_speed_(b.param("Min_Speed").number),
        grace_(b.param("Grace").number) {}

  void enter(const Context& ctx) override {
    r_->update(ctx);
    entry_ = r_->tool();
    const robots::Vector3 p0 = entry_.topRightCorner<3, 1>();
    robots::Vector3 h;
    if (!r_->handle(ctx.t, h, l0_))
      fault("Follow_Arc: the camera does not see the door leaf at entry (t=%.2f s)", ctx.t);
    n0_ = r_->normal_towards_robot(l0_, p0);
    sigma_ = l0_.x() * n0_.y() - l0_.y() * n0_.x() > 0.0 ? 1.0 : -1.0;
    hinge_ = p0.head<2>() - radius_ * l0_;
    z_ = p0.z();
    phi_ref_ = 0.0;
    delta_ = 0.0;
    phi_ = 0.0;
    clock_.start(ctx);
    x_.set(0, 0.0);
  }

  void desired_state(const Context& ctx, State& desired) override {
    r_->update(ctx);
    if (!r_->world().grip())
      fault("Follow_Arc: the handle slipped out of the gripper at t=%.2f s (door at %.1f deg)",
            ctx.t, phi_ / kDeg);
    robots::Vector3 h;
    Vector2 l;
    const double before = phi_;
    if (r_->handle(ctx.t, h, l)) {
      phi_ = sigma_ * std::atan2(l0_.x() * l.y() - l0_.y() * l.x(), l0_.dot(l));
    }
    // The model's rate interval phi' = Speed + w, |w| <= kRateSlack: outside it the model does
    // not describe this run, so it stops here.
    const double phi_rate = (phi_ - before) / clock_.elapsed(ctx);
    if (std::abs(phi_rate - speed_) > kRateSlack)
      fault(
          "Follow_Arc: the measured door angle moved at %.2f rad/s, outside its model's rate "
          "interval Speed +- 10 rad/s (t=%.2f s)",
          phi_rate, ctx.t);
    const robots::Vector3 f = r_->wrist_force_world();
    // The door's resistance along the arc at the reference: the force on the gripper against
    // the opening direction t = d u / d phi (N; > 0 when the handle holds the gripper back).
    const double f_t = -f.head<2>().dot(std::cos(phi_ref_) * n0_ - std::sin(phi_ref_) * l0_);
    // The reference angle: at Speed, slower near the goal, held while the force is too high.
    double rate = 0.0;
    if (phi_ < angle_ && f.norm() < kForceLimit && f_t < kForceHold) {
      // Ramped up over the first second (the base starts with its acceleration limits), slowed
      // within 10 degrees of the goal.
      rate = speed_ * std::min(1.0, std::max(ctx.t_node, ctx.dt) / 1.0) *
             std::clamp((angle_ - phi_) / (10.0 * kDeg), 0.15, 1.0);
    }
    // Tangential compliance above kForceHold: the reference gives way along the arc (rad/s =
    // (m/s) / Radius), so a door that stops (stuck, at its stop) is not pushed harder.
    if (f_t > kForceHold) rate -= (f_t - kForceHold) / (kTangentDamping * radius_);
    phi_ref_ += rate * ctx.dt;
    const Vector2 u = std::cos(phi_ref_) * l0_ + std::sin(phi_ref_) * n0_;
    delta_ = std::clamp(delta_ + ctx.dt * f.head<2>().dot(u) / kRadialDamping, -0.3 * radius_,
                        0.3 * radius_);
    const Vector2 p = hinge_ + (radius_ + delta_) * u;
    Matrix4 target = entry_;
    target.topLeftCorner<3, 3>() = rot_z(sigma_ * phi_ref_) * entry_.topLeftCorner<3, 3>();
    target.topRightCorner<3, 1>() = robots::Vector3(p.x(), p.y(), z_);
    if (!r_->solve_arm(target, desired))
      fault("Follow_Arc: the arc point at %.1f deg is out of the arm's reach (t=%.2f s)",
            phi_ref_ / kDeg, ctx.t);
    // The base suggestion leads the reference by 1/gain of the automaton behavior's proportional
    // controller, which would otherwise trail a moving target by rate/gain.
    const double lead = phi_ref_ + rate / BehaviorParams{}.automaton_gain;
    const Vector2 ul = std::cos(lead) * l0_ + std::sin(lead) * n0_;
    const Vector2 nl = std::cos(lead) * n0_ - std::sin(lead) * l0_;
    const Vector2 pl = hinge_ + (radius_ + delta_) * ul;
    // At the goal the last suggestion goes out at once, without the lead: the base then holds
    // where the arm holds the handle.
    r_->suggest_base(ctx, desired, robots::Vector3(pl.x(), pl.y(), z_), -nl, phi_ >= angle_);
    x_.set(0, phi_);
  }

  // Ready, then Stalled (the model's guard: phi below the progress bound Min_Speed (t_node -
  // Grace)), in the declared order. Stalled is a fault event: unmapped, the runtime stops. It is
  // the primitive's only progress fault (a locked or stuck door): the bound grows without limit,
  // so a door that stops short of Angle is Stalled by t_node = Grace + Angle / Min_Speed.
  int jump(const Context& ctx) override {
    if (phi_ >= angle_) return 0;
    if (phi_ < min_speed_ * (ctx.t_node - grace_)) return 1;
    return runtime::kNoEvent;
  }

 private:
  std::shared_ptr<DoorRobot> r_;
  Exposed x_;
  double radius_, angle_, speed_, min_speed_, grace_;
  Matrix4 entry_ = Matrix4::Identity();
  Vector2 l0_ = Vector2::UnitX(), n0_ = Vector2::UnitY(), hinge_ = Vector2::Zero();
  double sigma_ = 1.0, z_ = 0.0, phi_ref_ = 0.0, delta_ = 0.0, phi_ = 0.0;
  RateClock clock_;
};

runtime::ParamSpec quantity(const char* name, ir::Dim dim) {
  return {name, ir::ParamKind::Quantity, dim};
}
}  // namespace

void register_door_primitives(runtime::PrimitiveRegistry& registry, SimInterface& sim) {
  register_door_primitives(registry, [&sim] { return &sim; });
}

std::unique_ptr<WorldRegistries> make_world_registries() {
  auto r = std::make_unique<WorldRegistries>();
  auto slot = r->created;
  r->interfaces.add("Puma560_XR4000", "sim", [slot](const runtime::InterfaceOptions& options) {
    auto sim = std::make_unique<SimInterface>(sim_config_from_options(options));
    *slot = sim.get();
    return sim;
  });
  r->primitives.add(stay_spec());
  register_door_primitives(r->primitives, [slot] { return *slot; });
  return r;
}

std::string world_path_for(const std::string& spec, const std::string& option) {
  if (option == "none") return "";
  if (!option.empty()) return option;
  const auto beside = std::filesystem::path(spec).parent_path() / "world.json";
  std::error_code ec;
  return std::filesystem::is_regular_file(beside, ec) ? beside.string() : std::string();
}

void register_door_primitives(runtime::PrimitiveRegistry& registry,
                              std::function<SimInterface*()> sim) {
  // One robot state per interface: the factories share it across the nodes of a program.
  struct Shared {
    SimInterface* sim = nullptr;
    std::shared_ptr<DoorRobot> robot;
  };
  auto shared = std::make_shared<Shared>();
  auto robot = [shared, sim = std::move(sim)](const BindContext& b) {
    SimInterface* s = sim();
    if (s == nullptr) throw runtime::BindError("the door primitives need the simulated interface");
    if (!shared->robot || shared->sim != s) {
      shared->robot = std::make_shared<DoorRobot>(*s, b);
      shared->sim = s;
    }
    return shared->robot;
  };
  const ir::Dim per_s{{0, 0, -1, 0}};
  runtime::PrimitiveSpec vs;
  vs.type = "Visual_Servo";
  vs.params = {{"Object", ir::ParamKind::Symbol, {}},
               quantity("Gain", per_s),
               quantity("Tolerance", ir::Dim::length()),
               quantity("Min_Approach", ir::Dim{{1, 0, -1, 0}}),
               quantity("Grace", ir::Dim::time()),
               // The model's ENTRY ex/ey/ez IN [0, Max_Error]: the runtime checks the exposed
               // errors against it after enter() (fault entry_range), so the primitive need not.
               quantity("Max_Error", ir::Dim::length())};
  vs.events = {"End_Position", "Out_Of_Reach"};
  vs.make = [robot](const BindContext& b) -> std::unique_ptr<runtime::Primitive> {
    return std::make_unique<VisualServo>(robot(b), b);
  };
  registry.add(std::move(vs));
  runtime::PrimitiveSpec go;
  go.type = "Grasp_Object";
  go.params = {{"Object", ir::ParamKind::Symbol, {}}, quantity("Close_Rate", per_s)};
  go.events = {"Got_Grip", "Lost_Grip"};
  go.make = [robot](const BindContext& b) -> std::unique_ptr<runtime::Primitive> {
    return std::make_unique<GraspObject>(robot(b), b);
  };
  registry.add(std::move(go));
  runtime::PrimitiveSpec fa;
  fa.type = "Follow_Arc";
  fa.params = {quantity("Radius", ir::Dim::length()), quantity("Angle", ir::Dim::angle()),
               quantity("Speed", ir::Dim{{0, 0, -1, 1}}),
               quantity("Min_Speed", ir::Dim{{0, 0, -1, 1}}), quantity("Grace", ir::Dim::time())};
  fa.events = {"Ready", "Stalled"};
  fa.make = [robot](const BindContext& b) -> std::unique_ptr<runtime::Primitive> {
    return std::make_unique<FollowArc>(robot(b), b);
  };
  registry.add(std::move(fa));
}

}  // namespace mmca::sim
