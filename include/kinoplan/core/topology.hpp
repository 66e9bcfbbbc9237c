#pragma once
/// \file topology.hpp
/// The topology of a state space X given in coordinates (Section 14.3.1, "Sampling theory"):
/// each coordinate is a real interval, an angle on S^1, or part of a unit-quaternion block
/// (four coordinates (a, b, c, d), a the scalar part, for 3-D orientations). The topology knows
/// how to normalise a state, measure a weighted distance, interpolate along the geodesic and test
/// bounds. It never allocates after construction.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "kinoplan/core/attributes.hpp"
#include "kinoplan/core/errors.hpp"

namespace kinoplan {

inline constexpr double pi = std::numbers::pi;

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double angle) {
  if (angle > -pi && angle <= pi) return angle;  // the common case, without a division
  double wrapped = std::remainder(angle, 2.0 * pi);  // in [-pi, pi]
  if (wrapped <= -pi) wrapped += 2.0 * pi;
  return wrapped;
}

namespace detail {
// Quaternion blocks are read and written coefficient by coefficient: a 4-block view of a short
// fixed-size vector would make GCC warn about (unreachable) out-of-bounds packet loads.
template <class Derived>
Eigen::Vector4d load4(const Eigen::MatrixBase<Derived>& x, int i) {
  return {x(i), x(i + 1), x(i + 2), x(i + 3)};
}
template <class Derived>
void store4(Eigen::MatrixBase<Derived>& x, int i, const Eigen::Vector4d& q) {
  for (int k = 0; k < 4; ++k) x(i + k) = q(k);
}
// True when a vector type can hold a quaternion block at all.
template <class Derived>
constexpr bool may_hold_quaternion =
    Derived::SizeAtCompileTime == Eigen::Dynamic || Derived::SizeAtCompileTime >= 4;
}  // namespace detail

/// Kind of one coordinate of the state space.
enum class CoordinateKind : std::uint8_t {
  real,        ///< an interval of R, possibly unbounded
  angle,       ///< S^1, represented in (-pi, pi]
  quaternion,  ///< one of the four coordinates of a unit-quaternion block
};

/// How the weighted coordinate differences w_i d_i combine into one distance.
enum class MetricCombination : std::uint8_t {
  /// sqrt(sum_i (w_i d_i)^2) over all coordinates (the Cartesian product method, (5.4), with L2).
  euclidean,
  /// sum over the blocks B of sqrt(sum_{i in B} (w_i d_i)^2): the blocks are the maximal runs of
  /// consecutive real coordinates of equal weight, each angle and each quaternion block. This is
  /// OMPL's CompoundStateSpace distance (the weighted sum of its subspaces' distances) for the
  /// compound space of RealVector, SO2 and SO3 subspaces built the same way (bench/ompl_control.hpp).
  block_sum,
};

/// Per-coordinate description of a state space and the operations that depend on it.
class Topology {
public:
  Topology() = default;

  /// `dim` unbounded real coordinates of weight 1.
  explicit Topology(int dim) {
    if (dim < 0) check::fail("Topology", "dim must be non-negative, got " + std::to_string(dim));
    coordinates_.resize(static_cast<std::size_t>(dim));
  }

  int dim() const { return static_cast<int>(coordinates_.size()); }
  CoordinateKind kind(int i) const { return at(i).kind; }
  double lower(int i) const { return at(i).lower; }
  double upper(int i) const { return at(i).upper; }
  double weight(int i) const { return at(i).weight; }
  bool is_angle(int i) const { return kind(i) == CoordinateKind::angle; }

  /// Coordinate i is real with bounds [lower, upper] (either may be infinite).
  Topology& set_real(int i, double lower = -std::numeric_limits<double>::infinity(),
                     double upper = std::numeric_limits<double>::infinity()) {
    if (std::isnan(lower) || std::isnan(upper) || !(lower <= upper))
      check::fail("Topology::set_real", "bounds must satisfy lower <= upper, got [" +
                                            check::format_number(lower) + ", " +
                                            check::format_number(upper) + "]");
    Coordinate& c = mutable_at(i);
    c.kind = CoordinateKind::real;
    c.lower = lower;
    c.upper = upper;
    reindex();
    return *this;
  }

  /// Coordinate i is an angle on S^1, kept in (-pi, pi].
  Topology& set_angle(int i) {
    Coordinate& c = mutable_at(i);
    c.kind = CoordinateKind::angle;
    c.lower = -pi;
    c.upper = pi;
    reindex();
    return *this;
  }

  /// Coordinates first..first+3 form a unit quaternion (a, b, c, d), a the scalar part.
  Topology& set_quaternion(int first) {
    if (first < 0 || first + 4 > dim())
      check::fail("Topology::set_quaternion", "block [" + std::to_string(first) + ", " +
                                                  std::to_string(first + 4) +
                                                  ") does not fit a space of dimension " +
                                                  std::to_string(dim()));
    for (int k = 0; k < 4; ++k) {
      Coordinate& c = mutable_at(first + k);
      c.kind = CoordinateKind::quaternion;
      c.lower = -1.0;
      c.upper = 1.0;
      c.block_start = first;
    }
    reindex();
    return *this;
  }

  /// Weight of coordinate i in the distance. For a quaternion block the weight of its first
  /// coordinate scales the rotation angle.
  Topology& set_weight(int i, double weight) {
    check::non_negative(weight, "Topology::set_weight", "weight");
    mutable_at(i).weight = weight;
    reindex();  // the blocks of block_sum follow the weights
    return *this;
  }

  /// How distance() combines the coordinates (default: euclidean).
  Topology& set_combination(MetricCombination combination) {
    combination_ = combination;
    return *this;
  }
  MetricCombination combination() const { return combination_; }
  /// The blocks of MetricCombination::block_sum: block_of(i) in 0 .. block_count() - 1,
  /// non-decreasing in i (a quaternion block's four coordinates share one).
  int block_of(int i) const { return at(i).block; }
  int block_count() const { return dim() == 0 ? 0 : coordinates_.back().block + 1; }

  /// Brings x to its canonical representation: angles into (-pi, pi], quaternion blocks to unit
  /// norm. Bounds of real coordinates are not enforced (that is a validity question).
  template <class Derived>
  KINOPLAN_ALWAYS_INLINE void normalize(Eigen::MatrixBase<Derived>& x) const {
    // Runs after every integration step: visits only the coordinates that need it.
    for (const int i : angle_indices_) x(i) = wrap_angle(x(i));
    if constexpr (detail::may_hold_quaternion<Derived>)
      for (const int i : quaternion_starts_) normalize_quaternion(x, i);
  }

  /// Signed per-coordinate difference b - a on the manifold: angles take the short way
  /// (result in (-pi, pi]). Quaternion blocks give the plain componentwise difference of b and the
  /// representative of a in the same hemisphere.
  template <class A, class B, class Out>
  void difference(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                  Eigen::MatrixBase<Out>& out) const {
    for (int i = 0; i < dim(); ++i) {
      const Coordinate& c = coordinates_[static_cast<std::size_t>(i)];
      if (c.kind == CoordinateKind::angle) {
        out(i) = wrap_angle(b(i) - a(i));
      } else if (c.kind == CoordinateKind::quaternion && c.block_start == i) {
        if constexpr (detail::may_hold_quaternion<Out>) {
          const Eigen::Vector4d qa = detail::load4(a, i), qb = detail::load4(b, i);
          detail::store4(out, i, qb - (qa.dot(qb) < 0 ? -1.0 : 1.0) * qa);
        }
        i += 3;
      } else {
        out(i) = b(i) - a(i);
      }
    }
  }

  /// Rotation angle in [0, pi] between the orientations of two unit quaternions.
  template <class A, class B>
  static double quaternion_angle(const Eigen::MatrixBase<A>& qa, const Eigen::MatrixBase<B>& qb) {
    const double cosine = std::min(1.0, std::abs(qa.dot(qb)) / (qa.norm() * qb.norm()));
    return 2.0 * std::acos(cosine);
  }

  /// Weighted distance sqrt(sum_i (w_i d_i)^2), where d_i is the difference along the manifold
  /// (short way round for angles, rotation angle for a quaternion block); with
  /// MetricCombination::block_sum the sum over the blocks of each block's sqrt.
  template <class A, class B>
  double distance(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) const {
    if (combination_ == MetricCombination::block_sum) [[unlikely]]
      return block_sum_distance(a, b);
    double sum = 0.0;
    for (int i = 0; i < dim(); ++i) {
      const Coordinate& c = coordinates_[static_cast<std::size_t>(i)];
      const double d = coordinate_difference(a, b, c.kind, i);
      sum += c.weight * c.weight * d * d;
      if (c.kind == CoordinateKind::quaternion) i += 3;  // the block's other three coordinates
    }
    return std::sqrt(sum);
  }

  /// Point at fraction s in [0, 1] of the geodesic from a to b: straight for reals, the short way
  /// round for angles, spherical linear interpolation (short way) for quaternion blocks.
  template <class A, class B, class Out>
  void interpolate(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b, double s,
                   Eigen::MatrixBase<Out>& out) const {
    for (int i = 0; i < dim(); ++i) {
      const Coordinate& c = coordinates_[static_cast<std::size_t>(i)];
      if (c.kind == CoordinateKind::angle) {
        out(i) = wrap_angle(a(i) + s * wrap_angle(b(i) - a(i)));
      } else if (c.kind == CoordinateKind::quaternion && c.block_start == i) {
        if constexpr (detail::may_hold_quaternion<Out>) {
          const Eigen::Vector4d qa = detail::load4(a, i).normalized();
          Eigen::Vector4d qb = detail::load4(b, i).normalized();
          double cosine = qa.dot(qb);
          if (cosine < 0) {
            qb = -qb;
            cosine = -cosine;
          }
          if (cosine > 1.0 - 1e-12) {
            detail::store4(out, i, ((1 - s) * qa + s * qb).normalized());
          } else {
            const double omega = std::acos(cosine);
            const double sin_omega = std::sin(omega);
            detail::store4(out, i,
                           (std::sin((1 - s) * omega) / sin_omega) * qa +
                               (std::sin(s * omega) / sin_omega) * qb);
          }
        }
        i += 3;
      } else {
        out(i) = a(i) + s * (b(i) - a(i));
      }
    }
  }

  /// True when every real coordinate lies in its bounds (angles and quaternions always do once
  /// normalised) and every entry is finite.
  template <class A>
  bool within_bounds(const Eigen::MatrixBase<A>& x) const {
    for (int i = 0; i < dim(); ++i) {
      const Coordinate& c = coordinates_[static_cast<std::size_t>(i)];
      if (!std::isfinite(x(i))) return false;
      if (c.kind == CoordinateKind::real && (x(i) < c.lower || x(i) > c.upper)) return false;
    }
    return true;
  }

private:
  // d_i of coordinate i (the rotation angle at the first coordinate of a quaternion block, whose
  // other three coordinates the callers skip): one definition for both combinations.
  template <class A, class B>
  KINOPLAN_ALWAYS_INLINE static double coordinate_difference(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                                             CoordinateKind kind, int i) {
    if (kind == CoordinateKind::angle) return wrap_angle(b(i) - a(i));
    if (kind == CoordinateKind::quaternion) {
      if constexpr (detail::may_hold_quaternion<A>)
        return quaternion_angle(detail::load4(a, i), detail::load4(b, i));
      return 0.0;
    }
    return b(i) - a(i);
  }

  template <class A, class B>
  double block_sum_distance(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) const {
    double total = 0.0, block = 0.0;
    for (int i = 0; i < dim(); ++i) {
      const Coordinate& c = coordinates_[static_cast<std::size_t>(i)];
      const double d = coordinate_difference(a, b, c.kind, i);
      block += c.weight * c.weight * d * d;
      if (c.kind == CoordinateKind::quaternion) i += 3;
      if (i + 1 == dim() || coordinates_[static_cast<std::size_t>(i + 1)].block != c.block) {
        total += std::sqrt(block);
        block = 0.0;
      }
    }
    return total;
  }

  // q / |q| for the block x(i), ..., x(i + 3) (left alone if it is zero).
  template <class Derived>
  KINOPLAN_ALWAYS_INLINE static void normalize_quaternion(Eigen::MatrixBase<Derived>& x, int i) {
    const double squared_norm = (x(i) * x(i) + x(i + 1) * x(i + 1)) + (x(i + 2) * x(i + 2) + x(i + 3) * x(i + 3));
    const double e = squared_norm - 1.0;
    double scale;
    if (std::fabs(e) < 1e-6) [[likely]] {
      scale = (0.375 * e - 0.5) * e + 1.0;
    } else if (squared_norm > 0.0) {
      scale = 1.0 / std::sqrt(squared_norm);
    } else {
      return;
    }
    for (int k = 0; k < 4; ++k) x(i + k) *= scale;
  }

  struct Coordinate {
    CoordinateKind kind = CoordinateKind::real;
    double lower = -std::numeric_limits<double>::infinity();
    double upper = std::numeric_limits<double>::infinity();
    double weight = 1.0;
    int block_start = -1;  // first coordinate of the quaternion block, or -1
    int block = 0;         // block of MetricCombination::block_sum
  };

  const Coordinate& at(int i) const {
    if (i < 0 || i >= dim())
      check::fail("Topology", "coordinate index " + std::to_string(i) + " out of range [0, " +
                                  std::to_string(dim()) + ")");
    return coordinates_[static_cast<std::size_t>(i)];
  }
  Coordinate& mutable_at(int i) { return const_cast<Coordinate&>(at(i)); }

  void reindex() {
    angle_indices_.clear();
    quaternion_starts_.clear();
    int block = -1;
    for (int i = 0; i < dim(); ++i) {
      Coordinate& c = coordinates_[static_cast<std::size_t>(i)];
      if (c.kind == CoordinateKind::angle) angle_indices_.push_back(i);
      if (c.kind == CoordinateKind::quaternion && c.block_start == i) quaternion_starts_.push_back(i);
      // A real coordinate continues the block of a real predecessor of the same weight; a
      // quaternion coordinate continues its own block; anything else starts a block.
      const Coordinate* previous = i > 0 ? &coordinates_[static_cast<std::size_t>(i - 1)] : nullptr;
      const bool continues =
          previous && ((c.kind == CoordinateKind::real && previous->kind == CoordinateKind::real &&
                        previous->weight == c.weight) ||
                       (c.kind == CoordinateKind::quaternion && c.block_start != i));
      c.block = continues ? block : ++block;
    }
  }

  std::vector<Coordinate> coordinates_;
  MetricCombination combination_ = MetricCombination::euclidean;
  std::vector<int> angle_indices_;      // coordinates of kind angle
  std::vector<int> quaternion_starts_;  // first coordinate of each quaternion block
};

}  // namespace kinoplan
