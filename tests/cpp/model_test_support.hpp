#pragma once
// Helpers shared by the model tests (test_models_phase.cpp, test_lagrangian.cpp, test_games.cpp).

#include <Eigen/Core>

#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace model_test {

// Integrators are passed by reference to advance and simulate.
inline kinoplan::RK4 rk4;
inline kinoplan::RK45 tight(1e-11, 1e-13);

// The action trajectory holding u for `duration`.
template <int M>
kinoplan::ActionTrajectory<M> constant(const Eigen::Matrix<double, M, 1>& u, double duration) {
  kinoplan::ActionTrajectory<M> a;
  a.append(u, duration);
  return a;
}

}  // namespace model_test
