// Independent reference formulas for the robots tests, written from the textbook definitions and
// sharing no code with robots/src: plain 4x4 DH products, link Jacobians, the Lagrangian inertia
// matrix, Christoffel-symbol Coriolis terms and potential-energy gravity (finite differences).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <random>

#include "mmca/robots/arm_model.hpp"

namespace mmca::robots::testing {

/// A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) as a dense product of four elementary transforms.
inline Matrix4 dh_matrix(double a, double alpha, double d, double theta) {
  Matrix4 rz = Matrix4::Identity();
  rz(0, 0) = std::cos(theta);
  rz(0, 1) = -std::sin(theta);
  rz(1, 0) = std::sin(theta);
  rz(1, 1) = std::cos(theta);
  Matrix4 tz = Matrix4::Identity();
  tz(2, 3) = d;
  Matrix4 tx = Matrix4::Identity();
  tx(0, 3) = a;
  Matrix4 rx = Matrix4::Identity();
  rx(1, 1) = std::cos(alpha);
  rx(1, 2) = -std::sin(alpha);
  rx(2, 1) = std::sin(alpha);
  rx(2, 2) = std::cos(alpha);
  return rz * tz * tx * rx;
}

/// world <- frame i for i = 0..6 by dense products (frame 0 = base).
inline std::array<Matrix4, 7> reference_frames(const ArmModel& m, const Vector6& q) {
  std::array<Matrix4, 7> f;
  f[0] = m.base();
  for (int i = 0; i < 6; ++i) {
    const DhLink& l = m.link(i).dh;
    f[static_cast<std::size_t>(i) + 1] =
        f[static_cast<std::size_t>(i)] * dh_matrix(l.a_m, l.alpha_rad, l.d_m, q(i) + l.offset_rad);
  }
  return f;
}

inline Matrix4 reference_fk(const ArmModel& m, const Vector6& q) {
  return reference_frames(m, q)[6] * m.tool();
}

/// Joint-space inertia from the kinetic energy: sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i
/// (Jv_i, Jw_i the Jacobians of link i's centre of mass and angular velocity) + diag(G^2 Jm).
inline Matrix6 lagrangian_inertia(const ArmModel& m, const Vector6& q) {
  const auto f = reference_frames(m, q);
  Matrix6 mass = Matrix6::Zero();
  for (int i = 1; i <= 6; ++i) {
    const ArmLink& l = m.link(i - 1);
    const Matrix3 r = f[static_cast<std::size_t>(i)].topLeftCorner<3, 3>();
    const Vector3 c = f[static_cast<std::size_t>(i)].topRightCorner<3, 1>() + r * l.inertia.com_m;
    Eigen::Matrix<double, 3, 6> jv = Eigen::Matrix<double, 3, 6>::Zero();
    Eigen::Matrix<double, 3, 6> jw = Eigen::Matrix<double, 3, 6>::Zero();
    for (int j = 0; j < i; ++j) {
      const Vector3 z = f[static_cast<std::size_t>(j)].block<3, 1>(0, 2);
      const Vector3 o = f[static_cast<std::size_t>(j)].block<3, 1>(0, 3);
      jv.col(j) = z.cross(c - o);
      jw.col(j) = z;
    }
    mass += l.inertia.mass_kg * jv.transpose() * jv +
            jw.transpose() * r * l.inertia.inertia_kgm2 * r.transpose() * jw;
  }
  for (int j = 0; j < 6; ++j) {
    const Drive& d = m.link(j).drive;
    mass(j, j) += d.gear_ratio * d.gear_ratio * d.motor_inertia_kgm2;
  }
  return mass;
}

/// Potential energy V(q) = -sum_i m_i g . c_i (J).
inline double potential_energy(const ArmModel& m, const Vector6& q) {
  const auto f = reference_frames(m, q);
  double v = 0;
  for (int i = 1; i <= 6; ++i) {
    const ArmLink& l = m.link(i - 1);
    const Vector3 c = (f[static_cast<std::size_t>(i)] * l.inertia.com_m.homogeneous()).head<3>();
    v -= l.inertia.mass_kg * m.gravity().dot(c);
  }
  return v;
}

/// g(q) = dV/dq by central differences.
inline Vector6 lagrangian_gravity(const ArmModel& m, const Vector6& q, double h = 1e-6) {
  Vector6 g;
  for (int k = 0; k < 6; ++k) {
    Vector6 qp = q;
    Vector6 qm = q;
    qp(k) += h;
    qm(k) -= h;
    g(k) = (potential_energy(m, qp) - potential_energy(m, qm)) / (2 * h);
  }
  return g;
}

/// C(q, qd) qd from the Christoffel symbols of the first kind of M,
///   c_k = sum_ij 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) qd_i qd_j,
/// with dM/dq_i by central differences.
inline Vector6 lagrangian_coriolis(const ArmModel& m, const Vector6& q, const Vector6& qd,
                                   double h = 1e-6) {
  std::array<Matrix6, 6> dm;
  for (int i = 0; i < 6; ++i) {
    Vector6 qp = q;
    Vector6 qm = q;
    qp(i) += h;
    qm(i) -= h;
    dm[static_cast<std::size_t>(i)] =
        (lagrangian_inertia(m, qp) - lagrangian_inertia(m, qm)) / (2 * h);
  }
  Vector6 c = Vector6::Zero();
  for (int k = 0; k < 6; ++k) {
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        const double gamma =
            0.5 * (dm[static_cast<std::size_t>(i)](k, j) + dm[static_cast<std::size_t>(j)](k, i) -
                   dm[static_cast<std::size_t>(k)](i, j));
        c(k) += gamma * qd(i) * qd(j);
      }
    }
  }
  return c;
}

/// A configuration drawn uniformly within the joint limits.
inline Vector6 random_within_limits(const ArmModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Vector6 q;
  for (int i = 0; i < 6; ++i) {
    const JointLimit& l = m.link(i).limit;
    q(i) = l.lower_rad + unit(rng) * (l.upper_rad - l.lower_rad);
  }
  return q;
}

inline Vector6 random_vector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector6 v;
  for (int i = 0; i < 6; ++i) v(i) = u(rng);
  return v;
}

/// A rigid transform from a random rotation (unit quaternion) and translation.
inline Matrix4 random_transform(std::mt19937_64& rng, double reach) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond quat(n(rng), n(rng), n(rng), n(rng));
  quat.normalize();
  std::uniform_real_distribution<double> u(-reach, reach);
  return make_transform(quat.toRotationMatrix(), Vector3(u(rng), u(rng), u(rng)));
}

/// Rotation error as the angle of R_a^T R_b (rad).
inline double rotation_angle_between(const Matrix3& a, const Matrix3& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace mmca::robots::testing
