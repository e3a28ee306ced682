// The door-opening primitives of robots/lib/Puma560_XR4000.mmca in C++, on the simulated robot
// with its door world (door_world.hpp): they read the wrist camera, the gripper's grip detector
// and the wrist force, command the gripper, and suggest a base pose through the platform
// channel (the running automaton is one of the base's behaviors, base_behaviors.hpp).
//
// Shared by all three: the base pose estimate (the `predict` estimator: odometry carried forward
// with the commanded twist, base_estimator.hpp), the tool's estimated world pose
// T1(est) T2 T3(q), a short history of it (to place a camera sample taken `latency` ago), and the
// arm's joints from the closed-form IK of a world-frame grasp target (the nearest branch; the
// arm's setpoint moves towards it within 1.5 rad/s and, per joint, an acceleration of half the
// torque limit over the joint's inertia, and slows to rest where there is none), so
// that the arm compensates the base's motion as Stay does (or, with the primitive option
// compensation=null_space, the null-space resolution of eq. (1), null_space.hpp). Follow_Arc's
// base suggestion puts the base where the grasp point sits at the arm's comfortable offset (the
// start configuration's grasp point in the base frame), facing the leaf.
//
//   Visual_Servo (Object, Gain, Tolerance, Min_Approach, Grace, Max_Error): position-based visual
//   servoing
//     of the grasp point onto the handle (its world position from the camera samples, low-pass
//     filtered); the reference moves as p' = sat(Gain (p_handle - p), 0.25 m/s), at most 0.15 m
//     ahead of the tool; the base helps with the base part of a weighted redundancy resolution
//     of the nine coordinates (weighted_rates), its weight rising as the handle leaves the arm's
//     comfortable radius; exposes the library model's state: the servo error's magnitudes
//     (ex, ey, ez) = |p_handle - p_tool| along the world axes and e0 = ex + ey + ez at entry;
//     End_Position when every one is within Tolerance, then the fault event Out_Of_Reach when one
//     is above e0 - Min_Approach (t_node - Grace) (the model's guards, in their order). Faults:
//     the handle not visible at entry or for 1 s; one of ex, ey, ez moving at a rate outside the
//     model's rate set -Min_Approach + [-0.57, 0.93] m/s over a cycle (+-0.75 m/s at the default);
//     and (the runtime's check of the model's ENTRY ... IN [0, Max_Error]) an error above
//     Max_Error along one axis at entry: fault entry_range.
//   Grasp_Object (Object, Close_Rate): keeps servoing onto the handle and closes the gripper with
//     g' = Close_Rate (exposes g); Got_Grip when g >= 1 and the grip detector reports a firm
//     grip; Lost_Grip when g >= 1 and no grip 0.3 s later, or a grip lost.
//   Follow_Arc (Radius, Angle, Speed, Min_Speed, Grace): the arc about the hinge estimate h = p0 -
//   Radius l0 (p0
//     the grasp point, l0 the leaf direction from the camera at entry); the reference angle
//     advances at Speed (slowed within 10 degrees of the goal, held while the handle force is
//     above 60 N and above 40 N of tangential force f_t, beyond which it gives way along the
//     arc at (f_t - 40 N) / (300 N s/m)); Cartesian compliance in the radial direction: the
//     reference radius moves by delta' = f_r / B (B = 300 N s/m, f_r the radial wrist force);
//     exposes phi = the door angle the camera measures (the leaf's turn since entry); Ready when
//     phi >= Angle, then the fault event Stalled when phi < Min_Speed (t_node - Grace) (the model's
//     guards, in their order: a locked or stuck door; no other progress fault). Faults: the handle
//     slipped out of the fingers; phi moving outside Speed +- 10 rad/s over a cycle; the arc point
//     out of reach.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "mmca/runtime/registry.hpp"
#include "mmca/sim/sim_interface.hpp"

namespace mmca::sim {

/// Registers Visual_Servo, Grasp_Object and Follow_Arc bound to `sim` (which must have a world
/// and outlive the registry's use) into `registry`, replacing nothing: throws
/// std::invalid_argument if a type is already registered there.
void register_door_primitives(runtime::PrimitiveRegistry& registry, SimInterface& sim);
/// The same, bound to whatever `sim()` returns when a program is bound (the interface a
/// registry's factory created last; null is a BindError).
void register_door_primitives(runtime::PrimitiveRegistry& registry,
                              std::function<SimInterface*()> sim);

/// Registries for a run in a world: the simulated interface (its factory remembers the
/// instance), Stay, and the door primitives bound to that instance.
struct WorldRegistries {
  runtime::PrimitiveRegistry primitives;
  runtime::InterfaceRegistry interfaces;
  std::shared_ptr<SimInterface*> created = std::make_shared<SimInterface*>(nullptr);
};
std::unique_ptr<WorldRegistries> make_world_registries();

/// The world file of a run: `option` ("none": no world) if given, else world.json beside the
/// spec if there is one, else "".
std::string world_path_for(const std::string& spec, const std::string& option);

}  // namespace mmca::sim
