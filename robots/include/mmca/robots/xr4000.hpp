// The Nomad XR4000 holonomic base: its planar pose (x, y, theta), velocity and acceleration limits,
// mass and yaw inertia, and the constant, purely translational mount from the base to the arm
// (the seed paper's T2, "corresponding to the height of the XR4000").
//
// No published XR4000 dimensions were at hand: every default below is an ASSUMPTION, marked as
// such, and each is a parameter of Xr4000Params so that a measured robot replaces it.
#pragma once

#include "mmca/robots/types.hpp"

namespace mmca::robots {

struct Xr4000Params {
  /// ASSUMED: total mass of the base with batteries (a large indoor base of its class).
  double mass_kg = 160.0;
  /// ASSUMED: radius of the cylindrical body; the yaw inertia below is that of a uniform disc.
  double radius_m = 0.31;
  /// ASSUMED: yaw inertia about the vertical axis through the base origin, 1/2 m r^2.
  double yaw_inertia_kgm2 = 0.5 * 160.0 * 0.31 * 0.31;
  /// ASSUMED: per-axis limits in the base frame: vx, vy (m/s), wz (rad/s).
  Vector3 max_velocity = Vector3(1.0, 1.0, 1.5);
  /// ASSUMED: per-axis limits in the base frame: ax, ay (m/s^2), alpha_z (rad/s^2).
  Vector3 max_acceleration = Vector3(1.0, 1.0, 2.0);
  /// ASSUMED: T2, base origin (on the floor, on the vertical axis) to the Puma's frame 0; the
  /// height of the top plate on which the arm stands.
  Vector3 mount_m = Vector3(0.0, 0.0, 0.84);
};

/// Immutable model of the base. Coordinates (x_m, y_m, theta_rad) are the pose of the base frame in
/// the world; the world's z is vertical, the base moves in the world's xy plane.
class Xr4000Model {
 public:
  /// Validates the parameters (finite, positive mass, inertia and limits); throws
  /// std::invalid_argument naming the offending field.
  explicit Xr4000Model(const Xr4000Params& params = {});

  const Xr4000Params& params() const { return params_; }
  /// T1: world <- base frame for pose (x, y, theta).
  static Matrix4 base_transform(const Vector3& pose);
  /// T2: base frame <- arm frame 0, a pure translation.
  const Matrix4& mount() const { return mount_; }

  /// World-frame velocity (xd, yd, thetad) expressed in the base frame (vx, vy, wz).
  static Vector3 world_to_base_velocity(const Vector3& pose, const Vector3& world_velocity);
  static Vector3 base_to_world_velocity(const Vector3& pose, const Vector3& base_velocity);

  /// True when every axis is within max_velocity (base frame), widened by tol.
  bool within_velocity_limits(const Vector3& base_velocity, double tol = 0) const;
  bool within_acceleration_limits(const Vector3& base_acceleration, double tol = 0) const;
  /// The base-frame velocity scaled down uniformly (direction kept) until every axis is within
  /// its limit; unchanged when it already is.
  Vector3 saturate_velocity(const Vector3& base_velocity) const;

 private:
  Xr4000Params params_;
  Matrix4 mount_;
};

}  // namespace mmca::robots
