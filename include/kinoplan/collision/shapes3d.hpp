#pragma once
/// \file shapes3d.hpp
/// Solids of 3-D worlds and robot bodies (Section 14.1.3: the obstacle region C_obs of (4.34) in
/// W = R^3 is built from these; X_obs follows by (14.2)). Every constructor validates its input
/// and throws kinoplan::invalid_argument naming the field ("Sphere: radius must be positive ...").
///
/// No FCL type appears here; world3d.hpp maps the shapes onto FCL in src/collision/world3d.cpp.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {

namespace detail {
/// Throws unless `rotation` is a rotation matrix: finite, R^T R = I within 1e-9 entrywise, and
/// det R = +1 (within 1e-9; a reflection has det -1). Messages "<where>: rotation ...".
inline void check_rotation(const Eigen::Matrix3d& rotation, std::string_view where) {
  check::finite(rotation, where, "rotation");
  const double off = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= 1e-9))
    check::fail(where, "rotation must be orthonormal (R^T R = I within 1e-9), the largest deviation is " +
                           check::format_number(off));
  const double det = rotation.col(0).cross(rotation.col(1)).dot(rotation.col(2));
  if (!(std::abs(det - 1.0) <= 1e-9))
    check::fail(where, "rotation must have determinant +1 (a proper rotation), got " + check::format_number(det));
}

/// Throws unless every entry of `size` is positive and finite.
inline void check_size(const Eigen::Vector3d& size, std::string_view where) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(size[i]) || !(size[i] > 0.0))
      check::fail(where, "size must be positive and finite, entry " + std::to_string(i) + " is " +
                             check::format_number(size[i]));
}
}  // namespace detail

/// A box of full extents `size` along its own axes, centred at `center`, its axes the columns of
/// `rotation` (box frame to parent frame).
class Box3 {
public:
  /// Throws unless center is finite, every size entry positive and finite, and rotation a proper
  /// rotation matrix (finite, orthonormal within 1e-9, det +1).
  Box3(const Eigen::Vector3d& center, const Eigen::Vector3d& size,
       const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity())
      : center_(center), size_(size), rotation_(rotation) {
    check::finite(center, "Box3", "center");
    detail::check_size(size, "Box3");
    detail::check_rotation(rotation, "Box3");
  }
  const Eigen::Vector3d& center() const { return center_; }
  const Eigen::Vector3d& size() const { return size_; }
  const Eigen::Matrix3d& rotation() const { return rotation_; }

private:
  Eigen::Vector3d center_;
  Eigen::Vector3d size_;
  Eigen::Matrix3d rotation_;
};

/// A ball: every point within `radius` of `center`.
class Sphere {
public:
  /// Throws unless center is finite and radius positive and finite.
  Sphere(const Eigen::Vector3d& center, double radius) : center_(center), radius_(radius) {
    check::finite(center, "Sphere", "center");
    check::positive(radius, "Sphere", "radius");
  }
  const Eigen::Vector3d& center() const { return center_; }
  double radius() const { return radius_; }

private:
  Eigen::Vector3d center_;
  double radius_;
};

/// A solid circular cylinder of `radius` and `length`, centred at `center` (its axis runs from
/// center - (length / 2) axis() to center + (length / 2) axis()), axis() = rotation * e_z.
class Cylinder {
public:
  /// Throws unless center is finite, radius and length positive and finite, rotation a proper
  /// rotation matrix.
  Cylinder(const Eigen::Vector3d& center, double radius, double length,
           const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity())
      : center_(center), radius_(radius), length_(length), rotation_(rotation) {
    check::finite(center, "Cylinder", "center");
    check::positive(radius, "Cylinder", "radius");
    check::positive(length, "Cylinder", "length");
    detail::check_rotation(rotation, "Cylinder");
  }
  const Eigen::Vector3d& center() const { return center_; }
  double radius() const { return radius_; }
  double length() const { return length_; }
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  /// The unit axis direction rotation * e_z.
  Eigen::Vector3d axis() const { return rotation_.col(2); }

private:
  Eigen::Vector3d center_;
  double radius_;
  double length_;
  Eigen::Matrix3d rotation_;
};

/// A triangle mesh: a surface, not a solid. Collision with a mesh means touching one of its
/// triangles, so a body entirely inside a closed mesh does not collide with it, and its clearance
/// is its distance to the surface (FCL's semantics for BVH models). Fill a closed mesh with a
/// box, sphere or cylinder where the inside must be forbidden.
///
/// Rejected ("TriangleMesh: ..."): no triangle, a non-finite vertex, an index outside
/// [0, vertex count), a triangle of zero area (twice its area at most 1e-12 times its longest
/// edge squared: repeated or collinear vertices).
class TriangleMesh {
public:
  TriangleMesh(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<int, 3>> triangles);

  /// Loads an OBJ or STL file, chosen by the extension (.obj / .stl, any case).
  ///
  /// OBJ: `v x y z [w]` records and `f` records whose entries are `i`, `i/j`, `i//k` or `i/j/k`
  /// (1-based; a face may use only vertices defined before it, as the format specifies; negative
  /// indices count back from the last vertex defined so far); faces of more
  /// than three vertices are fan-triangulated (0, k, k + 1), so they must be convex and planar;
  /// `#` starts a comment; all other records (vt, vn, o, g, s, usemtl, mtllib, ...) are ignored.
  /// STL: binary when the file size is exactly 84 + 50 n for the triangle count n stored at byte
  /// 80 (the "solid" prefix is not trusted: binary files often start with it too), ASCII
  /// ("solid / facet normal / outer loop / vertex x3 / endloop / endfacet / endsolid")
  /// otherwise; identical STL vertices are merged.
  ///
  /// Errors (kinoplan::invalid_argument) name the file, the line (OBJ, ASCII STL) or triangle
  /// (binary STL) and the reason, e.g. "TriangleMesh::load: cube.obj line 7: face index 9 out of
  /// range (8 vertices)"; a missing or unreadable file, an unknown extension, a truncated binary
  /// STL and an empty mesh are reported the same way.
  static TriangleMesh load(const std::string& path);

  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }

private:
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<int, 3>> triangles_;
};

/// Any 3-D shape: what a World3D stores for each obstacle and a Body3D for each part.
using Shape3D = std::variant<Box3, Sphere, Cylinder, TriangleMesh>;

}  // namespace kinoplan::collision
