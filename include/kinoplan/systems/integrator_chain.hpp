#pragma once
/// \file integrator_chain.hpp
/// Chains of integrators (Example 13.4): q^(k) = u with q, u in R^d. The phase space is
/// x = (q, q', ..., q^(k-1)) of dimension n = k d (13.36), laid out derivative by derivative:
/// x[j d + i] is the j-th derivative of coordinate i. The transition equation x'_i = x_{i+d} for
/// the first (k-1) d entries and x'_{(k-1)d + i} = u_i is linear, x' = A x + B u (13.37).

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"

namespace kinoplan::systems {

namespace detail {
constexpr int chain_size(int order, int dim) {
  return (order == Eigen::Dynamic || dim == Eigen::Dynamic) ? Eigen::Dynamic : order * dim;
}
}  // namespace detail

/// Chain of integrators of order Order in Dim dimensions. Either may be Eigen::Dynamic, in which
/// case the run-time values given to the constructor are used (and states are heap vectors).
template <int Order = Eigen::Dynamic, int Dim = Eigen::Dynamic>
class IntegratorChain {
public:
  static constexpr int N = detail::chain_size(Order, Dim);
  using State = Eigen::Matrix<double, N, 1>;
  using Action = Eigen::Matrix<double, Dim, 1>;
  using Configuration = Eigen::Matrix<double, Dim, 1>;
  using MatrixA = Eigen::Matrix<double, N, N>;
  using MatrixB = Eigen::Matrix<double, N, Dim>;

  /// Order k >= 1, dimension d >= 1, actions bounded by |u_i| <= u_max (may be infinite).
  explicit IntegratorChain(int order = Order, int dim = Dim, double u_max = 1.0)
      : order_(order), dim_(dim) {
    if (order < 1) check::fail("Integrators", "order must be at least 1, got " + std::to_string(order));
    if (dim < 1) check::fail("Integrators", "dim must be at least 1, got " + std::to_string(dim));
    if (Order != Eigen::Dynamic && order != Order)
      check::fail("Integrators", "order " + std::to_string(order) + " differs from the compile-time order " +
                                     std::to_string(Order));
    if (Dim != Eigen::Dynamic && dim != Dim)
      check::fail("Integrators", "dim " + std::to_string(dim) + " differs from the compile-time dim " +
                                     std::to_string(Dim));
    if (std::isnan(u_max) || !(u_max > 0.0))
      check::fail("Integrators", "u_max must be positive, got " + check::format_number(u_max));
    const int n = order * dim;
    topology_ = Topology(n);
    Action bound = zero_vector<Action>(dim);
    bound.setConstant(u_max);
    actions_ = ActionSet<Dim>(-bound, bound);
    a_ = MatrixA::Zero(n, n);
    b_ = MatrixB::Zero(n, dim);
    for (int row = 0; row + dim < n; ++row) a_(row, row + dim) = 1.0;
    for (int i = 0; i < dim; ++i) b_((order - 1) * dim + i, i) = 1.0;
  }

  int order() const { return order_; }
  int dim() const { return dim_; }
  int state_dim() const { return order_ * dim_; }
  int action_dim() const { return dim_; }
  const Topology& topology() const { return topology_; }
  const ActionSet<Dim>& action_set() const { return actions_; }
  const MatrixA& A() const { return a_; }
  const MatrixB& B() const { return b_; }

  /// x' = f(x, u): shift every derivative up by one, the last one is u.
  State f(const State& x, const Action& u) const {
    if constexpr (N != Eigen::Dynamic) {
      // Fixed sizes: compile-time blocks (the planners' integration loops call this most).
      State xdot;
      xdot.template head<N - Dim>() = x.template tail<N - Dim>();
      xdot.template tail<Dim>() = u;
      return xdot;
    } else {
      const int n = state_dim();
      State xdot = zero_vector<State>(x.size());
      xdot.head(n - dim_) = x.tail(n - dim_);
      xdot.tail(dim_) = u;
      return xdot;
    }
  }

  /// kappa(x) = q, the first d entries.
  Configuration configuration(const State& x) const { return x.head(dim_); }

  std::vector<std::string> state_names() const {
    std::vector<std::string> names;
    static const char* suffix[] = {"", "_dot", "_ddot"};
    for (int j = 0; j < order_; ++j)
      for (int i = 0; i < dim_; ++i) {
        std::string base = dim_ == 1 ? "q" : "q" + std::to_string(i + 1);
        names.push_back(base + (j < 3 ? suffix[j] : "_d" + std::to_string(j)));
      }
    return names;
  }
  std::vector<std::string> action_names() const {
    std::vector<std::string> names;
    for (int i = 0; i < dim_; ++i) names.push_back(dim_ == 1 ? "u" : "u" + std::to_string(i + 1));
    return names;
  }

private:
  int order_, dim_;
  Topology topology_;
  ActionSet<Dim> actions_;
  MatrixA a_;
  MatrixB b_;
};

}  // namespace kinoplan::systems
