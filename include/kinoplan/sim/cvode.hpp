#pragma once
/// \file cvode.hpp
/// SUNDIALS CVODE (v6) as a kinoplan integrator for any System: variable-order, variable-step
/// BDF (stiff problems) or Adams-Moulton (non-stiff, high accuracy), with a dense Newton solver and
/// CVODE's difference-quotient Jacobian. SUNDIALS headers stay in src/cvode.cpp; this header only
/// sees the narrow `CvodeSolver` interface.

#include <Eigen/Core>
#include <memory>

#include "kinoplan/sim/integrators.hpp"

namespace kinoplan {

enum class CvodeMethod { bdf, adams };

/// Type-erased CVODE session for an n-dimensional ODE x' = rhs(x); compiled in src/cvode.cpp.
class CvodeSolver {
public:
  using Rhs = void (*)(const double* x, double* xdot, void* user);
  CvodeSolver(int dim, CvodeMethod method, double rtol, double atol);
  ~CvodeSolver();
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;

  /// Starts a new integration at t = 0 from x0 (multistep history is discarded: the action, and
  /// with it the right-hand side, may have changed). Integration never passes `stop_time`.
  void start(const double* x0, double stop_time, Rhs rhs, void* user);
  /// Integrates to time t (within the stop time) and writes the state to x.
  void advance_to(double t, double* x);
  int dim() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// CVODE integrator. Holds a solver session per state dimension, created on first use; an
/// instance must not be shared between threads.
class Cvode {
public:
  static constexpr const char* name = "cvode";

  explicit Cvode(CvodeMethod method = CvodeMethod::bdf, double rtol = 1e-8, double atol = 1e-10)
      : method_(method), rtol_(rtol), atol_(atol) {
    check::positive(rtol, "Cvode", "rtol");
    check::positive(atol, "Cvode", "atol");
  }

  template <System S, class Output>
  typename S::State integrate(const S& sys, typename S::State x, const typename S::Action& u,
                              double duration, int substeps, Output&& output) {
    using State = typename S::State;
    const int n = static_cast<int>(x.size());
    if (!solver_ || solver_->dim() != n) solver_ = std::make_unique<CvodeSolver>(n, method_, rtol_, atol_);
    struct Context {
      const S* sys;
      const typename S::Action* u;
      Eigen::Index n;
    } context{&sys, &u, x.size()};
    auto rhs = [](const double* xp, double* xdotp, void* user) {
      const auto* c = static_cast<const Context*>(user);
      Eigen::Map<const State> state(xp, c->n);
      Eigen::Map<State>(xdotp, c->n) = c->sys->f(State(state), *c->u);
    };
    solver_->start(x.data(), duration, rhs, &context);
    const Topology& topology = sys.topology();
    for (int k = 1; k <= substeps; ++k) {
      const double t = k == substeps ? duration : duration * k / substeps;
      solver_->advance_to(t, x.data());
      State shown = x;  // the solver keeps integrating the unwrapped state
      topology.normalize(shown);
      output(k, shown);
    }
    topology.normalize(x);
    return x;
  }

  CvodeMethod method() const { return method_; }

private:
  CvodeMethod method_;
  double rtol_, atol_;
  std::unique_ptr<CvodeSolver> solver_;
};

}  // namespace kinoplan
