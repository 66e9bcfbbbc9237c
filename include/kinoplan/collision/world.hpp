#pragma once
/// \file world.hpp
/// 2-D worlds W = R^2 with obstacles, and collision checking of a rigid robot footprint placed at a
/// configuration q = (x, y, theta): decides q in C_obs of (4.34), so that X_obs follows by (14.2)
/// with kappa(x) = (x, y, theta). Collision detection as in Sections 5.3 and 14.3.1.
///
/// FCL (0.7) is the broad phase behind this header (src/collision/world2d.cpp); the narrow phase
/// is planar closed forms for every pair of convex pieces (see clearance). No FCL type leaks.
///
/// How the plane is mapped onto FCL: every 2-D shape becomes a 3-D solid symmetric about z = 0 that
/// contains the shape in its z = 0 slice: a circle becomes a sphere centred at z = 0, a box an FCL
/// box of height 2, a convex polygon piece a prism (FCL Convex) over z in [-1, 1]. For two such
/// solids the 3-D distance equals the 2-D distance of their slices (for prisms over the same z range
/// the closest pair can be taken at equal z; a sphere's centre is at z = 0 and the prism contains
/// the point of the slice nearest to it), so contact and clearance are those of the plane, exactly,
/// up to FCL's numerical tolerance. A non-convex polygon is stored as its convex pieces (see
/// Polygon); the pieces of one obstacle overlap only on shared edges.
///
/// Broad phase: `collides` scans the pieces' axis-aligned bounding boxes (stored one array per
/// side, 64 at a time) in worlds of up to 1024 pieces, and descends FCL's
/// DynamicAABBTreeCollisionManager in larger ones; `clearance` always uses the tree. The narrow
/// phase is planar: disc-disc, disc-polygon and polygon-polygon (separating axes) in closed form.

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "kinoplan/collision/shapes.hpp"

namespace kinoplan::collision {

namespace detail {
struct FootprintGeometry;  // FCL geometry of the footprint's convex pieces, defined in src/
}

/// A rigid robot footprint given in the robot frame: the robot's origin is placed at (x, y) and
/// its frame rotated by theta. A non-convex polygon is split into convex pieces once, here.
/// Copies share the (immutable) geometry.
class Footprint {
public:
  explicit Footprint(const Circle& circle);
  explicit Footprint(const OrientedBox& box);
  explicit Footprint(const Polygon& polygon);

  /// A disc of the given radius centred on the robot's origin.
  static Footprint circle(double radius) { return Footprint(Circle(Eigen::Vector2d::Zero(), radius)); }
  /// A rectangle of full extents `size` centred on the robot's origin, aligned with its x axis.
  static Footprint box(const Eigen::Vector2d& size) {
    return Footprint(OrientedBox(Eigen::Vector2d::Zero(), size, 0.0));
  }
  /// A polygon with vertices in the robot frame.
  static Footprint polygon(std::vector<Eigen::Vector2d> vertices) {
    return Footprint(Polygon(std::move(vertices)));
  }

  /// The largest distance from the robot's origin to a point of the footprint: no point of the
  /// robot moves farther than |dp| + bounding_radius * |dtheta| when the pose changes by (dp, dtheta).
  double bounding_radius() const;
  /// Number of convex pieces (1 for circles, boxes and convex polygons).
  std::size_t piece_count() const;
  /// The shape this footprint was made from, in the robot frame.
  const Shape2D& shape() const;

  const detail::FootprintGeometry& geometry() const { return *geometry_; }

private:
  std::shared_ptr<const detail::FootprintGeometry> geometry_;
};

/// A planar world of obstacles: circles, oriented boxes and polygons (convex or not).
///
/// Thread safety: the const queries (collides, clearance, size, ...) may run concurrently from any
/// number of threads on one World2D (each query places its own copy of the robot's FCL objects and
/// only reads the tree and the shared obstacle geometry). Adding obstacles must not overlap any
/// other call on the same world.
///
/// Allocation: queries allocate nothing (tests/cpp/test_allocation.cpp counts the heap
/// allocations of collides, clearance and segment checks: zero).
class World2D {
public:
  World2D();
  ~World2D();
  World2D(World2D&&) noexcept;
  World2D& operator=(World2D&&) noexcept;
  World2D(const World2D&) = delete;
  World2D& operator=(const World2D&) = delete;

  /// Adds an obstacle; returns its index (0, 1, ... in order of addition). Inputs are validated
  /// as by the shape constructors (kinoplan::invalid_argument naming the field).
  std::size_t add_circle(const Eigen::Vector2d& center, double radius);
  std::size_t add_circle(const Circle& circle);
  std::size_t add_box(const Eigen::Vector2d& center, const Eigen::Vector2d& size, double angle = 0.0);
  std::size_t add_box(const OrientedBox& box);
  std::size_t add_polygon(std::vector<Eigen::Vector2d> vertices);
  std::size_t add_polygon(const Polygon& polygon);

  /// Number of obstacles added (a non-convex polygon counts once).
  std::size_t size() const;
  bool empty() const { return size() == 0; }
  /// Number of convex pieces in the broad phase (>= size()).
  std::size_t piece_count() const;
  /// The obstacles in order of addition (index = the value add_* returned).
  const std::vector<Shape2D>& obstacles() const;
  /// Adds any planar shape; returns its index.
  std::size_t add(const Shape2D& shape);

  /// True when the footprint placed at pose = (x, y, theta) overlaps an obstacle (exact touching is
  /// decided either way up to rounding). Throws kinoplan::invalid_argument unless
  /// the pose is finite.
  bool collides(const Footprint& footprint, const Eigen::Vector3d& pose) const;

  /// Distance from the footprint at pose = (x, y, theta) to the nearest obstacle: positive when
  /// free, exactly 0 when in contact or overlapping (no penetration depth is reported), +infinity
  /// in an empty world. Every pair of convex pieces (disc or convex polygon; a box is a polygon)
  /// has a planar closed form, exact up to rounding (FCL serves only as the broad phase): the tests
  /// compare with hand-computed and independent brute-force planar distances at 1e-12 and measure
  /// errors of about 4e-15 at coordinates up to 20. Throws unless the pose is finite.
  double clearance(const Footprint& footprint, const Eigen::Vector3d& pose) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinoplan::collision
