#pragma once
/// \file goal.hpp
/// Goal regions X_goal (Formulation 14.1, item 8; Section 14.1.2: a planner stops when it reaches
/// a state in X_goal, which must have positive measure for a sampling-based planner to hit it):
/// a metric ball around a centre, or a per-coordinate box.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"

namespace kinoplan {

/// A goal region in the state space of a given Topology.
///
/// - `ball(center, radius, topology)`: { x : topology.distance(x, center) <= radius } (weighted,
///   angles the short way round, quaternion blocks by rotation angle, hence up to sign).
/// - `box(center, tolerance, topology)`: { x : |x_i - c_i| <= tol_i for every i }, where for an
///   angle coordinate x_i - c_i is wrap_angle(x_i - c_i) (compared on the circle), and a
///   quaternion block is compared up to sign: x's block is inside when q or -q is within the
///   tolerances of c's block coordinate by coordinate (q and -q are the same orientation). An
///   infinite tol_i leaves coordinate i free. Weights of the topology do not enter a box.
///
/// `distance(x)` is 0 inside and positive outside:
/// - ball: topology.distance(x, center) - radius (so a ball's distance is the metric distance to
///   the ball's boundary; the topology's distance satisfies the triangle inequality, so it is also
///   a lower bound on the distance from x to any state of the ball);
/// - box: the largest excess max_i max(0, |x_i - c_i| - tol_i) over the coordinates, in the
///   coordinate's own units (for a quaternion block, the smaller of the excesses for q and -q):
///   the Chebyshev distance from x to the box in the coordinates. It is not divided by the
///   tolerances (they may be 0 or infinite), so mixing lengths and angles is the caller's
///   concern, as in the box itself.
///
/// Every query checks the state's dimension and throws kinoplan::invalid_argument ("Goal::contains:
/// x has dimension ...") on a mismatch. Copyable; queries do not allocate.
class Goal {
public:
  enum class Kind { ball, box };

  /// Throws kinoplan::invalid_argument ("Goal: ...") unless center.size() == topology.dim(), the
  /// center is finite (a quaternion block of it nonzero), and radius is positive and finite.
  static Goal ball(Eigen::VectorXd center, double radius, Topology topology) {
    validate_center(center, topology);
    check::positive(radius, "Goal", "radius");
    Goal goal(Kind::ball, std::move(center), std::move(topology));
    goal.radius_ = radius;
    return goal;
  }

  /// Throws kinoplan::invalid_argument ("Goal: ...") unless center.size() == tolerance.size() ==
  /// topology.dim(), the center is finite (a quaternion block of it nonzero), and every tolerance
  /// is >= 0 and not NaN (+infinity allowed: the coordinate is free).
  static Goal box(Eigen::VectorXd center, Eigen::VectorXd tolerance, Topology topology) {
    validate_center(center, topology);
    check::dimension(tolerance.size(), topology.dim(), "Goal", "tolerance");
    for (Eigen::Index i = 0; i < tolerance.size(); ++i)
      if (std::isnan(tolerance(i)) || !(tolerance(i) >= 0.0))
        check::fail("Goal", "tolerance must be non-negative (infinity allowed), entry " + std::to_string(i) +
                                " is " + check::format_number(tolerance(i)));
    Goal goal(Kind::box, std::move(center), std::move(topology));
    goal.tolerance_ = std::move(tolerance);
    return goal;
  }

  Kind kind() const { return kind_; }
  const Eigen::VectorXd& center() const { return center_; }
  /// The radius of a ball; nullopt for a box.
  std::optional<double> radius() const { return kind_ == Kind::ball ? std::optional<double>(radius_) : std::nullopt; }
  /// The per-coordinate tolerances of a box; nullopt for a ball.
  const std::optional<Eigen::VectorXd>& tolerance() const { return tolerance_; }
  const Topology& topology() const { return topology_; }
  int dim() const { return topology_.dim(); }

  /// x in the region (see the class comment). A NaN coordinate is never inside.
  bool contains(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    check::dimension(x.size(), dim(), "Goal::contains", "x");
    if (kind_ == Kind::ball) return topology_.distance(x, center_) <= radius_;
    return box_excess(x) <= 0.0;
  }

  /// 0 inside, positive outside (see the class comment for the two definitions); NaN when x has
  /// a NaN coordinate.
  double distance(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    check::dimension(x.size(), dim(), "Goal::distance", "x");
    if (kind_ == Kind::ball) {
      const double d = topology_.distance(x, center_);
      if (std::isnan(d)) return d;
      return std::max(0.0, d - radius_);
    }
    return box_excess(x);
  }

private:
  Goal(Kind kind, Eigen::VectorXd center, Topology topology)
      : kind_(kind), center_(std::move(center)), topology_(std::move(topology)) {}

  static void validate_center(const Eigen::VectorXd& center, const Topology& topology) {
    check::dimension(center.size(), topology.dim(), "Goal", "center");
    check::finite(center, "Goal", "center");
    // Scanning left to right and skipping a whole block meets every block at its first
    // coordinate (as box_excess does).
    for (int i = 0; i < topology.dim(); ++i)
      if (topology.kind(i) == CoordinateKind::quaternion) {
        if (center.segment(i, 4).squaredNorm() == 0.0)
          check::fail("Goal", "center has a zero quaternion block at coordinate " + std::to_string(i));
        i += 3;
      }
  }

  // max_i max(0, |x_i - c_i| - tol_i); NaN if a compared difference is NaN.
  double box_excess(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    const Eigen::VectorXd& tol = *tolerance_;
    double excess = 0.0;
    bool nan = false;
    auto add = [&](double e) {
      if (std::isnan(e)) nan = true;
      else excess = std::max(excess, e);
    };
    // |d| - tol, with an infinite tolerance freeing the coordinate whatever d is (inf - inf).
    auto over = [&](double d, int i) { return std::isinf(tol(i)) ? (std::isnan(d) ? d : 0.0) : std::abs(d) - tol(i); };
    for (int i = 0; i < dim(); ++i) {
      const CoordinateKind kind = topology_.kind(i);
      if (kind == CoordinateKind::quaternion) {
        // The block x(i..i+3) against c(i..i+3), for q and for -q; the better sign counts.
        double plus = -std::numeric_limits<double>::infinity(), minus = plus;
        for (int k = i; k < i + 4; ++k) {
          plus = std::max(plus, over(x(k) - center_(k), k));
          minus = std::max(minus, over(-x(k) - center_(k), k));
        }
        add(std::isnan(plus) || std::isnan(minus) ? std::numeric_limits<double>::quiet_NaN() : std::min(plus, minus));
        i += 3;
      } else if (kind == CoordinateKind::angle) {
        add(over(wrap_angle(x(i) - center_(i)), i));
      } else {
        add(over(x(i) - center_(i), i));
      }
    }
    return nan ? std::numeric_limits<double>::quiet_NaN() : excess;
  }

  Kind kind_;
  Eigen::VectorXd center_;
  Topology topology_;
  double radius_ = 0.0;
  std::optional<Eigen::VectorXd> tolerance_;
};

}  // namespace kinoplan
