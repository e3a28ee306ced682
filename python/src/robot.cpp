// mmca.robot: the Puma 560 of mmca::robots on numpy arrays. Every function takes one
// configuration (shape (6,)) or a batch (shape (N, 6)) and returns the matching shape: fk
// (4, 4) or (N, 4, 4) transforms (m), jacobian (6, 6) rows vx vy vz wx wy wz, rne/gravity (6,)
// torques (N m), inertia (6, 6) (kg m^2). Non-finite input raises ValueError.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "convert.hpp"
#include "mmca/robots/robots.hpp"

namespace mmca::python {
namespace {

using namespace mmca::robots;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

const ArmModel& puma() {
  static const ArmModel model = make_puma560();
  return model;
}

// The number of configurations in `a` (shape (6,) -> 1, (N, 6) -> N), or ValueError.
py::ssize_t batch_size(const Array& a, const char* what) {
  if (a.ndim() == 1 && a.shape(0) == kArmDof) return 1;
  if (a.ndim() == 2 && a.shape(1) == kArmDof) return a.shape(0);
  throw py::value_error(std::string(what) + ": expected shape (6,) or (N, 6)");
}

Vector6 row(const Array& a, py::ssize_t i) {
  return Eigen::Map<const Vector6>(a.data() + i * kArmDof);
}

// Applies f (configuration index -> fixed-size Eigen result) to every configuration.
template <int Rows, int Cols, typename F>
py::array_t<double> map_batch(const Array& q, const char* what, F f) {
  const py::ssize_t n = batch_size(q, what);
  std::vector<py::ssize_t> shape;
  if (q.ndim() == 2) shape.push_back(n);
  shape.push_back(Rows);
  if (Cols > 1) shape.push_back(Cols);
  py::array_t<double> out(shape);
  double* dst = out.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const Eigen::Matrix<double, Rows, Cols> r = f(i);
    // numpy is row-major, Eigen column-major by default: copy element by element.
    for (int a = 0; a < Rows; ++a)
      for (int b = 0; b < Cols; ++b) dst[(i * Rows + a) * Cols + b] = r(a, b);
  }
  return out;
}

py::dict solution(const IkSolution& s) {
  py::dict d;
  d["q"] = py::array_t<double>(kArmDof, s.q.data());
  d["branch"] = s.branch.name();
  d["within_limits"] = s.within_limits;
  return d;
}

Matrix4 transform(const Array& t) {
  if (t.ndim() != 2 || t.shape(0) != 4 || t.shape(1) != 4)
    throw py::value_error("ik: the target must be a 4x4 transform");
  Matrix4 m;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) m(a, b) = t.at(a, b);
  return m;
}

// ik(T): every solution within the joint limits (all=True: every real one); with near=q the one
// nearest q as a dict with its distance. Unreachable targets raise ValueError with the reason.
py::object ik_py(const Array& t, std::optional<Array> near, bool all) {
  const Matrix4 target = transform(t);
  IkSolutions sols;
  if (near) {
    if (batch_size(*near, "ik near") != 1) throw py::value_error("ik: near must have shape (6,)");
    const Vector6 q_near = row(*near, 0);
    const IkResult r = ik_nearest(puma(), target, q_near);
    if (r.status != IkStatus::kOk)
      throw py::value_error("ik: " + to_string(r.status) + ": " + r.message);
    py::dict d;
    d["q"] = py::array_t<double>(kArmDof, r.q.data());
    d["branch"] = r.branch.name();
    d["distance"] = r.distance_rad;
    d["wrist_singular"] = r.wrist_singular;
    return d;
  }
  ik(puma(), target, sols);
  if (sols.status == IkStatus::kUnreachable || sols.status == IkStatus::kInvalidPose ||
      sols.status == IkStatus::kUnsupportedModel)
    throw py::value_error("ik: " + to_string(sols.status) + ": " + sols.message);
  py::list out;
  for (int i = 0; i < sols.count; ++i) {
    const IkSolution& s = sols.solutions[static_cast<std::size_t>(i)];
    if (all || s.within_limits) out.append(solution(s));
  }
  return out;
}

}  // namespace

void bind_robot(py::module_& m) {
  m.def(
      "fk",
      [](const Array& q) {
        ArmData d(puma());
        return map_batch<4, 4>(q, "fk", [&](py::ssize_t i) { return fk(puma(), d, row(q, i)); });
      },
      py::arg("q"), "world <- tool transform(s), m; q in rad");
  m.def(
      "jacobian",
      [](const Array& q, const std::string& frame) {
        if (frame != "base" && frame != "tool")
          throw py::value_error("jacobian: frame must be 'base' or 'tool'");
        const JacobianFrame f = frame == "tool" ? JacobianFrame::kTool : JacobianFrame::kBase;
        ArmData d(puma());
        return map_batch<6, 6>(q, "jacobian",
                               [&](py::ssize_t i) { return jacobian(puma(), d, row(q, i), f); });
      },
      py::arg("q"), py::arg("frame") = "base",
      "geometric Jacobian(s), rows vx vy vz wx wy wz (m/s, rad/s per rad/s)");
  m.def(
      "rne",
      [](const Array& q, const Array& qd, const Array& qdd, bool gravity, bool friction) {
        const py::ssize_t n = batch_size(q, "rne q");
        if (batch_size(qd, "rne qd") != n || batch_size(qdd, "rne qdd") != n ||
            qd.ndim() != q.ndim() || qdd.ndim() != q.ndim())
          throw py::value_error("rne: q, qd and qdd must have the same shape");
        DynamicsOptions o;
        o.gravity = gravity;
        o.friction = friction;
        ArmData d(puma());
        return map_batch<6, 1>(q, "rne", [&](py::ssize_t i) {
          return rne(puma(), d, row(q, i), row(qd, i), row(qdd, i), o);
        });
      },
      py::arg("q"), py::arg("qd"), py::arg("qdd"), py::arg("gravity") = true,
      py::arg("friction") = false, "inverse dynamics: joint torques (N m)");
  m.def(
      "inertia",
      [](const Array& q) {
        ArmData d(puma());
        return map_batch<6, 6>(q, "inertia",
                               [&](py::ssize_t i) { return inertia(puma(), d, row(q, i)); });
      },
      py::arg("q"), "joint-space inertia matrix M(q), kg m^2");
  m.def(
      "gravity",
      [](const Array& q) {
        ArmData d(puma());
        return map_batch<6, 1>(q, "gravity",
                               [&](py::ssize_t i) { return gravity_torque(puma(), d, row(q, i)); });
      },
      py::arg("q"), "gravity torque g(q), N m");
  m.def("ik", &ik_py, py::arg("T"), py::arg("near") = py::none(), py::arg("all") = false,
        "closed-form inverse kinematics of a 4x4 target (m)");
  py::dict named;
  for (const char* name : {"qz", "qr", "qs", "qn"}) {
    Vector6 q;
    puma560::named_configuration(name, q);
    named[name] = py::array_t<double>(kArmDof, q.data());
  }
  m.attr("configurations") = named;
  m.attr("dof") = kArmDof;
}

}  // namespace mmca::python
