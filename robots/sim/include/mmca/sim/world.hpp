// The simulated world of the door-opening sample: a hinged door, walls and obstacles as 2-D
// polygons in the floor plane, and the robot's start (loaded from a JSON world file,
// examples/door_opening/world.json; the schema is in docs/runtime.md).
//
// Frames: the world's x, y span the floor, z is up; angles in rad inside, degrees in the file.
// The door turns about a vertical hinge at `hinge`; its leaf, of width `leaf_width`, points from
// the hinge along `closed_heading` when closed and turns by `opening_sign * angle` as it opens
// (opening_sign +1: counter-clockwise seen from above). The handle sits `handle_along` from the
// hinge along the leaf and `handle_offset` off the leaf, on the side the door opens to, at
// `handle_height` above the floor. Distances and intersections in the plane use the CGAL 2-D
// kernel (exact predicates, inexact constructions).
#pragma once

#include <string>
#include <vector>

#include "mmca/robots/types.hpp"

namespace mmca::sim {

using robots::Vector3;
using Vector2 = Eigen::Vector2d;

struct DoorParams {
  Vector2 hinge = Vector2(2.0, 0.0);  // m, world
  double closed_heading = M_PI / 2;   // rad: leaf direction hinge -> free edge when closed
  int opening_sign = 1;               // +1 counter-clockwise, -1 clockwise (seen from above)
  double leaf_width = 0.9;            // m
  double leaf_thickness = 0.04;       // m
  double handle_along = 0.8;          // m from the hinge along the leaf
  double handle_offset = 0.06;        // m off the leaf, on the opening side
  double handle_height = 0.95;        // m above the floor
  double inertia = 5.4;               // kg m^2 about the hinge (20 kg leaf, 0.9 m: m w^2 / 3)
  double damping = 3.0;               // N m s/rad, hinge
  double latch_force = 10.0;          // N: the latch releases when the handle's pull exceeds it
  bool locked = false;                // a locked latch never releases
  double max_angle = 110.0 * M_PI / 180.0;  // rad: the door stop
};

/// A simple polygon in the floor plane (counter-clockwise or clockwise), vertices in m.
struct Polygon2 {
  std::string name;
  std::vector<Vector2> vertices;
};

struct World {
  std::string source;  // file it was loaded from ("" for a built one)
  DoorParams door;
  std::vector<Polygon2> obstacles;               // walls and other obstacles
  Vector3 robot_start = Vector3(0.6, 0.6, 0.0);  // x, y (m), heading (rad)
  bool has_q0 = false;
  robots::Vector6 q0 = robots::Vector6::Zero();  // arm start (rad), when given
  Vector3 goal = Vector3(0.6, 0.6, 0.0);         // move_to_goal's pose (default: the start)
  std::string base_json;  // the "base" object: the arbiter's configuration (behavior.hpp)
};

/// Loads and validates a world file. Throws std::invalid_argument with "FILE: key: reason"
/// (or the JSON parser's byte position) for a malformed or out-of-range world.
World load_world(const std::string& path);
/// The same from JSON text (`source` names it in messages).
World parse_world(const std::string& text, const std::string& source);
/// Checks a world (positive sizes, simple polygons, the robot's start clear of every obstacle
/// and of the closed leaf); throws std::invalid_argument naming the problem.
void validate_world(const World& world, double base_radius_m);

// ---- door geometry ----------------------------------------------------------------------------

/// Unit vector of the leaf (hinge -> free edge) at door angle `angle` (rad).
Vector2 leaf_direction(const DoorParams& door, double angle);
/// Unit normal of the leaf pointing to the side the door opens to.
Vector2 leaf_normal(const DoorParams& door, double angle);
/// The handle's grasp point (world, m) at door angle `angle`.
Vector3 handle_position(const DoorParams& door, double angle);
/// The leaf's end points (hinge, free edge) at `angle`.
void leaf_segment(const DoorParams& door, double angle, Vector2& a, Vector2& b);

// ---- distances (CGAL) ----------------------------------------------------------------------

/// Signed distance from p to the polygon's boundary: positive outside, negative inside (m).
double signed_distance(const Polygon2& polygon, const Vector2& p);
/// The boundary point of the polygon nearest p.
Vector2 nearest_point(const Polygon2& polygon, const Vector2& p);
/// Distance from p to the leaf at `angle` (a segment of the given thickness), m; and its
/// nearest point.
double leaf_distance(const DoorParams& door, double angle, const Vector2& p, Vector2* nearest);
/// True when the polygon and the disk (centre c, radius r) intersect.
bool disk_intersects(const Polygon2& polygon, const Vector2& c, double r);
/// True when the polygon is simple (no self-intersection; CGAL's is_simple).
bool is_simple(const Polygon2& polygon);

/// Clearance of a disk (the base footprint) from every obstacle and the leaf at `angle`:
/// min over them of distance - radius (m; negative: a collision). `what` names the nearest.
double base_clearance(const World& world, double door_angle, const Vector2& c, double radius,
                      std::string* what = nullptr);

}  // namespace mmca::sim
