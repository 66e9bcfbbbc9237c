// World3D and Body3D on top of FCL 0.7 (world3d.hpp).
#include "kinoplan/collision/world3d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>

#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {

namespace {

fcl::Transform3d make_transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = rotation;
  t.translation() = translation;
  return t;
}

/// A shape's FCL geometry with the transform that places it in its parent frame.
struct Solid {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d local;
};

Solid solid(const Shape3D& shape) {
  return std::visit(
      [](const auto& s) -> Solid {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box3>) {
          return {std::make_shared<fcl::Boxd>(s.size().x(), s.size().y(), s.size().z()),
                  make_transform(s.rotation(), s.center())};
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return {std::make_shared<fcl::Sphered>(s.radius()), make_transform(Eigen::Matrix3d::Identity(), s.center())};
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          // FCL's cylinder is centred on its frame's origin with its axis along z, as ours.
          return {std::make_shared<fcl::Cylinderd>(s.radius(), s.length()), make_transform(s.rotation(), s.center())};
        } else {
          auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
          std::vector<fcl::Vector3d> points(s.vertices().begin(), s.vertices().end());
          std::vector<fcl::Triangle> triangles;
          triangles.reserve(s.triangles().size());
          for (const auto& t : s.triangles())
            triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                                   static_cast<std::size_t>(t[2]));
          model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
          model->addSubModel(points, triangles);
          model->endModel();
          return {model, fcl::Transform3d::Identity()};
        }
      },
      shape);
}

/// max |x| over the points x of the shape (the body origin is the frame's origin).
double farthest_point(const Shape3D& shape) {
  return std::visit(
      [](const auto& s) -> double {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box3>) {
          // |x| is convex, so its maximum over the box is at a corner.
          double best = 0.0;
          for (int k = 0; k < 8; ++k) {
            const Eigen::Vector3d corner(k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5);
            best = std::max(best, (s.center() + s.rotation() * corner.cwiseProduct(s.size())).norm());
          }
          return best;
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return s.center().norm() + s.radius();
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          // In the cylinder's frame the centre is c = (c1, c2, c3) and a point is
          // (rho cos phi, rho sin phi, z), rho <= r, |z| <= L / 2; |c + point|^2 splits into a radial
          // part, largest (sqrt(c1^2 + c2^2) + r)^2, and an axial part, largest (|c3| + L / 2)^2.
          const Eigen::Vector3d c = s.rotation().transpose() * s.center();
          return std::hypot(std::hypot(c.x(), c.y()) + s.radius(), std::abs(c.z()) + 0.5 * s.length());
        } else {
          // The mesh lies in the convex hull of its vertices.
          double best = 0.0;
          for (const auto& v : s.vertices()) best = std::max(best, v.norm());
          return best;
        }
      },
      shape);
}

/// A solid for World3D::clearance_bound: a ball or a box (a cylinder's bounding box), with its
/// bounding ball. A mesh has none (`convex` false).
struct Convex {
  bool convex = true;
  bool ball = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // box: its axes as columns
  Eigen::Vector3d half = Eigen::Vector3d::Zero();      // box: half extents
  double radius = 0.0;                                 // the ball's radius, or the box's bounding ball's
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();    // half extents of its axis-aligned bounding box
};

/// The half extents of the axis-aligned bounding box of c (in the frame c is expressed in).
Eigen::Vector3d extent_of(const Convex& c) {
  return c.ball ? Eigen::Vector3d::Constant(c.radius) : Eigen::Vector3d(c.axes.cwiseAbs() * c.half);
}

Convex convex_of(const Shape3D& shape) {
  return std::visit(
      [](const auto& s) -> Convex {
        using T = std::decay_t<decltype(s)>;
        Convex c;
        if constexpr (std::is_same_v<T, Box3>) {
          c.center = s.center();
          c.axes = s.rotation();
          c.half = 0.5 * s.size();
        } else if constexpr (std::is_same_v<T, Sphere>) {
          c.ball = true;
          c.center = s.center();
          c.radius = s.radius();
          c.extent = extent_of(c);
          return c;
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          c.center = s.center();
          c.axes = s.rotation();  // axis along the third column, as the cylinder's
          c.half = Eigen::Vector3d(s.radius(), s.radius(), 0.5 * s.length());
        } else {
          c.convex = false;
          return c;
        }
        c.radius = c.half.norm();
        c.extent = extent_of(c);
        return c;
      },
      shape);
}

/// The solid `c` (in the body frame) placed by rotation R and translation p.
Convex placed_convex(const Convex& c, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position) {
  Convex out = c;
  out.center = rotation * c.center + position;
  out.axes = rotation * c.axes;
  out.extent = extent_of(out);
  return out;
}

/// The distance between the axis-aligned bounding boxes of a and b: a lower bound on theirs.
double bounding_box_gap(const Convex& a, const Convex& b) {
  return ((b.center - a.center).cwiseAbs() - a.extent - b.extent).cwiseMax(0.0).norm();
}

/// Distance from point x to box b (clamped in the box frame).
double point_box_distance(const Eigen::Vector3d& x, const Convex& b) {
  const Eigen::Vector3d local = b.axes.transpose() * (x - b.center);
  return (local.cwiseAbs() - b.half).cwiseMax(0.0).norm();
}

/// The largest gap between the projections of boxes a and b over the 15 axes of the
/// separating-axis test (negative when they overlap), computed in a's frame as in Ericson,
/// Real-Time Collision Detection, Section 4.4.1: with R = A^T B (R_ij = a_i . b_j) and t the
/// centre offset in a's frame, the face axes a_i and b_j and the edge axes a_i x b_j (of length
/// sqrt(1 - R_ij^2); nearly parallel edges, length below 1e-3, are left to the face axes).
/// Returns as soon as the gap reaches `enough` (the caller's best bound so far: a larger gap
/// changes nothing), face axes first, the cheaper ones.
double box_box_gap(const Convex& a, const Convex& b, double enough) {
  const Eigen::Matrix3d R = a.axes.transpose() * b.axes;
  const Eigen::Matrix3d absR = R.cwiseAbs();
  const Eigen::Vector3d t = a.axes.transpose() * (b.center - a.center);
  const Eigen::Vector3d& ea = a.half;
  const Eigen::Vector3d& eb = b.half;
  double gap = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) gap = std::max(gap, std::abs(t(i)) - ea(i) - absR.row(i).dot(eb));
  for (int j = 0; j < 3; ++j) gap = std::max(gap, std::abs(t.dot(R.col(j))) - absR.col(j).dot(ea) - eb(j));
  if (gap >= enough) return gap;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const double n2 = 1.0 - R(i, j) * R(i, j);
      if (!(n2 > 1e-6)) continue;
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double separation = std::abs(t(i2) * R(i1, j) - t(i1) * R(i2, j));
      const double ra = ea(i1) * absR(i2, j) + ea(i2) * absR(i1, j);
      const double rb = eb(j1) * absR(i, j2) + eb(j2) * absR(i, j1);
      gap = std::max(gap, (separation - ra - rb) / std::sqrt(n2));
    }
  }
  return gap;
}

/// A lower bound on the distance between two solids (0 when they may overlap): see
/// World3D::clearance_bound. Between boxes it may stop short of the best bound once it reaches
/// `enough`.
double pair_bound(const Convex& a, const Convex& b, double enough) {
  if (a.ball || b.ball) {
    if (a.ball && b.ball) return std::max((b.center - a.center).norm() - a.radius - b.radius, 0.0);
    const Convex& ball = a.ball ? a : b;
    const Convex& box = a.ball ? b : a;
    return std::max(point_box_distance(ball.center, box) - ball.radius, 0.0);
  }
  return std::max(box_box_gap(a, b, enough), 0.0);
}

fcl::Transform3d placement(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation, const char* where) {
  check::finite(position, where, "position");
  check::finite(orientation.coeffs(), where, "orientation");
  const double norm = orientation.norm();
  if (!(norm > 0.0)) check::fail(where, "orientation must be a non-zero quaternion");
  const Eigen::Quaterniond unit(orientation.coeffs() / norm);
  return make_transform(unit.toRotationMatrix(), position);
}

}  // namespace

namespace detail {
/// The body's parts, each with a prototype collision object. Queries copy the prototype (sharing
/// the geometry) instead of constructing a CollisionObject, whose constructor writes the
/// geometry's local AABB: that write would race between concurrent queries.
struct BodyGeometry {
  struct Part {
    fcl::Transform3d local;
    fcl::CollisionObjectd prototype;
  };
  std::vector<Part> parts;
  std::vector<Shape3D> shapes;
  std::vector<Convex> convex;  // for clearance_bound
  bool all_convex = true;      // no mesh
  double bounding_radius = 0.0;

  explicit BodyGeometry(std::vector<Shape3D> given) : shapes(std::move(given)) {
    if (shapes.empty()) check::fail("Body3D", "parts must not be empty");
    for (const Shape3D& shape : shapes) {
      Solid s = solid(shape);
      parts.push_back({s.local, fcl::CollisionObjectd(s.geometry, s.local)});
      convex.push_back(convex_of(shape));
      all_convex = all_convex && convex.back().convex;
      bounding_radius = std::max(bounding_radius, farthest_point(shape));
    }
  }
};
}  // namespace detail

Body3D::Body3D(Shape3D part) : Body3D(std::vector<Shape3D>{std::move(part)}) {}
Body3D::Body3D(std::vector<Shape3D> parts)
    : geometry_(std::make_shared<const detail::BodyGeometry>(std::move(parts))) {}

const std::vector<Shape3D>& Body3D::parts() const { return geometry_->shapes; }
double Body3D::bounding_radius() const { return geometry_->bounding_radius; }

struct World3D::Impl {
  // Objects are held by pointer: the manager stores their addresses.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  std::vector<Shape3D> obstacles;
  std::vector<Convex> convex;  // for clearance_bound
  bool all_convex = true;      // no mesh

  std::size_t add(Shape3D shape) {
    Solid s = solid(shape);
    convex.push_back(convex_of(shape));
    all_convex = all_convex && convex.back().convex;
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(s.geometry, s.local));
    // registerObject inserts the leaf into the dynamic tree at once (no setup() pass needed).
    manager.registerObject(objects.back().get());
    obstacles.push_back(std::move(shape));
    return obstacles.size() - 1;
  }
};

World3D::World3D() : impl_(std::make_unique<Impl>()) {}
World3D::~World3D() = default;
World3D::World3D(World3D&&) noexcept = default;
World3D& World3D::operator=(World3D&&) noexcept = default;

std::size_t World3D::add_box(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                             const Eigen::Matrix3d& rotation) {
  return impl_->add(Box3(center, size, rotation));
}
std::size_t World3D::add_sphere(const Eigen::Vector3d& center, double radius) {
  return impl_->add(Sphere(center, radius));
}
std::size_t World3D::add_cylinder(const Eigen::Vector3d& center, double radius, double length,
                                  const Eigen::Matrix3d& rotation) {
  return impl_->add(Cylinder(center, radius, length, rotation));
}
std::size_t World3D::add_mesh(TriangleMesh mesh) { return impl_->add(std::move(mesh)); }
std::size_t World3D::add(const Shape3D& shape) { return impl_->add(shape); }

std::size_t World3D::size() const { return impl_->obstacles.size(); }
const std::vector<Shape3D>& World3D::obstacles() const { return impl_->obstacles; }

bool World3D::collides(const Body3D& body, const Eigen::Vector3d& position,
                       const Eigen::Quaterniond& orientation) const {
  const fcl::Transform3d placed = placement(position, orientation, "World3D::collides");
  for (const auto& part : body.geometry().parts) {
    fcl::CollisionObjectd object(part.prototype);
    object.setTransform(placed * part.local);
    object.computeAABB();
    fcl::DefaultCollisionData<double> data;  // stops at the first contact
    impl_->manager.collide(&object, &data, fcl::DefaultCollisionFunction<double>);
    if (data.result.isCollision()) return true;
  }
  return false;
}

double World3D::clearance(const Body3D& body, const Eigen::Vector3d& position,
                          const Eigen::Quaterniond& orientation) const {
  const fcl::Transform3d placed = placement(position, orientation, "World3D::clearance");
  if (impl_->objects.empty()) return std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& part : body.geometry().parts) {
    fcl::CollisionObjectd object(part.prototype);
    object.setTransform(placed * part.local);
    object.computeAABB();
    // The broad phase skips every leaf whose AABB is farther than the best distance so far; FCL
    // reports a negative distance (-1, or minus a depth) for overlapping pairs, clamped to 0 here.
    fcl::DefaultDistanceData<double> data;
    // FCL's default GJK stopping tolerance (1e-6) is far coarser than the distances the segment
    // certificate relies on; 1e-10 as in World2D.
    data.request.distance_tolerance = 1e-10;
    impl_->manager.distance(&object, &data, fcl::DefaultDistanceFunction<double>);
    if (data.result.min_distance <= 0.0) return 0.0;
    nearest = std::min(nearest, data.result.min_distance);
  }
  return nearest;
}

double World3D::clearance_bound(const Body3D& body, const Eigen::Vector3d& position,
                                const Eigen::Quaterniond& orientation) const {
  const fcl::Transform3d placed = placement(position, orientation, "World3D::clearance_bound");
  const detail::BodyGeometry& geometry = body.geometry();
  if (!impl_->all_convex || !geometry.all_convex) return clearance(body, position, orientation);
  const Eigen::Matrix3d rotation = placed.linear();
  double nearest = std::numeric_limits<double>::infinity();
  for (const Convex& part : geometry.convex) {
    const Convex a = placed_convex(part, rotation, position);
    for (const Convex& b : impl_->convex) {
      // The bounding balls and boxes first: a pair that cannot come closer than `nearest` is
      // skipped. Each of the three is a lower bound on the pair's distance, so is the largest.
      const double balls = (b.center - a.center).norm() - a.radius - b.radius;
      if (balls >= nearest) continue;
      const double boxes = bounding_box_gap(a, b);
      if (boxes >= nearest) continue;
      nearest = std::min(nearest, std::max({balls, boxes, pair_bound(a, b, nearest)}));
      if (nearest <= 0.0) return 0.0;
    }
  }
  return nearest;
}

}  // namespace kinoplan::collision
