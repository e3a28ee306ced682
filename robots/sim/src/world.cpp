#include "mmca/sim/world.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/squared_distance_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mmca::sim {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using Segment = K::Segment_2;
using Json = nlohmann::json;
constexpr double kDeg = M_PI / 180.0;

Point pt(const Vector2& v) {
  return {v.x(), v.y()};
}

CGAL::Polygon_2<K> to_cgal(const Polygon2& p) {
  CGAL::Polygon_2<K> out;
  for (const auto& v : p.vertices) out.push_back(pt(v));
  return out;
}

// Nearest point of segment ab to p (the projection clamped to the segment).
Vector2 nearest_on_segment(const Vector2& a, const Vector2& b, const Vector2& p) {
  const Vector2 d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + s * d;
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw std::invalid_argument(source + ": " + key + ": " + why);
}

double number(const Json& j, const std::string& source, const std::string& key) {
  if (!j.is_number()) fail(source, key, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(source, key, "not a finite number");
  return v;
}

[[noreturn]] void unknown_key(const std::string& source, const std::string& where,
                              const std::string& k, const std::set<std::string>& keys) {
  std::string list;
  for (const auto& key : keys) list += " " + key;
  fail(source, where.empty() ? k : where + "." + k, "unknown key (known:" + list + ")");
}

void known_keys(const Json& obj, const std::string& source, const std::string& where,
                const std::set<std::string>& keys) {
  if (!obj.is_object()) fail(source, where, "expected an object");
  for (const auto& [k, v] : obj.items()) {
    (void)v;
    if (keys.count(k) == 0) unknown_key(source, where, k, keys);
  }
}

std::vector<double> numbers(const Json& j, const std::string& source, const std::string& key,
                            std::size_t n) {
  if (!j.is_array() || j.size() != n)
    fail(source, key, "expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(number(j[i], source, key + "[" + std::to_string(i) + "]"));
  return out;
}

void parse_door(const Json& d, const std::string& src, DoorParams& door) {
  known_keys(d, src, "door",
             {"hinge", "closed_heading_deg", "opening", "leaf_width", "leaf_thickness",
              "handle_along", "handle_offset", "handle_height", "inertia", "damping", "latch_force",
              "locked", "max_angle_deg"});
  auto get = [&](const char* k, double& out) {
    if (d.contains(k)) out = number(d[k], src, std::string("door.") + k);
  };
  if (d.contains("hinge")) {
    const auto h = numbers(d["hinge"], src, "door.hinge", 2);
    door.hinge = Vector2(h[0], h[1]);
  }
  double heading = door.closed_heading / kDeg, max_deg = door.max_angle / kDeg;
  get("closed_heading_deg", heading);
  get("max_angle_deg", max_deg);
  door.closed_heading = heading * kDeg;
  door.max_angle = max_deg * kDeg;
  if (d.contains("opening")) {
    const Json& o = d["opening"];
    if (o == "ccw")
      door.opening_sign = 1;
    else if (o == "cw")
      door.opening_sign = -1;
    else
      fail(src, "door.opening", R"(expected "ccw" or "cw")");
  }
  get("leaf_width", door.leaf_width);
  get("leaf_thickness", door.leaf_thickness);
  get("handle_along", door.handle_along);
  get("handle_offset", door.handle_offset);
  get("handle_height", door.handle_height);
  get("inertia", door.inertia);
  get("damping", door.damping);
  get("latch_force", door.latch_force);
  if (d.contains("locked")) {
    if (!d["locked"].is_boolean()) fail(src, "door.locked", "expected true or false");
    door.locked = d["locked"].get<bool>();
  }
}

void check_positive(const std::string& src, const char* key, double v) {
  if (!(v > 0.0)) fail(src, key, "must be > 0");
}
}  // namespace

World parse_world(const std::string& text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw std::invalid_argument(source + ": not valid JSON: " + e.what());
  }
  World w;
  w.source = source;
  known_keys(j, source, "", {"door", "obstacles", "robot", "goal", "base", "comment"});
  if (j.contains("base")) w.base_json = j["base"].dump();
  if (j.contains("door")) parse_door(j["door"], source, w.door);
  if (j.contains("obstacles")) {
    if (!j["obstacles"].is_array()) fail(source, "obstacles", "expected an array");
    for (std::size_t i = 0; i < j["obstacles"].size(); ++i) {
      const Json& o = j["obstacles"][i];
      const std::string where = "obstacles[" + std::to_string(i) + "]";
      known_keys(o, source, where, {"name", "polygon"});
      Polygon2 p;
      p.name = o.contains("name") && o["name"].is_string() ? o["name"].get<std::string>() : where;
      if (!o.contains("polygon") || !o["polygon"].is_array() || o["polygon"].size() < 3)
        fail(source, where + ".polygon", "expected an array of at least 3 [x, y] points");
      for (std::size_t k = 0; k < o["polygon"].size(); ++k) {
        const auto v =
            numbers(o["polygon"][k], source, where + ".polygon[" + std::to_string(k) + "]", 2);
        p.vertices.emplace_back(v[0], v[1]);
      }
      w.obstacles.push_back(std::move(p));
    }
  }
  if (j.contains("robot")) {
    const Json& r = j["robot"];
    known_keys(r, source, "robot", {"start", "q0"});
    if (r.contains("start")) {
      const auto s = numbers(r["start"], source, "robot.start", 3);
      w.robot_start = Vector3(s[0], s[1], s[2] * kDeg);
    }
    if (r.contains("q0")) {
      const auto q = numbers(r["q0"], source, "robot.q0", 6);
      for (int i = 0; i < 6; ++i) w.q0[i] = q[static_cast<std::size_t>(i)];
      w.has_q0 = true;
    }
  }
  w.goal = w.robot_start;
  if (j.contains("goal")) {
    const auto g = numbers(j["goal"], source, "goal", 3);
    w.goal = Vector3(g[0], g[1], g[2] * kDeg);
  }
  return w;
}

World load_world(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the world file");
  std::ostringstream text;
  text << in.rdbuf();
  World w = parse_world(text.str(), path);
  validate_world(w, 0.31);
  return w;
}

void validate_world(const World& w, double base_radius_m) {
  const std::string& src = w.source.empty() ? std::string("world") : w.source;
  const DoorParams& d = w.door;
  check_positive(src, "door.leaf_width", d.leaf_width);
  check_positive(src, "door.leaf_thickness", d.leaf_thickness);
  check_positive(src, "door.handle_along", d.handle_along);
  check_positive(src, "door.handle_height", d.handle_height);
  check_positive(src, "door.inertia", d.inertia);
  check_positive(src, "door.max_angle_deg", d.max_angle);
  if (d.handle_along > d.leaf_width) fail(src, "door.handle_along", "beyond the leaf's width");
  if (d.handle_offset < 0.0) fail(src, "door.handle_offset", "must be >= 0");
  if (d.damping < 0.0) fail(src, "door.damping", "must be >= 0");
  if (d.latch_force < 0.0) fail(src, "door.latch_force", "must be >= 0");
  if (d.max_angle > M_PI) fail(src, "door.max_angle_deg", "at most 180");
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    if (!is_simple(w.obstacles[i]))
      fail(src, "obstacles[" + std::to_string(i) + "]",
           "polygon '" + w.obstacles[i].name + "' is not simple (its edges cross)");
  }
  std::string what;
  const Vector2 c = w.robot_start.head<2>();
  const double clear = base_clearance(w, 0.0, c, base_radius_m, &what);
  if (clear <= 0.0)
    fail(src, "robot.start",
         "the base (radius " + std::to_string(base_radius_m) + " m) overlaps " + what);
}

Vector2 leaf_direction(const DoorParams& door, double angle) {
  const double a = door.closed_heading + door.opening_sign * angle;
  return {std::cos(a), std::sin(a)};
}

Vector2 leaf_normal(const DoorParams& door, double angle) {
  const Vector2 l = leaf_direction(door, angle);
  // The leaf direction turned by 90 degrees towards the opening.
  return door.opening_sign > 0 ? Vector2(-l.y(), l.x()) : Vector2(l.y(), -l.x());
}

Vector3 handle_position(const DoorParams& door, double angle) {
  const Vector2 p = door.hinge + door.handle_along * leaf_direction(door, angle) +
                    (0.5 * door.leaf_thickness + door.handle_offset) * leaf_normal(door, angle);
  return {p.x(), p.y(), door.handle_height};
}

void leaf_segment(const DoorParams& door, double angle, Vector2& a, Vector2& b) {
  a = door.hinge;
  b = door.hinge + door.leaf_width * leaf_direction(door, angle);
}

double signed_distance(const Polygon2& polygon, const Vector2& p) {
  // The vertices as CGAL points on the stack (no allocation for up to 64 vertices: this runs
  // in the simulator's servo loop).
  constexpr std::size_t kStack = 64;
  std::array<Point, kStack> stack;
  std::vector<Point> heap;
  const std::size_t n = polygon.vertices.size();
  Point* v = stack.data();
  if (n > kStack) {
    heap.resize(n);
    v = heap.data();
  }
  for (std::size_t i = 0; i < n; ++i) v[i] = pt(polygon.vertices[i]);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    best = std::min(best,
                    CGAL::to_double(CGAL::squared_distance(pt(p), Segment(v[i], v[(i + 1) % n]))));
  }
  const double d = std::sqrt(best);
  return CGAL::bounded_side_2(v, v + n, pt(p), K()) == CGAL::ON_BOUNDED_SIDE ? -d : d;
}

Vector2 nearest_point(const Polygon2& polygon, const Vector2& p) {
  Vector2 best = polygon.vertices.front();
  double best_d = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2 q = nearest_on_segment(polygon.vertices[i], polygon.vertices[(i + 1) % n], p);
    const double d = (q - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

double leaf_distance(const DoorParams& door, double angle, const Vector2& p, Vector2* nearest) {
  Vector2 a, b;
  leaf_segment(door, angle, a, b);
  const double d2 = CGAL::to_double(CGAL::squared_distance(pt(p), Segment(pt(a), pt(b))));
  if (nearest != nullptr) *nearest = nearest_on_segment(a, b, p);
  return std::sqrt(d2) - 0.5 * door.leaf_thickness;
}

bool disk_intersects(const Polygon2& polygon, const Vector2& c, double r) {
  return signed_distance(polygon, c) < r;
}

bool is_simple(const Polygon2& polygon) {
  return polygon.vertices.size() >= 3 && to_cgal(polygon).is_simple();
}

double base_clearance(const World& world, double door_angle, const Vector2& c, double radius,
                      std::string* what) {
  double best = leaf_distance(world.door, door_angle, c, nullptr) - radius;
  if (what != nullptr) *what = "the door leaf";
  for (const auto& o : world.obstacles) {
    const double d = signed_distance(o, c) - radius;
    if (d < best) {
      best = d;
      if (what != nullptr) *what = "obstacle '" + o.name + "'";
    }
  }
  return best;
}

}  // namespace mmca::sim
