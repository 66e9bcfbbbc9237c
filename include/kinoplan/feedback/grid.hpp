#pragma once
/// \file grid.hpp
/// The sample set P of Section 14.5.2 as a regular grid over a box of X, and the two ways of
/// interpolating a function known at the grid points (Section 8.5.2, Figure 8.20):
///
/// - multilinear interpolation over the 2^n corners of the cell that holds x, O(2^n n);
/// - barycentric interpolation over the Freudenthal-Kuhn subdivision of that cell into n!
///   simplexes, O(n lg n): with the fractional coordinates f of x in its cell sorted so that
///   f_{s(1)} >= ... >= f_{s(n)}, x lies in the simplex with vertices
///   v_0 = base corner, v_j = v_{j-1} + e_{s(j)}, and its barycentric weights are
///   w_0 = 1 - f_{s(1)}, w_j = f_{s(j)} - f_{s(j+1)}, w_n = f_{s(n)} (they sum to 1 and
///   reproduce x; Figure 8.20's subdivision of the cube, L2432).
///
/// Axes are either bounded, with `shape_i` points from lower_i to upper_i inclusive, or periodic
/// (angles): `shape_i` points lower_i + k (upper_i - lower_i) / shape_i, k = 0 .. shape_i - 1, and
/// the cell after the last point wraps to the first. Points are numbered in row-major order (the
/// last axis varies fastest), the layout of a C-ordered NumPy array of `shape`.
///
/// An interpolated value is +infinity when a corner of positive weight holds +infinity (the
/// book's G* = infinity outside the reach of X_G); corners of weight 0 are skipped, so a point
/// exactly on a face does not see the cell's far side.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "kinoplan/core/attributes.hpp"
#include "kinoplan/core/errors.hpp"

namespace kinoplan::feedback {

/// The interpolation of G* between the samples (Section 14.5.2).
enum class Interpolation {
  multilinear,  ///< over the 2^n corners of the cell
  simplex,      ///< barycentric, over the Freudenthal-Kuhn simplex that holds x (Figure 8.20)
};

/// Parses "multilinear" or "simplex".
inline Interpolation interpolation_kind(std::string_view name, std::string_view where) {
  if (name == "multilinear") return Interpolation::multilinear;
  if (name == "simplex") return Interpolation::simplex;
  check::fail(where, "interpolation must be 'multilinear' or 'simplex', got '" + std::string(name) + "'");
}

/// Where a state falls in a grid: the cell's base (lowest) corner, the fractional position in the
/// cell per axis, and which axes wrap from their last point to the first (periodic axes only).
/// Fractions are `Scalar` (float in the value iteration's tables: they only weight values).
template <int N, class Scalar = double>
struct GridCell {
  std::uint32_t base = 0;
  std::uint8_t wrap = 0;  ///< bit i: the +1 neighbour along axis i is point 0 of that axis
  std::array<Scalar, N> fraction{};
};

/// A regular grid over a box of R^N with optional periodic axes (see the file comment).
template <int N>
class Grid {
  static_assert(N >= 1 && N <= 8, "Grid: between 1 and 8 axes (the wrap mask is 8 bits)");

public:
  using Point = Eigen::Matrix<double, N, 1>;
  using Index = std::array<int, N>;

  /// Throws kinoplan::invalid_argument ("Grid: ...") unless every bound is finite, lower < upper,
  /// and every axis has at least 2 points; the grid must have fewer than 2^32 - 2 points.
  Grid(const Point& lower, const Point& upper, const Index& shape, const std::array<bool, N>& periodic = {})
      : lower_(lower), upper_(upper), shape_(shape), periodic_(periodic) {
    constexpr std::string_view where = "Grid";
    check::finite(lower, where, "lower");
    check::finite(upper, where, "upper");
    double total = 1.0;
    for (int i = 0; i < N; ++i) {
      const std::string axis = std::to_string(i);
      if (!(lower(i) < upper(i)))
        check::fail(where, "lower must be below upper on every axis, axis " + axis + " has [" +
                               check::format_number(lower(i)) + ", " + check::format_number(upper(i)) + "]");
      if (shape[static_cast<std::size_t>(i)] < 2)
        check::fail(where, "shape needs at least 2 points on every axis, axis " + axis + " has " +
                               std::to_string(shape[static_cast<std::size_t>(i)]));
      total *= shape[static_cast<std::size_t>(i)];
    }
    if (!(total < static_cast<double>(std::numeric_limits<std::uint32_t>::max() - 2)))
      check::fail(where, "the grid has " + check::format_number(total) + " points, more than 2^32 - 3");
    size_ = 1;
    for (int i = N - 1; i >= 0; --i) {
      const auto a = static_cast<std::size_t>(i);
      stride_[a] = size_;
      size_ *= static_cast<std::size_t>(shape_[a]);
      spacing_[a] = (upper(i) - lower(i)) / (periodic_[a] ? shape_[a] : shape_[a] - 1);
      inverse_spacing_[a] = 1.0 / spacing_[a];
    }
  }

  static constexpr int dim() { return N; }
  std::size_t size() const { return size_; }
  const Point& lower() const { return lower_; }
  const Point& upper() const { return upper_; }
  int shape(int i) const { return shape_[static_cast<std::size_t>(i)]; }
  const Index& shape() const { return shape_; }
  bool periodic(int i) const { return periodic_[static_cast<std::size_t>(i)]; }
  const std::array<bool, N>& periodic() const { return periodic_; }
  /// Distance between neighbouring points along axis i.
  double spacing(int i) const { return spacing_[static_cast<std::size_t>(i)]; }
  /// Flat-index step of axis i (row-major).
  std::size_t stride(int i) const { return stride_[static_cast<std::size_t>(i)]; }

  std::size_t flat(const Index& index) const {
    std::size_t k = 0;
    for (int i = 0; i < N; ++i) k += static_cast<std::size_t>(index[static_cast<std::size_t>(i)]) * stride(i);
    return k;
  }
  Index index(std::size_t flat) const {
    Index out{};
    for (int i = 0; i < N; ++i) {
      out[static_cast<std::size_t>(i)] = static_cast<int>(flat / stride(i));
      flat %= stride(i);
    }
    return out;
  }
  /// The coordinates of grid point `flat`.
  Point point(std::size_t flat) const {
    Point x;
    for (int i = 0; i < N; ++i) {
      x(i) = lower_(i) + spacing(i) * static_cast<double>(flat / stride(i));
      flat %= stride(i);
    }
    return x;
  }

  /// The cell holding x. False when x is outside a bounded axis (by more than a rounding margin
  /// of 1e-9 spacings) or NaN; a periodic axis takes any finite x, reduced by its period. A
  /// coordinate within 1e-9 spacings of a grid line is moved onto it.
  template <class Scalar, class Vector>
  bool locate(const Vector& x, GridCell<N, Scalar>& cell) const {
    cell.base = 0;
    cell.wrap = 0;
    for (int i = 0; i < N; ++i) {
      const auto a = static_cast<std::size_t>(i);
      double t = (x(i) - lower_(i)) * inverse_spacing_[a];
      if (!std::isfinite(t)) return false;
      // A state within rounding of a grid line is on it: a fraction of 1e-15 would give the far
      // corner a weight, and an infinite value there would make the whole stencil infinite.
      if (const double line = std::round(t); std::abs(t - line) < 1e-9) t = line;
      int k;
      if (periodic_[a]) {
        t -= shape_[a] * std::floor(t / shape_[a]);
        k = static_cast<int>(t);
        if (k >= shape_[a]) {  // t rounded up to the period
          k = 0;
          t = 0.0;
        }
        if (k == shape_[a] - 1) cell.wrap |= static_cast<std::uint8_t>(1u << i);
      } else {
        const double last = shape_[a] - 1;
        if (t < -1e-9 || t > last + 1e-9) return false;
        t = std::clamp(t, 0.0, last);
        k = std::min(static_cast<int>(t), shape_[a] - 2);
      }
      cell.fraction[a] = static_cast<Scalar>(t - k);
      cell.base += static_cast<std::uint32_t>(static_cast<std::size_t>(k) * stride_[a]);
    }
    return true;
  }

  /// The flat index of the +1 neighbour along `axis` of a cell corner whose axis coordinate is
  /// the cell's base coordinate.
  std::size_t step(std::size_t corner, int axis, std::uint8_t wrap) const {
    const auto a = static_cast<std::size_t>(axis);
    if (wrap & (1u << axis)) return corner - stride_[a] * static_cast<std::size_t>(shape_[a] - 1);
    return corner + stride_[a];
  }

  /// Calls visit(corner, weight) for every corner of positive weight of `cell` under `kind`.
  template <class Scalar, class Visit>
  void for_each_corner(const GridCell<N, Scalar>& cell, Interpolation kind, Visit&& visit) const {
    if (kind == Interpolation::simplex) {
      for_each_corner<Interpolation::simplex>(cell, visit);
    } else {
      for_each_corner<Interpolation::multilinear>(cell, visit);
    }
  }

  /// The same with the scheme fixed at compile time (the value iteration's inner loop).
  template <Interpolation Kind, class Scalar, class Visit>
  KINOPLAN_ALWAYS_INLINE void for_each_corner(const GridCell<N, Scalar>& cell, Visit&& visit) const {
    if constexpr (Kind == Interpolation::simplex) {
      // Figure 8.20: sort the axes by decreasing fraction, walk from the base corner along them.
      std::array<int, N> order;
      for (int i = 0; i < N; ++i) order[static_cast<std::size_t>(i)] = i;
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        return cell.fraction[static_cast<std::size_t>(a)] > cell.fraction[static_cast<std::size_t>(b)];
      });
      std::size_t corner = cell.base;
      double previous = 1.0;
      for (int j = 0; j < N; ++j) {
        const int axis = order[static_cast<std::size_t>(j)];
        const double f = cell.fraction[static_cast<std::size_t>(axis)];
        if (previous - f > 0.0) visit(corner, previous - f);
        corner = step(corner, axis, cell.wrap);
        previous = f;
      }
      if (previous > 0.0) visit(corner, previous);
    } else {
      // Multilinear: corner bits b select 1 - f_i (bit clear) or f_i (bit set) per axis.
      for (unsigned bits = 0; bits < (1u << N); ++bits) {
        double weight = 1.0;
        std::size_t corner = cell.base;
        for (int i = 0; i < N && weight > 0.0; ++i) {
          const double f = cell.fraction[static_cast<std::size_t>(i)];
          if (bits & (1u << i)) {
            weight *= f;
            corner = step(corner, i, cell.wrap);
          } else {
            weight *= 1.0 - f;
          }
        }
        if (weight > 0.0) visit(corner, weight);
      }
    }
  }

  /// The interpolated value of finite `values` under a scheme fixed at compile time: every
  /// corner weighted, zero weights too (no branches; the value iteration's inner loop, whose
  /// values are finite).
  template <Interpolation Kind, class Scalar>
  KINOPLAN_ALWAYS_INLINE double interpolate_finite(const double* values, const GridCell<N, Scalar>& cell) const {
    std::array<std::size_t, N> offset;  // the +1 step along each axis (wrapping on a periodic axis)
    for (int i = 0; i < N; ++i)
      offset[static_cast<std::size_t>(i)] = (cell.wrap & (1u << i))
                                                ? std::size_t(0) - stride_[static_cast<std::size_t>(i)] *
                                                                       static_cast<std::size_t>(shape_[static_cast<std::size_t>(i)] - 1)
                                                : stride_[static_cast<std::size_t>(i)];
    if constexpr (Kind == Interpolation::simplex) {
      std::array<int, N> order;
      for (int i = 0; i < N; ++i) order[static_cast<std::size_t>(i)] = i;
      for (int i = 1; i < N; ++i)  // insertion sort by decreasing fraction (n is small)
        for (int j = i; j > 0 && cell.fraction[static_cast<std::size_t>(order[static_cast<std::size_t>(j)])] >
                                     cell.fraction[static_cast<std::size_t>(order[static_cast<std::size_t>(j - 1)])];
             --j)
          std::swap(order[static_cast<std::size_t>(j)], order[static_cast<std::size_t>(j - 1)]);
      std::size_t corner = cell.base;
      double previous = 1.0, sum = 0.0;
      for (int j = 0; j < N; ++j) {
        const auto axis = static_cast<std::size_t>(order[static_cast<std::size_t>(j)]);
        const double f = cell.fraction[axis];
        sum += (previous - f) * values[corner];
        corner += offset[axis];
        previous = f;
      }
      return sum + previous * values[corner];
    } else {
      double sum = 0.0;
      for (unsigned bits = 0; bits < (1u << N); ++bits) {
        double weight = 1.0;
        std::size_t corner = cell.base;
        for (int i = 0; i < N; ++i) {
          const double f = cell.fraction[static_cast<std::size_t>(i)];
          const bool up = (bits >> i) & 1u;
          weight *= up ? f : 1.0 - f;
          corner += up ? offset[static_cast<std::size_t>(i)] : 0;
        }
        sum += weight * values[corner];
      }
      return sum;
    }
  }

  /// The interpolated value of `values` (one per grid point, flat order) in `cell`: +infinity if
  /// a corner of positive weight holds +infinity.
  template <class Scalar>
  double interpolate(const double* values, const GridCell<N, Scalar>& cell, Interpolation kind) const {
    double sum = 0.0;
    for_each_corner(cell, kind, [&](std::size_t corner, double weight) { sum += weight * values[corner]; });
    return sum;
  }

  /// Interpolated value at x: +infinity outside the grid (see `locate`).
  template <class Vector>
  double interpolate_at(const double* values, const Vector& x, Interpolation kind) const {
    GridCell<N, double> cell;
    if (!locate(x, cell)) return std::numeric_limits<double>::infinity();
    return interpolate(values, cell, kind);
  }

private:
  Point lower_, upper_;
  Index shape_;
  std::array<bool, N> periodic_;
  std::array<std::size_t, N> stride_{};
  std::array<double, N> spacing_{}, inverse_spacing_{};
  std::size_t size_ = 0;
};

}  // namespace kinoplan::feedback
