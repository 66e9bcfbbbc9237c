#pragma once
/// \file jacobian.hpp
/// Linearisation of x' = f(x, u): the Jacobians A = df/dx and B = df/du at (x, u), used by LQR
/// (Section 15.2.2) and trajectory optimisation. Systems that know them in closed form provide
///
///     StateJacobian  jacobian_x(x, u) const;   // n x n
///     ActionJacobian jacobian_u(x, u) const;   // n x m
///
/// (the `AnalyticJacobians` concept); for every other system `jacobians(sys, x, u)` falls back to
/// central finite differences.

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"

namespace kinoplan {

template <System S>
using StateJacobianOf = Eigen::Matrix<double, S::State::RowsAtCompileTime, S::State::RowsAtCompileTime,
                                      Eigen::ColMajor, S::State::MaxRowsAtCompileTime,
                                      S::State::MaxRowsAtCompileTime>;
template <System S>
using ActionJacobianOf = Eigen::Matrix<double, S::State::RowsAtCompileTime, S::Action::RowsAtCompileTime,
                                       Eigen::ColMajor, S::State::MaxRowsAtCompileTime,
                                       S::Action::MaxRowsAtCompileTime>;

/// A system with closed-form Jacobians of f.
template <class S>
concept AnalyticJacobians = System<S> && requires(const S& sys, const typename S::State& x,
                                                  const typename S::Action& u) {
  { sys.jacobian_x(x, u) } -> std::convertible_to<StateJacobianOf<S>>;
  { sys.jacobian_u(x, u) } -> std::convertible_to<ActionJacobianOf<S>>;
};

template <System S>
struct Linearization {
  StateJacobianOf<S> A;   ///< df/dx
  ActionJacobianOf<S> B;  ///< df/du
};

/// df/dx and df/du by central differences, step h_i = eps^(1/3) max(1, |z_i|) (error O(h^2)).
template <System S>
Linearization<S> finite_difference_jacobians(const S& sys, const typename S::State& x,
                                             const typename S::Action& u) {
  const int n = sys.state_dim(), m = sys.action_dim();
  const double scale = std::cbrt(std::numeric_limits<double>::epsilon());
  Linearization<S> out{StateJacobianOf<S>(n, n), ActionJacobianOf<S>(n, m)};
  typename S::State xp = x, xm = x;
  for (int j = 0; j < n; ++j) {
    const double h = scale * std::max(1.0, std::fabs(x(j)));
    xp(j) = x(j) + h;
    xm(j) = x(j) - h;
    out.A.col(j) = (sys.f(xp, u) - sys.f(xm, u)) / (xp(j) - xm(j));
    xp(j) = xm(j) = x(j);
  }
  typename S::Action up = u, um = u;
  for (int j = 0; j < m; ++j) {
    const double h = scale * std::max(1.0, std::fabs(u(j)));
    up(j) = u(j) + h;
    um(j) = u(j) - h;
    out.B.col(j) = (sys.f(x, up) - sys.f(x, um)) / (up(j) - um(j));
    up(j) = um(j) = u(j);
  }
  return out;
}

/// df/dx and df/du at (x, u): closed form when the system has it, finite differences otherwise.
template <System S>
Linearization<S> jacobians(const S& sys, const typename S::State& x, const typename S::Action& u) {
  if constexpr (AnalyticJacobians<S>) {
    return {sys.jacobian_x(x, u), sys.jacobian_u(x, u)};
  } else {
    return finite_difference_jacobians(sys, x, u);
  }
}

}  // namespace kinoplan
