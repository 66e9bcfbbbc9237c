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
  const double scale = std::cbrt(std::numeric_limits<double>::epsilon());
  Linearization<S> out{StateJacobianOf<S>(sys.state_dim(), sys.state_dim()),
                       ActionJacobianOf<S>(sys.state_dim(), sys.action_dim())};
  // Fills df/dz column by column, for z = x or z = u; `evaluate(z)` is f with that argument z.
  auto differentiate = [scale](auto z, auto& jacobian, auto&& evaluate) {
    auto plus = z, minus = z;
    for (Eigen::Index j = 0; j < z.size(); ++j) {
      const double h = scale * std::max(1.0, std::fabs(z(j)));
      plus(j) = z(j) + h;
      minus(j) = z(j) - h;
      jacobian.col(j) = (evaluate(plus) - evaluate(minus)) / (plus(j) - minus(j));
      plus(j) = minus(j) = z(j);
    }
  };
  differentiate(x, out.A, [&](const typename S::State& z) { return sys.f(z, u); });
  differentiate(u, out.B, [&](const typename S::Action& z) { return sys.f(x, z); });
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
