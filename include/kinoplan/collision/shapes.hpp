#pragma once
/// \file shapes.hpp
/// Planar shapes of 2-D worlds and robot footprints (Section 14.1.3: the obstacle region C_obs of
/// (4.34) is built from these; X_obs follows by (14.2)). Every constructor validates its input and
/// throws kinoplan::invalid_argument naming the field ("Circle: radius must be positive ...").
///
/// No FCL type appears here; world.hpp maps the shapes onto FCL in src/collision/world2d.cpp.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {

/// A disc: every point within `radius` of `center`.
class Circle {
public:
  /// Throws unless center is finite and radius positive and finite.
  Circle(const Eigen::Vector2d& center, double radius) : center_(center), radius_(radius) {
    check::finite(center, "Circle", "center");
    check::positive(radius, "Circle", "radius");
  }
  const Eigen::Vector2d& center() const { return center_; }
  double radius() const { return radius_; }

private:
  Eigen::Vector2d center_;
  double radius_;
};

/// A rectangle of full extents `size` (along its own x and y axes), centred at `center` and
/// rotated by `angle` (radians, counter-clockwise) about its centre.
class OrientedBox {
public:
  /// Throws unless center and angle are finite and both size entries positive and finite.
  OrientedBox(const Eigen::Vector2d& center, const Eigen::Vector2d& size, double angle = 0.0)
      : center_(center), size_(size), angle_(angle) {
    check::finite(center, "OrientedBox", "center");
    for (int i = 0; i < 2; ++i)
      if (!std::isfinite(size[i]) || !(size[i] > 0.0))
        check::fail("OrientedBox", "size must be positive and finite, entry " + std::to_string(i) +
                                       " is " + check::format_number(size[i]));
    check::finite(angle, "OrientedBox", "angle");
  }
  const Eigen::Vector2d& center() const { return center_; }
  const Eigen::Vector2d& size() const { return size_; }
  double angle() const { return angle_; }
  /// The four corners, counter-clockwise.
  std::vector<Eigen::Vector2d> corners() const {
    const double c = std::cos(angle_), s = std::sin(angle_);
    const Eigen::Vector2d ex = 0.5 * size_.x() * Eigen::Vector2d(c, s);
    const Eigen::Vector2d ey = 0.5 * size_.y() * Eigen::Vector2d(-s, c);
    return {center_ - ex - ey, center_ + ex - ey, center_ + ex + ey, center_ - ex + ey};
  }

private:
  Eigen::Vector2d center_;
  Eigen::Vector2d size_;
  double angle_;
};

/// A simple polygon (convex or not), given by its outline in either orientation.
///
/// Rejected (kinoplan::invalid_argument, "Polygon: vertices ..."): fewer than 3 vertices, a
/// non-finite coordinate, two consecutive vertices that coincide, zero area, and outlines that
/// cross or touch themselves (any two non-adjacent edges meet, or adjacent edges fold back).
/// Collinear vertices are allowed and dropped from the stored outline.
///
/// The stored outline is counter-clockwise. A non-convex polygon is split into convex pieces by ear
/// clipping (triangles) followed by Hertel-Mehlhorn merging: removing a diagonal whenever both
/// pieces at its ends stay convex, which gives at most 4 times the minimum number of pieces.
class Polygon {
public:
  explicit Polygon(std::vector<Eigen::Vector2d> vertices);

  /// The outline, counter-clockwise, without collinear vertices.
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  /// Area (positive).
  double area() const { return area_; }
  bool is_convex() const { return convex_pieces_.size() == 1; }
  /// Convex pieces that tile the polygon (counter-clockwise each); the polygon itself if convex.
  const std::vector<std::vector<Eigen::Vector2d>>& convex_pieces() const { return convex_pieces_; }

private:
  std::vector<Eigen::Vector2d> vertices_;
  double area_ = 0.0;
  std::vector<std::vector<Eigen::Vector2d>> convex_pieces_;
};

/// Any planar shape: what a World2D stores for each obstacle and a Footprint for its outline.
using Shape2D = std::variant<Circle, OrientedBox, Polygon>;

}  // namespace kinoplan::collision
