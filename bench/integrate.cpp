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

/// Ours and OMPL's RK4 on the same system, initial state, action and steps. `model(q, u, qdot,
/// parameters)` is the model as an OMPL user writes it (qdot from q and the control values, std::
/// maths); it is inlined into OMPL's ODE callback, as a lambda written there would be.
template <class S, class OmplModel>
Comparison compare_with_ompl(const std::string& problem, const S& sys, const typename S::State& x0,
                             const typename S::Action& u, const ob::StateSpacePtr& space, OmplModel,
                             const void* model_parameters, int calls, int repeats) {
  const Measurement ours = measure_ours(sys, x0, u, calls, repeats);
  long evaluations = 0;
  oc::ODESolver::ODE ode = [&evaluations, model_parameters](
                               const oc::ODESolver::StateType& q, const oc::Control* c, oc::ODESolver::StateType& qdot) {
    ++evaluations;
    qdot.resize(q.size(), 0.0);
    OmplModel{}(q, c->as<oc::RealVectorControlSpace::ControlType>()->values, qdot, model_parameters);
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
using OdeState = oc::ODESolver::StateType;

struct OmplUnicycle {
  void operator()(const OdeState& q, const double* u, OdeState& qdot, const void*) const {
    qdot[0] = u[0] * std::cos(q[2]);
    qdot[1] = u[0] * std::sin(q[2]);
    qdot[2] = u[1];
  }
};

struct OmplPendulum {
  void operator()(const OdeState& q, const double* u, OdeState& qdot, const void* parameters) const {
    const auto& p = *static_cast<const systems::PendulumParameters*>(parameters);
    qdot[0] = q[1];
    qdot[1] = -(p.gravity / p.length) * std::sin(q[0]) - (p.drag / p.mass) * q[1] + u[0] / (p.mass * p.length);
  }
};

struct OmplSimpleCar {
  void operator()(const OdeState& q, const double* u, OdeState& qdot, const void* parameters) const {
    const double wheelbase = *static_cast<const double*>(parameters);
    qdot[0] = u[0] * std::cos(q[2]);
    qdot[1] = u[0] * std::sin(q[2]);
    qdot[2] = u[0] * std::tan(u[1]) / wheelbase;
  }
};

struct OmplTrailerCar {
  void operator()(const OdeState& q, const double* u, OdeState& qdot, const void* parameters) const {
    const auto& p = *static_cast<const systems::TrailerCarParameters*>(parameters);
    OmplSimpleCar{}(q, u, qdot, &p.wheelbase);
    double speed = u[0];
    for (std::size_t i = 1; i <= p.hitch_lengths.size(); ++i) {
      qdot[2 + i] = speed / p.hitch_lengths[i - 1] * std::sin(q[1 + i] - q[2 + i]);
      speed *= std::cos(q[1 + i] - q[2 + i]);
    }
  }
};

/// The 3-D rigid body with thrusters in kinoplan's coordinates (p, v, h = (a, b, c, d), omega),
/// written as an OMPL user would with Eigen: the same equations, (13.81), (13.98), (13.103).
struct OmplRigidBody {
  void operator()(const OdeState& q, const double* u, OdeState& qdot, const void* parameters) const {
    const auto& p = *static_cast<const systems::RigidBody3DParameters*>(parameters);
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < p.thrusters.size(); ++i) {
      const Eigen::Vector3d thrust = u[i] * p.thrusters[i].direction.normalized();
      force += thrust;
      torque += p.thrusters[i].position.cross(thrust);
    }
    const Eigen::Quaterniond h(q[6], q[7], q[8], q[9]);
    const Eigen::Vector3d omega(q[10], q[11], q[12]);
    const Eigen::Vector3d acceleration = h.normalized().toRotationMatrix() * force / p.mass;
    const Eigen::Vector3d omega_dot = p.inertia.inverse() * (torque - omega.cross(p.inertia * omega));
    const double a = q[6], b = q[7], c = q[8], d = q[9], w1 = q[10], w2 = q[11], w3 = q[12];
    for (std::size_t i = 0; i < 3; ++i) {
      qdot[i] = q[3 + i];
      qdot[3 + i] = acceleration(static_cast<Eigen::Index>(i));
      qdot[10 + i] = omega_dot(static_cast<Eigen::Index>(i));
    }
    qdot[6] = -0.5 * (w1 * b + w2 * c + w3 * d);
    qdot[7] = 0.5 * (a * w1 + w3 * c - w2 * d);
    qdot[8] = 0.5 * (a * w2 + w1 * d - w3 * b);
    qdot[9] = 0.5 * (a * w3 + w2 * b - w1 * c);
  }
};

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
                                   Eigen::Vector2d(1.0, 0.7), planar_heading_space(0), OmplUnicycle{}, nullptr,
                                   calls, repeats));

  progress("pendulum");
  const systems::PendulumParameters pendulum_parameters{1.0, 1.0, 9.81, 0.1};
  const systems::Pendulum pendulum(pendulum_parameters);
  auto pendulum_space = std::make_shared<ob::RealVectorStateSpace>(2);
  pendulum_space->setBounds(wide_bounds(2));
  rows.push_back(compare_with_ompl("pendulum (13.65)", pendulum, Eigen::Vector2d(1.0, 0.0),
                                   Eigen::Matrix<double, 1, 1>(0.5), pendulum_space, OmplPendulum{},
                                   &pendulum_parameters, calls, repeats));

  progress("simple car");
  const systems::SimpleCar car({1.5, 0.6});
  const double wheelbase = car.parameters().wheelbase;
  rows.push_back(compare_with_ompl("simple car (13.15)", car, Eigen::Vector3d(0.0, 0.0, 0.3),
                                   Eigen::Vector2d(1.0, 0.4), planar_heading_space(0), OmplSimpleCar{}, &wheelbase,
                                   calls, repeats));

  progress("car with 3 trailers");
  const systems::TrailerCarParameters trailer_parameters{1.5, 0.6, 1.0, {1.0, 0.8, 1.2}};
  const systems::BasicTrailerCar<3> trailers(trailer_parameters);
  systems::BasicTrailerCar<3>::State trailer_x0;
  trailer_x0 << 0.0, 0.0, 0.3, 0.2, 0.1, 0.0;
  rows.push_back(compare_with_ompl("car, 3 trailers (13.19)", trailers, trailer_x0, Eigen::Vector2d(1.0, 0.4),
                                   planar_heading_space(3), OmplTrailerCar{}, &trailer_parameters, calls, repeats));

  progress("rigid body");
  // A tumbling body (I = diag(1, 2, 3), Euler's equations) pushed by its main engine through the
  // centre of mass: the workload stays bounded over long runs, while all terms of f are evaluated.
  const systems::RigidBody3DParameters body_parameters{
      2.0, Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal(),
      {systems::Thruster{{0, 0, 0}, {1, 0, 0}, 1.0}, systems::Thruster{{1, 0, 0}, {0, 1, 0}, 1.0},
       systems::Thruster{{-1, 0, 0}, {0, -1, 0}, 1.0}, systems::Thruster{{0, 0, 1}, {1, 0, 0}, 1.0}},
      false};
  const systems::RigidBody3D body(body_parameters);
  systems::RigidBody3D::State body_x0;
  body_x0 << 0, 0, 0, 0.1, 0, 0, 1, 0, 0, 0, 0.2, -0.1, 0.3;
  systems::RigidBody3D::Action thrusts(4);
  thrusts << 0.5, 0.0, 0.0, 0.0;
  auto body_space = std::make_shared<ob::RealVectorStateSpace>(13);
  body_space->setBounds(wide_bounds(13));
  rows.push_back(compare_with_ompl("rigid body 3-D (13.105)", body, body_x0, thrusts, body_space,
                                   OmplRigidBody{}, &body_parameters, calls, repeats));

  progress("catalog");
  const systems::SimpleCar tricycle({1.5, 1.2, systems::CarSpeeds::tricycle});
  rows.push_back(catalog_row("tricycle (13.15)", tricycle, Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector2d(1.0, 0.9),
                             calls, repeats));
  const systems::DifferentialDrive drive({0.1, 0.5, systems::DriveForm::wheels, 10.0});
  rows.push_back(catalog_row("differential drive (13.16)", drive, Eigen::Vector3d(0.0, 0.0, 0.3),
                             Eigen::Vector2d(4.0, 6.0), calls, repeats));
  rows.push_back(catalog_row("box pusher (13.1.3)", systems::BoxPusher({-0.3, 0.6}), Eigen::Vector3d(0, 0, 0.3),
                             Eigen::Vector2d(1.0, 0.4), calls, repeats));
  rows.push_back(catalog_row("airplane (13.20)", systems::Airplane(), Eigen::Vector4d(0, 0, 0, 0.3),
                             Eigen::Vector2d(0.2, 0.5), calls, repeats));
  Eigen::Matrix<double, 5, 1> ball_x0;
  ball_x0 << 0.3, 0.1, 0, 0, 0.2;
  rows.push_back(catalog_row("plate-ball (13.21)", systems::PlateBall(), ball_x0, Eigen::Vector2d(0.3, 0.2), calls,
                             repeats));
  rows.push_back(catalog_row("nonholonomic integrator (13.43)", systems::NonholonomicIntegrator(),
                             Eigen::Vector3d(0.1, 0.2, 0.0), Eigen::Vector2d(0.5, -0.4), calls, repeats));
  rows.push_back(catalog_row("continuous-steering car (13.47)", systems::ContinuousSteeringCar(),
                             Eigen::Vector4d(0, 0, 0.3, 0.1), Eigen::Matrix<double, 1, 1>(0.2), calls, repeats));
  rows.push_back(catalog_row("lunar lander (Example 13.7)", systems::LunarLander(), Eigen::Vector4d(0, 10, 0.1, 0),
                             Eigen::Vector3d(0, 1, 1), calls, repeats));
  Eigen::Matrix<double, 5, 1> skid_x0;
  skid_x0 << 0, 0, 0.1, 0, 0;
  rows.push_back(catalog_row("skidding car (13.111)", systems::SkiddingCar(), skid_x0,
                             Eigen::Matrix<double, 1, 1>(0.1), calls, repeats));
  rows.push_back(catalog_row("two-link arm (Example 13.13)", systems::TwoLinkArm(), Eigen::Vector4d(0.3, 0.2, 0, 0),
                             Eigen::Vector2d(1.0, 0.5), calls, repeats));
  const systems::PlanarArm arm3({{1.0, 0.8, 0.6}, {0.5, 0.4, 0.3}, {1.0, 0.8, 0.6}, {0.1, 0.08, 0.06}});
  systems::PlanarArm::State arm_x0(6);
  arm_x0 << 0.3, 0.2, 0.1, 0, 0, 0;
  systems::PlanarArm::Action arm_u(3);
  arm_u << 1.0, 0.5, 0.2;
  rows.push_back(catalog_row("3-link planar arm (13.147)", arm3, arm_x0, arm_u, calls, repeats));
  return rows;
}

}  // namespace kinoplan::bench
