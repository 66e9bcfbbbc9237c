#pragma once
/// \file world3d.hpp
/// 3-D worlds W = R^3 with obstacles, and collision checking of a rigid robot body placed at a
/// configuration q = (p, h) in SE(3): decides q in C_obs of (4.34), so that X_obs follows by
/// (14.2) (Sections 5.3 and 14.3.1).
///
/// FCL (0.7) does the work behind this header (src/collision/world3d.cpp); no FCL type leaks.
/// Boxes, spheres and cylinders are FCL primitives; a TriangleMesh is an FCL BVHModel<OBBRSS>
/// (a surface: see TriangleMesh). Broad phase: FCL's DynamicAABBTreeCollisionManager over all
/// obstacles.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <vector>

#include "kinoplan/collision/shapes3d.hpp"

namespace kinoplan::collision {

namespace detail {
struct BodyGeometry;  // FCL geometry of the body's parts, defined in src/
}

/// A rigid robot body made of one or more parts given in the body frame: the body's origin is
/// placed at the position p and its frame rotated by the orientation. Copies share the
/// (immutable) geometry.
class Body3D {
public:
  explicit Body3D(Shape3D part);
  /// Throws unless there is at least one part.
  explicit Body3D(std::vector<Shape3D> parts);

  /// A box of full extents `size` centred on the body origin, aligned with the body axes.
  static Body3D box(const Eigen::Vector3d& size) { return Body3D(Box3(Eigen::Vector3d::Zero(), size)); }
  /// A ball of the given radius centred on the body origin.
  static Body3D sphere(double radius) { return Body3D(Sphere(Eigen::Vector3d::Zero(), radius)); }

  const std::vector<Shape3D>& parts() const;
  /// The largest distance from the body origin to a point of the body (exact for every shape; for
  /// a mesh, its farthest vertex). No point of the body moves farther than |dp| + r * angle when
  /// the pose changes by a translation dp and a rotation by `angle` about an axis through the
  /// body origin.
  double bounding_radius() const;

  const detail::BodyGeometry& geometry() const { return *geometry_; }

private:
  std::shared_ptr<const detail::BodyGeometry> geometry_;
};

/// A 3-D world of obstacles: boxes, spheres, cylinders and triangle meshes.
///
/// Thread safety: the const queries (collides, clearance, size, ...) may run concurrently from any
/// number of threads on one World3D (each query places its own copy of the body's FCL objects and
/// only reads the tree and the shared obstacle geometry). Adding obstacles must not overlap any
/// other call on the same world.
///
/// Allocation: this layer allocates nothing per query; FCL's narrow phase itself may.
class World3D {
public:
  World3D();
  ~World3D();
  World3D(World3D&&) noexcept;
  World3D& operator=(World3D&&) noexcept;
  World3D(const World3D&) = delete;
  World3D& operator=(const World3D&) = delete;

  /// Adds an obstacle; returns its index (0, 1, ... in order of addition). Inputs are validated
  /// as by the shape constructors (kinoplan::invalid_argument naming the field).
  std::size_t add_box(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                      const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity());
  std::size_t add_sphere(const Eigen::Vector3d& center, double radius);
  std::size_t add_cylinder(const Eigen::Vector3d& center, double radius, double length,
                           const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity());
  std::size_t add_mesh(TriangleMesh mesh);
  /// Adds any 3-D shape; returns its index.
  std::size_t add(const Shape3D& shape);

  /// Number of obstacles added.
  std::size_t size() const;
  bool empty() const { return size() == 0; }
  /// The obstacles in order of addition (index = the value add_* returned).
  const std::vector<Shape3D>& obstacles() const;

  /// True when the body placed at (position, orientation) overlaps an obstacle (exact touching is
  /// decided either way within FCL's numerical tolerance). The orientation need not be unit: it
  /// is normalised. Throws kinoplan::invalid_argument unless position and orientation are finite
  /// and the orientation is non-zero.
  bool collides(const Body3D& body, const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) const;

  /// Distance from the body at (position, orientation) to the nearest obstacle: positive when
  /// free, exactly 0 when in contact or overlapping (no penetration depth), +infinity in an empty
  /// world. Sphere-sphere, sphere-box and sphere-cylinder pairs use FCL's closed forms; other pairs
  /// go through GJK (libccd), asked for a tolerance of 1e-10 (errors below 1e-10 against exact
  /// distances in the tests, the largest seen 3e-15; meshes too). Same input checks as collides.
  double clearance(const Body3D& body, const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) const;

  /// A lower bound on clearance(), positive only when the body is collision-free, for the segment
  /// certificates (any lower bound keeps them sound; SpatialValidityChecker uses this one). Without
  /// meshes it needs no GJK: a cylinder is replaced by its bounding box (the box contains it, so
  /// the distance to the box bounds the distance to the cylinder from below), and each pair of
  /// solids gets the largest of these lower bounds,
  ///   - the bounding balls: |c1 - c2| - r1 - r2;
  ///   - the axis-aligned bounding boxes: the distance between them;
  ///   - ball and box: the distance from the ball's centre to the box (clamped in the box frame)
  ///     minus the radius, exact;
  ///   - box and box: the largest gap |t . L| - sum_i h1_i |a_i . L| - sum_j h2_j |b_j . L| over
  ///     the 15 axes of the separating-axis test (the 6 face normals and the 9 edge cross
  ///     products): the projections of the two boxes onto a unit L are that far apart, so no two
  ///     points are closer; exact when the closest features are a face and anything, or two
  ///     edges, and no gap is positive exactly when the boxes overlap (the separating-axis theorem);
  /// and the minimum over the pairs (pairs whose bounding balls or boxes are farther than the best
  /// so far are skipped, and the separating axes stop once one is), a scan linear in the number of obstacles (no broad phase: the worlds here have
  /// tens of them). With a mesh in the world or the body this is clearance() itself. Same input
  /// checks as collides.
  double clearance_bound(const Body3D& body, const Eigen::Vector3d& position,
                         const Eigen::Quaterniond& orientation) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kinoplan::collision
