// Recursive Newton-Euler inverse dynamics in link frames (Luh, Walker & Paul 1980) for standard DH
// links, the form of Corke's rne_dh:
//   forward, link i in frame i (R = Rz(theta_i) Rx(alpha_i) maps frame i to frame i-1,
//   p* = (a_i, d_i sin alpha_i, d_i cos alpha_i) is O_{i-1} -> O_i in frame i):
//     w_i   = R^T (w_{i-1} + z qd_i)
//     wd_i  = R^T (wd_{i-1} + z qdd_i + w_{i-1} x z qd_i)
//     vd_i  = wd_i x p* + w_i x (w_i x p*) + R^T vd_{i-1},       vd_0 = -g (base frame)
//     vc_i  = wd_i x r_i + w_i x (w_i x r_i) + vd_i
//     F_i = m_i vc_i,   N_i = I_i wd_i + w_i x (I_i w_i)
//   backward:
//     f_i = R_{i+1} f_{i+1} + F_i
//     n_i = R_{i+1} n_{i+1} + p*_i x (R_{i+1} f_{i+1}) + (p*_i + r_i) x F_i + N_i
//     tau_i = n_i . (R_i^T z) + G_i^2 Jm_i qdd_i [+ friction]
// R and R^T are applied as two plane rotations each (no 3x3 matrices are formed).
#include "mmca/robots/dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "fast_trig.hpp"
#include "internal.hpp"

namespace mmca::robots {

using detail::check_finite;

namespace {

// R^T v with R = Rz(theta) Rx(alpha).
inline Vector3 rot_t(double c, double s, double ca, double sa, const Vector3& v) {
  const double u0 = c * v.x() + s * v.y();
  const double u1 = -s * v.x() + c * v.y();
  return Vector3(u0, ca * u1 + sa * v.z(), -sa * u1 + ca * v.z());
}

// R v with R = Rz(theta) Rx(alpha).
inline Vector3 rot(double c, double s, double ca, double sa, const Vector3& v) {
  const double u1 = ca * v.y() - sa * v.z();
  const double u2 = sa * v.y() + ca * v.z();
  return Vector3(c * v.x() - s * u1, s * v.x() + c * u1, u2);
}

void set_trig(const ArmModel& model, ArmData& data, const Vector6& q) {
  Eigen::Array<double, kArmDof, 1> theta;
  for (int i = 0; i < kArmDof; ++i) theta(i) = q(i) + model.link(i).dh.offset_rad;
  Eigen::Array<double, kArmDof, 1> s;
  Eigen::Array<double, kArmDof, 1> c;
  detail::fast_sincos(theta, s, c);
  for (int i = 0; i < kArmDof; ++i) {
    data.cos_theta[static_cast<std::size_t>(i)] = c(i);
    data.sin_theta[static_cast<std::size_t>(i)] = s(i);
  }
}

// The base-frame acceleration that stands for gravity: vd_0 = -R_base^T g_world.
Vector3 base_acceleration(const ArmModel& model, bool with_gravity) {
  if (!with_gravity) return Vector3::Zero();
  return -(model.base().topLeftCorner<3, 3>().transpose() * model.gravity());
}

// RNE with data.cos_theta / sin_theta already set. Writes tau.
void rne_core(const ArmModel& model, ArmData& data, const Vector6& qd, const Vector6& qdd,
              const Vector3& vd0, bool motor_inertia, bool friction, Vector6& tau) {
  Vector3 w = Vector3::Zero();
  Vector3 wd = Vector3::Zero();
  Vector3 vd = vd0;
  for (int i = 0; i < kArmDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const ArmLink& l = model.link(i);
    const double c = data.cos_theta[k];
    const double s = data.sin_theta[k];
    const double ca = model.cos_alpha(i);
    const double sa = model.sin_alpha(i);
    const Vector3 pstar(l.dh.a_m, l.dh.d_m * sa, l.dh.d_m * ca);
    // w_{i-1} x (0, 0, qd) = (w1 qd, -w0 qd, 0)
    const Vector3 wd_prev(wd.x() + w.y() * qd(i), wd.y() - w.x() * qd(i), wd.z() + qdd(i));
    const Vector3 w_prev(w.x(), w.y(), w.z() + qd(i));
    w = rot_t(c, s, ca, sa, w_prev);
    wd = rot_t(c, s, ca, sa, wd_prev);
    vd = wd.cross(pstar) + w.cross(w.cross(pstar)) + rot_t(c, s, ca, sa, vd);
    const Vector3& r = l.inertia.com_m;
    const Vector3 vc = wd.cross(r) + w.cross(w.cross(r)) + vd;
    const Matrix3& inertia = l.inertia.inertia_kgm2;
    data.force[k] = l.inertia.mass_kg * vc;
    data.torque[k] = inertia * wd + w.cross(inertia * w);
  }
  Vector3 f = Vector3::Zero();
  Vector3 n = Vector3::Zero();
  for (int i = kArmDof - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    const ArmLink& l = model.link(i);
    const double ca = model.cos_alpha(i);
    const double sa = model.sin_alpha(i);
    const Vector3 pstar(l.dh.a_m, l.dh.d_m * sa, l.dh.d_m * ca);
    Vector3 f_child = Vector3::Zero();
    Vector3 n_child = Vector3::Zero();
    if (i + 1 < kArmDof) {  // bring link i+1's reaction into frame i
      const auto kc = k + 1;
      const double cc = data.cos_theta[kc];
      const double sc = data.sin_theta[kc];
      f_child = rot(cc, sc, model.cos_alpha(i + 1), model.sin_alpha(i + 1), f);
      n_child = rot(cc, sc, model.cos_alpha(i + 1), model.sin_alpha(i + 1), n);
    }
    f = f_child + data.force[k];
    n = n_child + pstar.cross(f_child) + (pstar + l.inertia.com_m).cross(data.force[k]) +
        data.torque[k];
    // Joint i turns about z_{i-1}, which in frame i is (0, sin alpha_i, cos alpha_i).
    double t = n.y() * sa + n.z() * ca;
    if (motor_inertia) t += model.reflected_motor_inertia(i) * qdd(i);
    if (friction) {
      const Drive& d = l.drive;
      const double g = std::abs(d.gear_ratio);
      t += g * g * d.viscous_Nms_per_rad * qd(i);
      if (qd(i) > 0) t += g * d.coulomb_pos_Nm;
      if (qd(i) < 0) t += g * d.coulomb_neg_Nm;
    }
    tau(i) = t;
  }
}

}  // namespace

const Vector6& rne(const ArmModel& model, ArmData& data, const Vector6& q, const Vector6& qd,
                   const Vector6& qdd, const DynamicsOptions& options) {
  check_finite(q, "rne: q");
  check_finite(qd, "rne: qd");
  check_finite(qdd, "rne: qdd");
  set_trig(model, data, q);
  rne_core(model, data, qd, qdd, base_acceleration(model, options.gravity), options.motor_inertia,
           options.friction, data.tau);
  return data.tau;
}

const Matrix6& inertia(const ArmModel& model, ArmData& data, const Vector6& q) {
  check_finite(q, "inertia: q");
  set_trig(model, data, q);
  const Vector6 zero = Vector6::Zero();
  Vector6 unit = Vector6::Zero();
  Vector6 column;
  for (int j = 0; j < kArmDof; ++j) {
    unit(j) = 1;
    rne_core(model, data, zero, unit, Vector3::Zero(), true, false, column);
    data.inertia.col(j) = column;
    unit(j) = 0;
  }
  // M is symmetric in exact arithmetic; average away the round-off.
  data.inertia = (0.5 * (data.inertia + data.inertia.transpose())).eval();
  return data.inertia;
}

const Vector6& gravity_torque(const ArmModel& model, ArmData& data, const Vector6& q) {
  check_finite(q, "gravity: q");
  set_trig(model, data, q);
  const Vector6 zero = Vector6::Zero();
  rne_core(model, data, zero, zero, base_acceleration(model, true), false, false, data.gravity);
  return data.gravity;
}

const Vector6& coriolis(const ArmModel& model, ArmData& data, const Vector6& q, const Vector6& qd) {
  check_finite(q, "coriolis: q");
  check_finite(qd, "coriolis: qd");
  set_trig(model, data, q);
  const Vector6 zero = Vector6::Zero();
  rne_core(model, data, qd, zero, Vector3::Zero(), false, false, data.coriolis);
  return data.coriolis;
}

Vector6 friction_torque(const ArmModel& model, const Vector6& qd) {
  check_finite(qd, "friction: qd");
  Vector6 t;
  for (int i = 0; i < kArmDof; ++i) {
    const Drive& d = model.link(i).drive;
    const double g = std::abs(d.gear_ratio);
    t(i) = g * g * d.viscous_Nms_per_rad * qd(i);
    if (qd(i) > 0) t(i) += g * d.coulomb_pos_Nm;
    if (qd(i) < 0) t(i) += g * d.coulomb_neg_Nm;
  }
  return t;
}

const Vector6& forward_dynamics(const ArmModel& model, ArmData& data, const Vector6& q,
                                const Vector6& qd, const Vector6& tau,
                                const DynamicsOptions& options) {
  check_finite(q, "forward_dynamics: q");
  check_finite(qd, "forward_dynamics: qd");
  check_finite(tau, "forward_dynamics: tau");
  inertia(model, data, q);  // also sets the trigonometric cache for q
  const Vector6 zero = Vector6::Zero();
  rne_core(model, data, qd, zero, base_acceleration(model, options.gravity), false,
           options.friction, data.bias);
  if (!options.motor_inertia) {
    for (int i = 0; i < kArmDof; ++i) data.inertia(i, i) -= model.reflected_motor_inertia(i);
  }
  data.inertia_llt.compute(data.inertia);
  if (data.inertia_llt.info() != Eigen::Success) {
    throw std::runtime_error("forward_dynamics: the inertia matrix is not positive definite");
  }
  data.qdd = data.inertia_llt.solve(tau - data.bias);
  return data.qdd;
}

}  // namespace mmca::robots
