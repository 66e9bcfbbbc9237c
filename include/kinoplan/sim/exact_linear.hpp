#pragma once
/// \file exact_linear.hpp
/// Exact integration of a linear system x' = A x + B u (13.37) under a constant action
/// (Section 14.3.2, "Closed-form solutions"):
///
///     x(h) = Phi(h) x(0) + Gamma(h) u,  Phi = e^{A h},  Gamma = int_0^h e^{A s} ds B,
///
/// both read off one matrix exponential of the augmented matrix (Van Loan 1978):
///
///     exp([[A, B], [0, 0]] h) = [[Phi, Gamma], [0, I]].
///
/// The exponential comes from Eigen's scaling-and-squaring Pade approximant and is cached for the
/// last step length, so that repeated steps of one length cost one matrix-vector product.
/// The cache makes an instance unsafe to share between threads; give each thread its own.

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include "kinoplan/sim/integrators.hpp"

namespace kinoplan {

struct ExactLinear {
  static constexpr const char* name = "exact";

  template <LinearSystem S, class Output>
  typename S::State integrate(const S& sys, typename S::State x, const typename S::Action& u,
                              double duration, int substeps, Output&& output) {
    using State = typename S::State;
    constexpr int N = State::RowsAtCompileTime;
    constexpr int M = S::Action::RowsAtCompileTime;
    const double h = duration / substeps;
    update_cache(sys, h);
    // Fixed-size copies: the per-step products then never allocate.
    const Eigen::Matrix<double, N, N> phi = phi_;
    const State gamma_u = gamma_ * Eigen::Matrix<double, M, 1>(u);
    const Topology& topology = sys.topology();
    for (int k = 1; k <= substeps; ++k) {
      x = (phi * x + gamma_u).eval();
      topology.normalize(x);
      output(k, x);
    }
    return x;
  }

  /// Phi(h) and Gamma(h) for system `sys` (exposed for tests and for linear-system planners).
  template <LinearSystem S>
  void transition_matrices(const S& sys, double h, Eigen::MatrixXd& phi, Eigen::MatrixXd& gamma) {
    update_cache(sys, h);
    phi = phi_;
    gamma = gamma_;
  }

private:
  template <class S>
  void update_cache(const S& sys, double h) {
    const auto& a = sys.A();
    const auto& b = sys.B();
    // The cache holds for this h and these matrices (a system may be changed between calls); the
    // comparison allocates nothing.
    if (h == cached_h_ && cached_a_.rows() == a.rows() && cached_a_.cols() == a.cols() &&
        cached_b_.rows() == b.rows() && cached_b_.cols() == b.cols() && cached_a_ == a &&
        cached_b_ == b)
      return;
    const Eigen::Index n = a.rows(), m = b.cols();
    Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
    augmented.topLeftCorner(n, n) = a * h;
    augmented.topRightCorner(n, m) = b * h;
    const Eigen::MatrixXd exponential = augmented.exp();
    phi_ = exponential.topLeftCorner(n, n);
    gamma_ = exponential.topRightCorner(n, m);
    cached_h_ = h;
    cached_a_ = a;
    cached_b_ = b;
  }

  double cached_h_ = -1.0;
  Eigen::MatrixXd cached_a_, cached_b_, phi_, gamma_;
};

}  // namespace kinoplan
