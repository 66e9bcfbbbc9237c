// `kinoplan-bench integrate`: propagation throughput of kinoplan's RK4 against OMPL's
// control::ODEBasicSolver (boost::odeint runge_kutta4) on the same system, the same step and the
// same number of steps, measured in the same run.

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/control/ODESolver.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <cmath>
#include <iostream>

#include <kinoplan/kinoplan.hpp>

#include "report.hpp"

namespace kinoplan::bench {
namespace {

namespace ob = ompl::base;
namespace oc = ompl::control;

constexpr double step = 0.01;      // internal integration step, both libraries
constexpr double duration = 1.0;   // one propagation call = 100 RK4 steps

// Bounds are irrelevant to propagation, but OMPL's spaces need some before setup().
ob::RealVectorBounds wide_bounds(unsigned dim) {
  ob::RealVectorBounds bounds(dim);
  bounds.setLow(-1e9);
  bounds.setHigh(1e9);
  return bounds;
}

struct Measurement {
  std::vector<double> seconds;
  long steps = 0;  // RK4 steps per repeat
  Eigen::VectorXd final_state;
};

/// Ours: x <- advance(RK4, x, u, duration) repeated `calls` times.
template <class S>
Measurement measure_ours(const S& sys, const typename S::State& x0, const typename S::Action& u, int calls,
                         int repeats) {
  Measurement m;
  RK4 rk4;
  typename S::State x = x0;
  for (int r = 0; r < repeats; ++r) {
    x = x0;
    m.seconds.push_back(time_once([&] {
      for (int c = 0; c < calls; ++c) x = advance(rk4, sys, x, u, duration, step);
    }));
  }
  m.steps = static_cast<long>(calls) * substeps_for(duration, step);
  m.final_state = x;
  return m;
}

/// OMPL: StatePropagator::propagate with an ODEBasicSolver (RK4), the same number of calls.
Measurement measure_ompl(const ob::StateSpacePtr& space, int control_dim, const oc::ODESolver::ODE& ode,
                         const std::vector<double>& x0, const std::vector<double>& u, int calls, int repeats,
                         const long* ode_evaluations) {
  space->setup();  // computes the real-coordinate layout used by copyToReals / copyFromReals
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, control_dim);
  auto si = std::make_shared<oc::SpaceInformation>(space, controls);
  auto solver = std::make_shared<oc::ODEBasicSolver<>>(si, ode, step);
  const oc::StatePropagatorPtr propagator = oc::ODESolver::getStatePropagator(solver);
  ob::State* state = space->allocState();
  ob::State* next = space->allocState();
  oc::Control* control = controls->allocControl();
  auto* values = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  for (int i = 0; i < control_dim; ++i) values[i] = u[static_cast<std::size_t>(i)];
  Measurement m;
  long evaluations_before = 0;
  for (int r = 0; r < repeats; ++r) {
    space->copyFromReals(state, x0);
    evaluations_before = *ode_evaluations;
    m.seconds.push_back(time_once([&] {
      for (int c = 0; c < calls; ++c) {
        propagator->propagate(state, control, duration, next);
        space->copyState(state, next);
      }
    }));
  }
  m.steps = (*ode_evaluations - evaluations_before) / 4;  // RK4: four evaluations per step
  std::vector<double> reals;
  space->copyToReals(reals, state);
  m.final_state = Eigen::Map<Eigen::VectorXd>(reals.data(), static_cast<Eigen::Index>(reals.size()));
  space->freeState(state);
  space->freeState(next);
  controls->freeControl(control);
  return m;
}

Comparison compare(const std::string& problem, const Measurement& ours, const Measurement& theirs,
                   const Topology& topology, int repeats) {
  Comparison row;
  row.suite = "integrate";
  row.problem = problem;
  row.metric = "RK4 steps/s";
  row.baseline = "OMPL control::ODEBasicSolver (RK4)";
  row.ours = static_cast<double>(ours.steps) / median(ours.seconds);
  row.theirs = static_cast<double>(theirs.steps) / median(theirs.seconds);
  row.repeats = repeats;
  row.agreement = topology.distance(ours.final_state, theirs.final_state);
  if (ours.steps != theirs.steps)
    std::cerr << "warning: " << problem << ": step counts differ (" << ours.steps << " vs " << theirs.steps
              << ")\n";
  return row;
}

}  // namespace

std::vector<Comparison> run_integrate_suite(const Options& options) {
  const int calls = std::max(1, static_cast<int>(std::lround(2000 * options.scale)));
  std::vector<Comparison> rows;
  auto progress = [&](const std::string& what) {
    if (options.progress) std::cerr << "[integrate] " << what << " (" << options.repeats << " repeats)\n";
  };

  {  // Unicycle (13.18) on OMPL's SE(2).
    progress("unicycle");
    systems::Unicycle unicycle({2.0, 2.0});
    const Eigen::Vector3d x0(0.0, 0.0, 0.3);
    const Eigen::Vector2d u(1.0, 0.7);
    const Measurement ours = measure_ours(unicycle, x0, u, calls, options.repeats);
    long evaluations = 0;
    auto space = std::make_shared<ob::SE2StateSpace>();
    space->setBounds(wide_bounds(2));
    oc::ODESolver::ODE ode = [&evaluations](const oc::ODESolver::StateType& q, const oc::Control* c,
                                            oc::ODESolver::StateType& qdot) {
      ++evaluations;
      const double* v = c->as<oc::RealVectorControlSpace::ControlType>()->values;
      qdot.resize(q.size(), 0.0);
      qdot[0] = v[0] * std::cos(q[2]);
      qdot[1] = v[0] * std::sin(q[2]);
      qdot[2] = v[1];
    };
    const Measurement theirs =
        measure_ompl(space, 2, ode, {x0(0), x0(1), x0(2)}, {u(0), u(1)}, calls, options.repeats, &evaluations);
    rows.push_back(compare("unicycle (13.18)", ours, theirs, unicycle.topology(), options.repeats));
  }
  {  // Pendulum (13.65) with drag and thrust on R^2.
    progress("pendulum");
    systems::Pendulum pendulum({1.0, 1.0, 9.81, 0.1});
    const Eigen::Vector2d x0(1.0, 0.0);
    const Eigen::Matrix<double, 1, 1> u(0.5);
    const Measurement ours = measure_ours(pendulum, x0, u, calls, options.repeats);
    long evaluations = 0;
    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    space->setBounds(wide_bounds(2));
    const auto p = pendulum.parameters();
    oc::ODESolver::ODE ode = [&evaluations, p](const oc::ODESolver::StateType& q, const oc::Control* c,
                                               oc::ODESolver::StateType& qdot) {
      ++evaluations;
      const double* v = c->as<oc::RealVectorControlSpace::ControlType>()->values;
      qdot.resize(q.size(), 0.0);
      qdot[0] = q[1];
      qdot[1] = -(p.gravity / p.length) * std::sin(q[0]) - (p.drag / p.mass) * q[1] + v[0] / (p.mass * p.length);
    };
    const Measurement theirs =
        measure_ompl(space, 1, ode, {x0(0), x0(1)}, {u(0)}, calls, options.repeats, &evaluations);
    rows.push_back(compare("pendulum (13.65)", ours, theirs, pendulum.topology(), options.repeats));
  }
  return rows;
}

}  // namespace kinoplan::bench
