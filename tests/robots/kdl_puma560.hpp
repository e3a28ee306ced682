// The same arm as an Orocos KDL chain: the independent model the tests and bench_kinematics compare
// against. Each DH link becomes a segment Joint(RotZ) * Frame::DH(a, alpha, d, 0) carrying the
// link's rigid-body inertia (about its COM, in the segment's tip frame = DH frame i) and the
// reflected motor inertia G^2 Jm as the joint's own inertia (KDL's RNE adds inertia * qdd).
// The base and tool transforms become fixed segments.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "mmca/robots/arm_model.hpp"

namespace mmca::robots::testing {

inline KDL::Frame to_kdl(const Matrix4& t) {
  return KDL::Frame(KDL::Rotation(t(0, 0), t(0, 1), t(0, 2), t(1, 0), t(1, 1), t(1, 2), t(2, 0),
                                  t(2, 1), t(2, 2)),
                    KDL::Vector(t(0, 3), t(1, 3), t(2, 3)));
}

inline Matrix4 from_kdl(const KDL::Frame& f) {
  Matrix4 t = Matrix4::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t(r, c) = f.M(r, c);
    t(r, 3) = f.p(r);
  }
  return t;
}

inline KDL::Chain make_kdl_chain(const ArmModel& model) {
  KDL::Chain chain;
  if (!model.base().isIdentity(0)) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), to_kdl(model.base())));
  }
  for (int i = 0; i < kArmDof; ++i) {
    const ArmLink& l = model.link(i);
    const Matrix3& in = l.inertia.inertia_kgm2;
    const KDL::RigidBodyInertia inertia(
        l.inertia.mass_kg,
        KDL::Vector(l.inertia.com_m.x(), l.inertia.com_m.y(), l.inertia.com_m.z()),
        KDL::RotationalInertia(in(0, 0), in(1, 1), in(2, 2), in(0, 1), in(0, 2), in(1, 2)));
    chain.addSegment(KDL::Segment(
        KDL::Joint(KDL::Joint::RotZ, 1.0, l.dh.offset_rad, model.reflected_motor_inertia(i)),
        KDL::Frame::DH(l.dh.a_m, l.dh.alpha_rad, l.dh.d_m, 0.0), inertia));
  }
  if (!model.tool().isIdentity(0)) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), to_kdl(model.tool())));
  }
  return chain;
}

inline KDL::JntArray to_kdl(const Vector6& q) {
  KDL::JntArray a(kArmDof);
  for (int i = 0; i < kArmDof; ++i) a(static_cast<unsigned>(i)) = q(i);
  return a;
}

}  // namespace mmca::robots::testing
