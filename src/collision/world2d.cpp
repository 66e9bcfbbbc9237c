// World2D and Footprint on top of FCL 0.7 (world.hpp explains the mapping of the plane onto FCL).
#include "kinoplan/collision/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <variant>
#include <utility>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {

namespace {

/// Half the height of the prisms and boxes: every solid spans z in [-kHalfHeight, kHalfHeight]
/// (spheres are centred at z = 0). Any positive value gives the planar distances exactly.
constexpr double kHalfHeight = 1.0;

/// Rigid motion of the plane (p, angle) as an FCL transform about the z axis.
fcl::Transform3d planar_transform(const Eigen::Vector2d& p, double angle) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x(), p.y(), 0.0);
  return t;
}

/// A convex solid with the transform that places it in its parent frame.
struct Solid {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d local;
};

Solid sphere_solid(const Circle& circle) {
  return {std::make_shared<fcl::Sphered>(circle.radius()), planar_transform(circle.center(), 0.0)};
}

Solid box_solid(const OrientedBox& b) {
  return {std::make_shared<fcl::Boxd>(b.size().x(), b.size().y(), 2.0 * kHalfHeight),
          planar_transform(b.center(), b.angle())};
}

/// The prism over a convex counter-clockwise polygon, expressed about the vertices' mean (so that
/// GJK works with small coordinates far from the origin).
Solid prism(const std::vector<Eigen::Vector2d>& piece) {
  const int n = static_cast<int>(piece.size());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : piece) mean += p;
  mean /= n;
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  vertices->reserve(2 * static_cast<std::size_t>(n));
  for (const auto& p : piece) vertices->emplace_back(p.x() - mean.x(), p.y() - mean.y(), -kHalfHeight);
  for (const auto& p : piece) vertices->emplace_back(p.x() - mean.x(), p.y() - mean.y(), kHalfHeight);
  // FCL's face encoding: count, then indices counter-clockwise seen from outside.
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);  // bottom, seen from below
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(n);  // top
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  for (int i = 0; i < n; ++i) {  // sides: edge i -> i+1 has outward normal (e_y, -e_x, 0)
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return {std::make_shared<fcl::Convexd>(vertices, n + 2, faces), planar_transform(mean, 0.0)};
}

std::vector<Solid> solids(const Polygon& polygon) {
  std::vector<Solid> out;
  for (const auto& piece : polygon.convex_pieces()) out.push_back(prism(piece));
  return out;
}

fcl::Transform3d pose_transform(const Eigen::Vector3d& pose, const char* where) {
  check::finite(pose, where, "pose");
  return planar_transform(pose.head<2>(), pose.z());
}

}  // namespace

namespace detail {
/// The footprint's convex pieces, each with a prototype collision object. Queries copy the
/// prototype (sharing the geometry) instead of constructing a CollisionObject, whose constructor
/// writes the geometry's local AABB: that write would race between concurrent queries.
struct FootprintGeometry {
  struct Piece {
    fcl::Transform3d local;
    fcl::CollisionObjectd prototype;
  };
  std::vector<Piece> pieces;
  double bounding_radius = 0.0;
  Shape2D shape;

  explicit FootprintGeometry(Shape2D outline) : shape(std::move(outline)) {}

  void add(Solid solid) {
    pieces.push_back({solid.local, fcl::CollisionObjectd(solid.geometry, solid.local)});
  }
};
}  // namespace detail

Footprint::Footprint(const Circle& circle) {
  auto g = std::make_shared<detail::FootprintGeometry>(circle);
  g->add(sphere_solid(circle));
  g->bounding_radius = circle.center().norm() + circle.radius();
  geometry_ = std::move(g);
}

Footprint::Footprint(const OrientedBox& b) {
  auto g = std::make_shared<detail::FootprintGeometry>(b);
  g->add(box_solid(b));
  for (const auto& corner : b.corners()) g->bounding_radius = std::max(g->bounding_radius, corner.norm());
  geometry_ = std::move(g);
}

Footprint::Footprint(const Polygon& polygon) {
  auto g = std::make_shared<detail::FootprintGeometry>(polygon);
  for (auto& solid : solids(polygon)) g->add(std::move(solid));
  for (const auto& v : polygon.vertices()) g->bounding_radius = std::max(g->bounding_radius, v.norm());
  geometry_ = std::move(g);
}

double Footprint::bounding_radius() const { return geometry_->bounding_radius; }
std::size_t Footprint::piece_count() const { return geometry_->pieces.size(); }
const Shape2D& Footprint::shape() const { return geometry_->shape; }

struct World2D::Impl {
  // Objects are held by pointer: the manager stores their addresses.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::vector<Shape2D> obstacles;

  std::size_t add(std::vector<Solid> parts, Shape2D shape) {
    for (auto& part : parts) {
      objects.push_back(std::make_unique<fcl::CollisionObjectd>(part.geometry, part.local));
      // registerObject inserts the leaf into the dynamic tree at once (no setup() pass needed).
      manager.registerObject(objects.back().get());
    }
    obstacles.push_back(std::move(shape));
    return obstacles.size() - 1;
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

bool World2D::collides(const Footprint& footprint, const Eigen::Vector3d& pose) const {
  const fcl::Transform3d placed = pose_transform(pose, "World2D::collides");
  for (const auto& piece : footprint.geometry().pieces) {
    fcl::CollisionObjectd object(piece.prototype);
    object.setTransform(placed * piece.local);
    object.computeAABB();
    fcl::DefaultCollisionData<double> data;  // stops at the first contact
    impl_->manager.collide(&object, &data, fcl::DefaultCollisionFunction<double>);
    if (data.result.isCollision()) return true;
  }
  return false;
}

double World2D::clearance(const Footprint& footprint, const Eigen::Vector3d& pose) const {
  const fcl::Transform3d placed = pose_transform(pose, "World2D::clearance");
  if (impl_->objects.empty()) return std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& piece : footprint.geometry().pieces) {
    fcl::CollisionObjectd object(piece.prototype);
    object.setTransform(placed * piece.local);
    object.computeAABB();
    // The broad phase skips every leaf whose AABB is farther than the best distance so far; FCL
    // reports a negative distance (-1, or minus a depth) for overlapping pairs, clamped to 0 here.
    fcl::DefaultDistanceData<double> data;
    // FCL's default GJK stopping tolerance (1e-6) left clearance errors up to 5e-5 against the
    // exact planar distance in the random-world test; at 1e-10 the worst error there is 5e-10.
    data.request.distance_tolerance = 1e-10;
    impl_->manager.distance(&object, &data, fcl::DefaultDistanceFunction<double>);
    if (data.result.min_distance <= 0.0) return 0.0;
    nearest = std::min(nearest, data.result.min_distance);
  }
  return nearest;
}

}  // namespace kinoplan::collision
