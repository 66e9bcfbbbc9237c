// `kinoplan-bench integrate`: propagation throughput of kinoplan's RK4 against OMPL's
// control::ODEBasicSolver (boost::odeint runge_kutta4) on the same system, the same step and the
// same number of steps, measured in the same run.

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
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

/// The model as an OMPL user writes it: qdot from q and the control values, with std:: maths.
using OmplModel = void (*)(const oc::ODESolver::StateType& q, const double* u, oc::ODESolver::StateType& qdot,
                           const void* parameters);

/// Ours and OMPL's RK4 on the same system, initial state, action and steps.
template <class S>
Comparison compare_with_ompl(const std::string& problem, const S& sys, const typename S::State& x0,
                             const typename S::Action& u, const ob::StateSpacePtr& space, OmplModel model,
                             const void* model_parameters, int calls, int repeats) {
  const Measurement ours = measure_ours(sys, x0, u, calls, repeats);
  long evaluations = 0;
  oc::ODESolver::ODE ode = [&evaluations, model, model_parameters](
                               const oc::ODESolver::StateType& q, const oc::Control* c, oc::ODESolver::StateType& qdot) {
    ++evaluations;
    qdot.resize(q.size(), 0.0);
    model(q, c->as<oc::RealVectorControlSpace::ControlType>()->values, qdot, model_parameters);
  };
  const std::vector<double> x0_values(x0.data(), x0.data() + x0.size());
  const std::vector<double> u_values(u.data(), u.data() + u.size());
  const Measurement theirs = measure_ompl(space, static_cast<int>(u.size()), ode, x0_values, u_values, calls,
                                          repeats, &evaluations);
  return compare(problem, ours, theirs, sys.topology(), repeats);
}

/// A row for a model no baseline library offers: our RK4 throughput only.
template <class S>
Comparison catalog_row(const std::string& problem, const S& sys, const typename S::State& x0,
                       const typename S::Action& u, int calls, int repeats) {
  const Measurement ours = measure_ours(sys, x0, u, calls, repeats);
  Comparison row;
  row.suite = "integrate";
  row.problem = problem;
  row.metric = "RK4 steps/s";
  row.ours = static_cast<double>(ours.steps) / median(ours.seconds);
  row.repeats = repeats;
  return row;
}

/// SE(2) x (SO(2))^k, the space of a car with k trailers, with wide bounds.
ob::StateSpacePtr planar_heading_space(int trailers) {
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  se2->setBounds(wide_bounds(2));
  if (trailers == 0) return se2;
  auto space = std::make_shared<ob::CompoundStateSpace>();
  space->addSubspace(se2, 1.0);
  for (int i = 0; i < trailers; ++i) space->addSubspace(std::make_shared<ob::SO2StateSpace>(), 1.0);
  return space;
}

// The baseline models, written as an OMPL user would (OMPL's demos use std::cos, std::sin, std::tan).
void ompl_unicycle(const oc::ODESolver::StateType& q, const double* u, oc::ODESolver::StateType& qdot, const void*) {
  qdot[0] = u[0] * std::cos(q[2]);
  qdot[1] = u[0] * std::sin(q[2]);
  qdot[2] = u[1];
}

void ompl_pendulum(const oc::ODESolver::StateType& q, const double* u, oc::ODESolver::StateType& qdot,
                   const void* parameters) {
  const auto& p = *static_cast<const systems::PendulumParameters*>(parameters);
  qdot[0] = q[1];
  qdot[1] = -(p.gravity / p.length) * std::sin(q[0]) - (p.drag / p.mass) * q[1] + u[0] / (p.mass * p.length);
}

void ompl_simple_car(const oc::ODESolver::StateType& q, const double* u, oc::ODESolver::StateType& qdot,
                     const void* parameters) {
  const double wheelbase = *static_cast<const double*>(parameters);
  qdot[0] = u[0] * std::cos(q[2]);
  qdot[1] = u[0] * std::sin(q[2]);
  qdot[2] = u[0] * std::tan(u[1]) / wheelbase;
}

void ompl_trailer_car(const oc::ODESolver::StateType& q, const double* u, oc::ODESolver::StateType& qdot,
                      const void* parameters) {
  const auto& p = *static_cast<const systems::TrailerCarParameters*>(parameters);
  ompl_simple_car(q, u, qdot, &p.wheelbase);
  double speed = u[0];
  for (std::size_t i = 1; i <= p.hitch_lengths.size(); ++i) {
    qdot[2 + i] = speed / p.hitch_lengths[i - 1] * std::sin(q[1 + i] - q[2 + i]);
    speed *= std::cos(q[1 + i] - q[2 + i]);
  }
}

}  // namespace

std::vector<Comparison> run_integrate_suite(const Options& options) {
  const int calls = std::max(1, static_cast<int>(std::lround(2000 * options.scale)));
  const int repeats = options.repeats;
  std::vector<Comparison> rows;
  auto progress = [&](const std::string& what) {
    if (options.progress) std::cerr << "[integrate] " << what << " (" << repeats << " repeats)\n";
  };

  progress("unicycle");
  const systems::Unicycle unicycle({2.0, 2.0});
  rows.push_back(compare_with_ompl("unicycle (13.18)", unicycle, Eigen::Vector3d(0.0, 0.0, 0.3),
                                   Eigen::Vector2d(1.0, 0.7), planar_heading_space(0), ompl_unicycle, nullptr,
                                   calls, repeats));

  progress("pendulum");
  const systems::PendulumParameters pendulum_parameters{1.0, 1.0, 9.81, 0.1};
  const systems::Pendulum pendulum(pendulum_parameters);
  auto pendulum_space = std::make_shared<ob::RealVectorStateSpace>(2);
  pendulum_space->setBounds(wide_bounds(2));
  rows.push_back(compare_with_ompl("pendulum (13.65)", pendulum, Eigen::Vector2d(1.0, 0.0),
                                   Eigen::Matrix<double, 1, 1>(0.5), pendulum_space, ompl_pendulum,
                                   &pendulum_parameters, calls, repeats));

  progress("simple car");
  const systems::SimpleCar car({1.5, 0.6});
  const double wheelbase = car.parameters().wheelbase;
  rows.push_back(compare_with_ompl("simple car (13.15)", car, Eigen::Vector3d(0.0, 0.0, 0.3),
                                   Eigen::Vector2d(1.0, 0.4), planar_heading_space(0), ompl_simple_car, &wheelbase,
                                   calls, repeats));

  progress("car with 3 trailers");
  const systems::TrailerCarParameters trailer_parameters{1.5, 0.6, 1.0, {1.0, 0.8, 1.2}};
  const systems::BasicTrailerCar<3> trailers(trailer_parameters);
  systems::BasicTrailerCar<3>::State trailer_x0;
  trailer_x0 << 0.0, 0.0, 0.3, 0.2, 0.1, 0.0;
  rows.push_back(compare_with_ompl("car, 3 trailers (13.19)", trailers, trailer_x0, Eigen::Vector2d(1.0, 0.4),
                                   planar_heading_space(3), ompl_trailer_car, &trailer_parameters, calls, repeats));

  progress("catalog");
  const systems::SimpleCar tricycle({1.5, 1.2, systems::CarSpeeds::tricycle});
  rows.push_back(catalog_row("tricycle (13.15)", tricycle, Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector2d(1.0, 0.9),
                             calls, repeats));
  const systems::DifferentialDrive drive({0.1, 0.5, systems::DriveForm::wheels, 10.0});
  rows.push_back(catalog_row("differential drive (13.16)", drive, Eigen::Vector3d(0.0, 0.0, 0.3),
                             Eigen::Vector2d(4.0, 6.0), calls, repeats));
  return rows;
}

}  // namespace kinoplan::bench
