// World2D and Footprint: FCL 0.7 for the broad phase (world.hpp explains the mapping of the plane
// onto FCL), closed forms in the plane for the narrow phase.
#include "kinoplan/collision/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <type_traits>
#include <variant>
#include <utility>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include "collision/fcl_solids.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trig.hpp"

namespace kinoplan::collision {

namespace {

using fcl_solids::box_solid;
using fcl_solids::planar_transform;
using fcl_solids::Solid;
using fcl_solids::solids;
using fcl_solids::sphere_solid;


// ---- The narrow phase in the plane ---------------------------------------------------------------
// Every convex piece is a disc or a convex polygon, and every pair of them has a closed form in the
// plane, exact up to rounding (FCL would run GJK/libccd on the prisms, with allocations and a
// stopping tolerance). The broad phase: FCL's dynamic AABB tree for distances, and for collision
// in worlds of more than Impl::kFlatScanLimit pieces; below that, collision queries scan the
// pieces' bounding boxes (Impl::scan_collides). The FCL solids of the obstacles (world.hpp's
// mapping) now serve only for the tree's AABBs; the narrow phase never sees them.

using V2 = Eigen::Vector2d;

/// A convex piece in the plane: a disc (center, radius), or a counter-clockwise convex polygon with
/// the unit outward normal n_i of edge i (v_i -> v_{i+1}) and its offset h_i = n_i . v_i, so that
/// the polygon is {x : n_i . x <= h_i for all i}. `center`, `radius` of a polygon: a bounding disc
/// (about the vertex mean).
struct PlanarPiece {
  bool disc = false;
  V2 center = V2::Zero();
  double radius = 0.0;
  std::vector<V2> vertices, normals;
  std::vector<double> offsets;

  static PlanarPiece make_disc(const Circle& c) {
    PlanarPiece p;
    p.disc = true;
    p.center = c.center();
    p.radius = c.radius();
    return p;
  }
  static PlanarPiece make_polygon(std::vector<V2> ccw) {
    PlanarPiece p;
    const std::size_t n = ccw.size();
    for (const V2& v : ccw) p.center += v / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const V2 e = ccw[(i + 1) % n] - ccw[i];
      const V2 normal = V2(e.y(), -e.x()).normalized();
      p.normals.push_back(normal);
      p.offsets.push_back(normal.dot(ccw[i]));
      p.radius = std::max(p.radius, (ccw[i] - p.center).norm());
    }
    p.vertices = std::move(ccw);
    return p;
  }
};

/// A rigid motion x -> R x + t of the plane, R = [[c, -s], [s, c]].
struct Placement {
  double c, s;
  V2 t;
  V2 apply(const V2& v) const { return {c * v.x() - s * v.y() + t.x(), s * v.x() + c * v.y() + t.y()}; }
  V2 rotate(const V2& v) const { return {c * v.x() - s * v.y(), s * v.x() + c * v.y()}; }
  V2 rotate_back(const V2& v) const { return {c * v.x() + s * v.y(), -s * v.x() + c * v.y()}; }  // R^T v
  V2 invert(const V2& w) const { return rotate_back(w - t); }                                     // R^T (w - t)
};

double point_segment_squared(const V2& p, const V2& a, const V2& b) {
  const V2 ab = b - a;
  const double length2 = ab.squaredNorm();
  const double u = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + u * ab)).squaredNorm();
}

/// Largest signed edge distance max_i (n_i . p - h_i): <= 0 exactly when p is in the polygon, and
/// a lower bound of the distance from p to the polygon otherwise.
double edge_excess(const V2& p, const PlanarPiece& poly) {
  double out = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.normals.size(); ++i) out = std::max(out, poly.normals[i].dot(p) - poly.offsets[i]);
  return out;
}

/// Distance from p to a convex polygon (0 inside): outside, the nearest point lies on an edge.
double point_polygon_distance(const V2& p, const PlanarPiece& poly) {
  if (edge_excess(p, poly) <= 0.0) return 0.0;
  double d2 = std::numeric_limits<double>::infinity();
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i) d2 = std::min(d2, point_segment_squared(p, poly.vertices[i], poly.vertices[(i + 1) % n]));
  return std::sqrt(d2);
}

/// Disc (center p, radius r) against a convex polygon: they meet iff dist(p, polygon) <= r.
bool disc_meets_polygon(const V2& p, double r, const PlanarPiece& poly) {
  const double excess = edge_excess(p, poly);
  if (excess > r) return false;   // a separating edge line
  if (excess <= 0.0) return true;  // centre inside
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i)
    if (point_segment_squared(p, poly.vertices[i], poly.vertices[(i + 1) % n]) <= r * r) return true;
  return false;
}

/// The gaps of the separating axis theorem in the plane. Robot polygon `a` in its own frame, placed
/// by `at`; `b` in the world. Along b's outward edge normal n_j, a lies at or beyond
/// min_v n_j . (R v + t) and b at or below h_j: the gap is their difference; along a's normal n_i
/// (n_i turned into the world), likewise with the roles swapped. Instead of placing a's vertices,
/// b's normals are turned into a's frame (n . (R v + t) = (R^T n) . v + n . t) and a's normals
/// into the world.
/// A gap and the vertex attaining it (the lowest along the normal, of the other polygon).
struct AxisGap {
  double gap;
  std::size_t vertex;
};
/// The lowest of `vertices` along `n` (the first on ties) and its projection.
AxisGap lowest_along(const std::vector<V2>& vertices, const V2& n) {
  AxisGap out{n.dot(vertices[0]), 0};
  for (std::size_t k = 1; k < vertices.size(); ++k) {
    const double p = n.dot(vertices[k]);
    if (p < out.gap) out = {p, k};
  }
  return out;
}
AxisGap gap_along_b_normal(const PlanarPiece& a, const Placement& at, const PlanarPiece& b, std::size_t j) {
  AxisGap g = lowest_along(a.vertices, at.rotate_back(b.normals[j]));  // a's vertex
  g.gap += b.normals[j].dot(at.t) - b.offsets[j];
  return g;
}
AxisGap gap_along_a_normal(const PlanarPiece& a, const Placement& at, const PlanarPiece& b, std::size_t i) {
  const V2 n_world = at.rotate(a.normals[i]);
  AxisGap g = lowest_along(b.vertices, n_world);  // b's vertex
  g.gap -= a.offsets[i] + n_world.dot(at.t);
  return g;
}

/// Two convex polygons are disjoint iff some edge normal of one of them separates them strictly.
bool polygons_meet(const PlanarPiece& a, const Placement& at, const PlanarPiece& b) {
  for (std::size_t j = 0; j < b.normals.size(); ++j)
    if (gap_along_b_normal(a, at, b, j).gap > 0.0) return false;
  for (std::size_t i = 0; i < a.normals.size(); ++i)
    if (gap_along_a_normal(a, at, b, i).gap > 0.0) return false;
  return true;
}

/// Distance of two convex polygons, 0 when they meet. Fast path: the largest separating-axis gap
/// g over the edge normals of both polygons is a lower bound on the distance (a projection onto
/// a unit vector does not increase distances), and it is realised when the foot of the vertex
/// attaining it, dropped onto that edge's line, lies on the edge: that vertex and that foot are
/// g apart (a vertex against a face, e.g. a car beside a wall). Otherwise (the nearest features
/// are two vertices) the least vertex-edge distance both ways: the nearest pair always includes
/// a vertex of one of them (two non-crossing segments are nearest at an endpoint). Computed in
/// a's frame.
double polygons_distance(const PlanarPiece& a, const Placement& at, const PlanarPiece& b) {
  const std::size_t na = a.vertices.size(), nb = b.vertices.size();
  AxisGap best{-std::numeric_limits<double>::infinity(), 0};
  std::size_t axis = 0;
  bool axis_of_b = true;
  for (std::size_t j = 0; j < nb; ++j) {
    const AxisGap g = gap_along_b_normal(a, at, b, j);
    if (g.gap > best.gap) best = g, axis = j, axis_of_b = true;
  }
  for (std::size_t i = 0; i < na; ++i) {
    const AxisGap g = gap_along_a_normal(a, at, b, i);
    if (g.gap > best.gap) best = g, axis = i, axis_of_b = false;
  }
  if (best.gap <= 0.0) return 0.0;  // no separating axis: they meet
  // The vertex attaining the gap and the edge (axis -> axis + 1) of the other polygon, in a's frame.
  const V2 vertex = axis_of_b ? a.vertices[best.vertex] : at.invert(b.vertices[best.vertex]);
  const V2 from = axis_of_b ? at.invert(b.vertices[axis]) : a.vertices[axis];
  const V2 to = axis_of_b ? at.invert(b.vertices[(axis + 1) % nb]) : a.vertices[(axis + 1) % na];
  const V2 edge = to - from;
  const double along = (vertex - from).dot(edge);
  if (along >= 0.0 && along <= edge.squaredNorm()) return best.gap;
  double d2 = std::numeric_limits<double>::infinity();
  V2 previous = at.invert(b.vertices[nb - 1]);
  for (std::size_t j = 0; j < nb; ++j) {
    const V2 w = at.invert(b.vertices[j]);  // b's edge (j-1 -> j) in a's frame
    for (const V2& v : a.vertices) d2 = std::min(d2, point_segment_squared(v, previous, w));
    for (std::size_t i = 0; i < na; ++i) d2 = std::min(d2, point_segment_squared(w, a.vertices[i], a.vertices[(i + 1) % na]));
    previous = w;
  }
  return std::sqrt(d2);
}

/// Robot piece `a` (robot frame, placed by `at`) against obstacle piece `b` (world frame).
bool pieces_meet(const PlanarPiece& a, const Placement& at, const PlanarPiece& b) {
  const V2 ca = at.apply(a.center);
  const double reach = a.radius + b.radius;
  if ((ca - b.center).squaredNorm() > reach * reach) return false;  // bounding discs apart
  if (a.disc) return b.disc || disc_meets_polygon(ca, a.radius, b);
  if (b.disc) return disc_meets_polygon(at.invert(b.center), b.radius, a);
  return polygons_meet(a, at, b);
}

/// Planar distance of the two pieces, 0 when they meet.
double pieces_distance(const PlanarPiece& a, const Placement& at, const PlanarPiece& b) {
  const V2 ca = at.apply(a.center);
  if (a.disc && b.disc) return std::max(0.0, (ca - b.center).norm() - a.radius - b.radius);
  if (a.disc) return std::max(0.0, point_polygon_distance(ca, b) - a.radius);
  if (b.disc) return std::max(0.0, point_polygon_distance(at.invert(b.center), a) - b.radius);
  return polygons_distance(a, at, b);
}

std::vector<PlanarPiece> planar_pieces(const Shape2D& shape) {
  std::vector<PlanarPiece> out;
  if (const auto* c = std::get_if<Circle>(&shape)) out.push_back(PlanarPiece::make_disc(*c));
  else if (const auto* b = std::get_if<OrientedBox>(&shape)) out.push_back(PlanarPiece::make_polygon(b->corners()));
  else
    for (const auto& piece : std::get<Polygon>(shape).convex_pieces()) out.push_back(PlanarPiece::make_polygon(piece));
  return out;
}


}  // namespace

namespace detail {
/// The footprint's convex pieces in the robot frame, each with a prototype collision object for
/// FCL's broad phase: a sphere of the piece's bounding radius, placed by a pure translation to the
/// centre of the piece's bounding disc, so that its AABB is that disc's square (FCL bounds a
/// rotated object by the sphere around its local AABB, which is looser). The narrow phase is
/// planar (PlanarPiece). Queries copy the prototype (sharing the geometry) instead of
/// constructing a CollisionObject, whose constructor writes the geometry's local AABB: that write
/// would race between concurrent queries.
struct FootprintGeometry {
  struct Piece {
    PlanarPiece planar;
    fcl::CollisionObjectd prototype;
  };
  std::vector<Piece> pieces;
  double bounding_radius = 0.0;
  Shape2D shape;

  explicit FootprintGeometry(Shape2D outline) : shape(std::move(outline)) {
    for (PlanarPiece& p : planar_pieces(shape)) {
      auto proxy = std::make_shared<fcl::Sphered>(p.radius);
      pieces.push_back({std::move(p), fcl::CollisionObjectd(proxy)});
    }
  }
};
}  // namespace detail

Footprint::Footprint(const Circle& circle) {
  auto g = std::make_shared<detail::FootprintGeometry>(circle);
  g->bounding_radius = circle.center().norm() + circle.radius();
  geometry_ = std::move(g);
}

Footprint::Footprint(const OrientedBox& b) {
  auto g = std::make_shared<detail::FootprintGeometry>(b);
  for (const auto& corner : b.corners()) g->bounding_radius = std::max(g->bounding_radius, corner.norm());
  geometry_ = std::move(g);
}

Footprint::Footprint(const Polygon& polygon) {
  auto g = std::make_shared<detail::FootprintGeometry>(polygon);
  for (const auto& v : polygon.vertices()) g->bounding_radius = std::max(g->bounding_radius, v.norm());
  geometry_ = std::move(g);
}

double Footprint::bounding_radius() const { return geometry_->bounding_radius; }
std::size_t Footprint::piece_count() const { return geometry_->pieces.size(); }
const Shape2D& Footprint::shape() const { return geometry_->shape; }

struct World2D::Impl {
  // Objects are held by pointer: the manager stores their addresses. Object i carries i as its
  // user data: the index of its planar piece in `planar`.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<PlanarPiece> planar;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  // The pieces' planar bounding boxes, one array per side (structure of arrays: the flat scan
  // below tests 64 of them at a time without branches).
  std::vector<double> box_xmin, box_xmax, box_ymin, box_ymax;
  std::vector<Shape2D> obstacles;

  std::size_t add(std::vector<Solid> parts, Shape2D shape) {
    std::vector<PlanarPiece> pieces = planar_pieces(shape);
    for (std::size_t k = 0; k < parts.size(); ++k) {
      objects.push_back(std::make_unique<fcl::CollisionObjectd>(parts[k].geometry, parts[k].local));
      objects.back()->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(planar.size())));
      const PlanarPiece& p = planar.emplace_back(std::move(pieces[k]));
      V2 lo = p.center - V2::Constant(p.radius), hi = p.center + V2::Constant(p.radius);
      if (!p.disc) {
        lo = hi = p.vertices[0];
        for (const V2& v : p.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      }
      box_xmin.push_back(lo.x());
      box_xmax.push_back(hi.x());
      box_ymin.push_back(lo.y());
      box_ymax.push_back(hi.y());
      // registerObject inserts the leaf into the dynamic tree at once (no setup() pass needed).
      manager.registerObject(objects.back().get());
    }
    obstacles.push_back(std::move(shape));
    return obstacles.size() - 1;
  }

  /// One footprint piece placed in the world, handed to the broad-phase callbacks.
  struct Query {
    const Impl* world;
    const PlanarPiece* robot;
    Placement at;
    bool hit = false;
    double nearest = std::numeric_limits<double>::infinity();
  };

  const PlanarPiece& piece_of(const fcl::CollisionObjectd* obstacle) const {
    return planar[static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(obstacle->getUserData()))];
  }

  // Tree leaves come first (collisionRecurse / distanceRecurse call back (leaf, query, data)).
  static bool collide_callback(fcl::CollisionObjectd* leaf, fcl::CollisionObjectd*, void* data) {
    auto& q = *static_cast<Query*>(data);
    q.hit = pieces_meet(*q.robot, q.at, q.world->piece_of(leaf));
    return q.hit;  // true stops the traversal
  }
  static bool distance_callback(fcl::CollisionObjectd* leaf, fcl::CollisionObjectd*, void* data, double& bound) {
    auto& q = *static_cast<Query*>(data);
    const double d = pieces_distance(*q.robot, q.at, q.world->piece_of(leaf));
    if (d < q.nearest) q.nearest = d;
    bound = std::min(bound, q.nearest);  // the tree skips every leaf whose AABB is farther
    return q.nearest <= 0.0;
  }

  /// Up to this many pieces, collision queries scan the bounding boxes of all pieces instead of
  /// descending FCL's tree: 64 box tests without branches cost less than the tree's pointer
  /// chasing and per-node child selection (measured with `kinoplan-bench collision`, 226 pieces:
  /// 1.5x the state checks per second of the tree with the same narrow phase); the tree wins in
  /// large worlds.
  static constexpr std::size_t kFlatScanLimit = 1024;

  /// Flat broad phase: every piece whose bounding box meets the square around the robot piece's
  /// bounding disc goes to the planar narrow phase; true at the first contact.
  bool scan_collides(const PlanarPiece& robot, const Placement& at) const {
    const V2 c = at.apply(robot.center);
    const double x0 = c.x() - robot.radius, x1 = c.x() + robot.radius;
    const double y0 = c.y() - robot.radius, y1 = c.y() + robot.radius;
    const std::size_t n = planar.size();
    const double *xmin = box_xmin.data(), *xmax = box_xmax.data(), *ymin = box_ymin.data(), *ymax = box_ymax.data();
    for (std::size_t base = 0; base < n; base += 64) {
      const std::size_t count = std::min<std::size_t>(64, n - base);
      std::uint64_t mask = 0;
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = base + k;
        const bool near = (xmin[i] <= x1) & (xmax[i] >= x0) & (ymin[i] <= y1) & (ymax[i] >= y0);
        mask |= static_cast<std::uint64_t>(near) << k;
      }
      while (mask != 0) {
        const int k = __builtin_ctzll(mask);
        mask &= mask - 1;
        if (pieces_meet(robot, at, planar[base + static_cast<std::size_t>(k)])) return true;
      }
    }
    return false;
  }

  /// Places the broad-phase proxy of `piece` and returns the query for it.
  Query place(const detail::FootprintGeometry::Piece& piece, const Placement& at,
              fcl::CollisionObjectd& proxy) const {
    const V2 centre = at.apply(piece.planar.center);
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.translation() = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
    proxy.setTransform(t);
    proxy.computeAABB();
    return Query{this, &piece.planar, at};
  }
};

World2D::World2D() : impl_(std::make_unique<Impl>()) {}
World2D::~World2D() = default;
World2D::World2D(World2D&&) noexcept = default;
World2D& World2D::operator=(World2D&&) noexcept = default;

std::size_t World2D::add_circle(const Eigen::Vector2d& center, double radius) {
  return add_circle(Circle(center, radius));
}
std::size_t World2D::add_circle(const Circle& circle) { return impl_->add({sphere_solid(circle)}, circle); }
std::size_t World2D::add_box(const Eigen::Vector2d& center, const Eigen::Vector2d& size, double angle) {
  return add_box(OrientedBox(center, size, angle));
}
std::size_t World2D::add_box(const OrientedBox& b) { return impl_->add({box_solid(b)}, b); }
std::size_t World2D::add_polygon(std::vector<Eigen::Vector2d> vertices) {
  return add_polygon(Polygon(std::move(vertices)));
}
std::size_t World2D::add_polygon(const Polygon& polygon) { return impl_->add(solids(polygon), polygon); }
std::size_t World2D::add(const Shape2D& shape) {
  return std::visit(
      [this](const auto& s) -> std::size_t {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Circle>) return add_circle(s);
        else if constexpr (std::is_same_v<T, OrientedBox>) return add_box(s);
        else return add_polygon(s);
      },
      shape);
}

std::size_t World2D::size() const { return impl_->obstacles.size(); }
const std::vector<Shape2D>& World2D::obstacles() const { return impl_->obstacles; }
std::size_t World2D::piece_count() const { return impl_->objects.size(); }

namespace {
Placement placement(const Eigen::Vector3d& pose, const char* where) {
  check::finite(pose, where, "pose");
  Placement at{1.0, 0.0, pose.head<2>()};
  math::sincos(pose.z(), at.s, at.c);  // within 1.5 ulp of libm, and inline
  return at;
}
}  // namespace

bool World2D::collides(const Footprint& footprint, const Eigen::Vector3d& pose) const {
  const Placement at = placement(pose, "World2D::collides");
  if (impl_->objects.empty()) return false;
  if (impl_->planar.size() <= Impl::kFlatScanLimit) {
    for (const auto& piece : footprint.geometry().pieces)
      if (impl_->scan_collides(piece.planar, at)) return true;
    return false;
  }
  for (const auto& piece : footprint.geometry().pieces) {
    fcl::CollisionObjectd proxy(piece.prototype);
    Impl::Query q = impl_->place(piece, at, proxy);
    impl_->manager.collide(&proxy, &q, &Impl::collide_callback);  // stops at the first contact
    if (q.hit) return true;
  }
  return false;
}

double World2D::clearance(const Footprint& footprint, const Eigen::Vector3d& pose) const {
  const Placement at = placement(pose, "World2D::clearance");
  if (impl_->objects.empty()) return std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  // Distances keep FCL's tree even in small worlds: it visits the nearest boxes first and prunes
  // the rest, which a flat scan in insertion order cannot (measured: 0.6x the segment checks).
  for (const auto& piece : footprint.geometry().pieces) {
    fcl::CollisionObjectd proxy(piece.prototype);
    Impl::Query q = impl_->place(piece, at, proxy);
    // Pieces already nearer than `nearest` are what matter: start the tree's bound there. (The
    // planar distances are exact up to rounding; FCL's GJK on the prisms, used before, needed a
    // stopping tolerance of 1e-10 to come within 5e-10.)
    q.nearest = nearest;
    impl_->manager.distance(&proxy, &q, &Impl::distance_callback);
    if (q.nearest <= 0.0) return 0.0;
    nearest = std::min(nearest, q.nearest);
  }
  return nearest;
}

}  // namespace kinoplan::collision
