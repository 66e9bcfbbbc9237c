#pragma once
// The mapping of planar shapes onto FCL solids (include/kinoplan/collision/world.hpp explains it):
// a disc becomes a sphere centred at z = 0, a box an FCL box of height 2, a convex polygon piece a
// prism over z in [-1, 1]. Internal to the compiled library; the benchmark and the tests include it
// (from src/) to ask FCL itself about the same solids.

#include <Eigen/Geometry>
#include <memory>
#include <variant>
#include <vector>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include "kinoplan/collision/shapes.hpp"

namespace kinoplan::collision::fcl_solids {

/// Half the height of the prisms and boxes: every solid spans z in [-kHalfHeight, kHalfHeight]
/// (spheres are centred at z = 0). Any positive value gives the planar distances exactly.
inline constexpr double kHalfHeight = 1.0;

/// Rigid motion of the plane (p, angle) as an FCL transform about the z axis.
inline fcl::Transform3d planar_transform(const Eigen::Vector2d& p, double angle) {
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

inline Solid sphere_solid(const Circle& circle) {
  return {std::make_shared<fcl::Sphered>(circle.radius()), planar_transform(circle.center(), 0.0)};
}

inline Solid box_solid(const OrientedBox& b) {
  return {std::make_shared<fcl::Boxd>(b.size().x(), b.size().y(), 2.0 * kHalfHeight),
          planar_transform(b.center(), b.angle())};
}

/// The prism over a convex counter-clockwise polygon, expressed about the vertices' mean (so that
/// GJK works with small coordinates far from the origin).
inline Solid prism(const std::vector<Eigen::Vector2d>& piece) {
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

inline std::vector<Solid> solids(const Polygon& polygon) {
  std::vector<Solid> out;
  for (const auto& piece : polygon.convex_pieces()) out.push_back(prism(piece));
  return out;
}

/// The solids of any planar shape, each with the transform that places it in the shape's frame.
inline std::vector<Solid> solids(const Shape2D& shape) {
  if (const auto* c = std::get_if<Circle>(&shape)) return {sphere_solid(*c)};
  if (const auto* b = std::get_if<OrientedBox>(&shape)) return {box_solid(*b)};
  return solids(std::get<Polygon>(shape));
}

}  // namespace kinoplan::collision::fcl_solids
