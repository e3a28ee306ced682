#include "mmca/robots/xr4000.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mmca::robots {

namespace {

void require_positive(double v, const char* field) {
  if (!std::isfinite(v) || !(v > 0)) {
    throw std::invalid_argument(std::string("XR4000 parameter ") + field +
                                " must be finite and positive, got " + std::to_string(v));
  }
}

}  // namespace

Xr4000Model::Xr4000Model(const Xr4000Params& params) : params_(params) {
  require_positive(params_.mass_kg, "mass_kg");
  require_positive(params_.radius_m, "radius_m");
  require_positive(params_.yaw_inertia_kgm2, "yaw_inertia_kgm2");
  for (int i = 0; i < 3; ++i) {
    require_positive(params_.max_velocity(i), "max_velocity");
    require_positive(params_.max_acceleration(i), "max_acceleration");
  }
  if (!params_.mount_m.allFinite()) {
    throw std::invalid_argument("XR4000 parameter mount_m must be finite");
  }
  mount_ = make_translation(params_.mount_m.x(), params_.mount_m.y(), params_.mount_m.z());
}

Matrix4 Xr4000Model::base_transform(const Vector3& pose) {
  if (!pose.allFinite()) {
    throw std::invalid_argument("XR4000 base pose (x, y, theta) must be 3 finite numbers");
  }
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  Matrix4 t = Matrix4::Identity();
  t(0, 0) = c;
  t(0, 1) = -s;
  t(1, 0) = s;
  t(1, 1) = c;
  t(0, 3) = pose.x();
  t(1, 3) = pose.y();
  return t;
}

Vector3 Xr4000Model::world_to_base_velocity(const Vector3& pose, const Vector3& world_velocity) {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  return Vector3(c * world_velocity.x() + s * world_velocity.y(),
                 -s * world_velocity.x() + c * world_velocity.y(), world_velocity.z());
}

Vector3 Xr4000Model::base_to_world_velocity(const Vector3& pose, const Vector3& base_velocity) {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  return Vector3(c * base_velocity.x() - s * base_velocity.y(),
                 s * base_velocity.x() + c * base_velocity.y(), base_velocity.z());
}

bool Xr4000Model::within_velocity_limits(const Vector3& base_velocity, double tol) const {
  return ((base_velocity.cwiseAbs() - params_.max_velocity).array() <= tol).all();
}

bool Xr4000Model::within_acceleration_limits(const Vector3& base_acceleration, double tol) const {
  return ((base_acceleration.cwiseAbs() - params_.max_acceleration).array() <= tol).all();
}

Vector3 Xr4000Model::saturate_velocity(const Vector3& base_velocity) const {
  double scale = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double v = std::abs(base_velocity(i));
    if (v > params_.max_velocity(i)) scale = std::min(scale, params_.max_velocity(i) / v);
  }
  return scale * base_velocity;
}

}  // namespace mmca::robots
