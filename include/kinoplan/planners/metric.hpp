#pragma once
/// \file metric.hpp
/// The distance rho of the RDT family (Section 14.4.3, "Distance function issues"; Section
/// 14.3.3 for the curves as metrics). By default the RDT measures with the weighted topology
/// metric of the system (Topology::distance). For the wheeled systems whose optimal curves are
/// known it can measure with their exact optimal cost instead (PlannerOptions::curve_metric):
///
/// - SimpleCar with Dubins speeds: the Dubins length over the speed (directed: the cost of
///   driving from a tree point to the sample; the backward tree of the bidirectional RDT measures
///   from the sample to its points, the direction its edges are driven);
/// - SimpleCar with Reeds-Shepp or continuous speeds: the Reeds-Shepp length over the speed;
/// - DifferentialDrive in wheel form: the Balkcom-Mason time.
///
/// These are the costs of the steering functions (steering.hpp): the time to reach the sample
/// in the absence of obstacles, which is what "closest" should mean for a car (a state beside
/// the car is far away for it, one ahead of it is near).
///
/// Nearest points stay exact (KdTree::nearest_dominating): each cost dominates the topology
/// metric. With cost >= a |dp| and cost >= b |dtheta| (lower_bound_rates of the steering
/// function) and topology weights w_x, w_y, w_theta,
///     rho^2 = w_x^2 dx^2 + w_y^2 dy^2 + w_theta^2 dtheta^2 <= (max(w_x, w_y)^2 / a^2 + w_theta^2 / b^2) cost^2,
/// so cost >= s rho with s = 1 / sqrt(max(w_x, w_y)^2 / a^2 + w_theta^2 / b^2) (the dominance).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "kinoplan/core/topology.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/steering.hpp"
#include "kinoplan/systems/wheeled.hpp"

namespace kinoplan::planners {

/// rho(tree point, sample) of one tree of the RDT family (see the file comment).
template <class State>
class RdtMetric {
public:
  /// The weighted topology metric.
  explicit RdtMetric(const Topology& topology) : topology_(topology) {}

  /// The exact cost of `steering` (CarSteering or DriveSteering), from the tree point to the
  /// sample, or from the sample to the tree point when `reversed` (a backward tree).
  template <class Steering>
  RdtMetric(const Topology& topology, const Steering& steering, bool reversed) : topology_(topology), reversed_(reversed) {
    static_assert(std::is_same_v<State, Eigen::Vector3d>, "curve metrics measure planar poses (x, y, theta)");
    if constexpr (std::is_same_v<Steering, CarSteering>) {
      kind_ = Kind::car;
      car_ = steering;
    } else {
      kind_ = Kind::drive;
      drive_ = steering;
    }
    const auto [a, b] = steering.lower_bound_rates();
    rate_position_ = a;
    rate_heading_ = b;
    const double w_position = std::max(topology.weight(0), topology.weight(1));
    const double w_heading = topology.weight(2);
    const double q = (w_position / a) * (w_position / a) + (w_heading / b) * (w_heading / b);
    dominance_ = q > 0.0 ? 1.0 / std::sqrt(q) : 1.0;  // rho identically 0: any scale holds
  }

  /// True when this is a curve metric (not the topology metric).
  bool curve() const { return kind_ != Kind::topology; }
  /// Nearest points under the curve: among this many nearest under the topology metric (0:
  /// exact, the kd-tree pruned by the dominance).
  int candidates() const { return candidates_; }
  void set_candidates(int k) { candidates_ = k; }
  /// s with rho_curve >= s rho_topology (curve metrics only).
  double dominance() const { return dominance_; }

  /// The distance from a point of the tree to the target state, or +inf when its lower bound
  /// max(a |dp|, b |dtheta|) already exceeds `best` (curve metrics; the bound costs a square
  /// root, the curve dozens of trigonometric functions).
  double bounded(const State& point, const State& target, double best) const {
    if constexpr (std::is_same_v<State, Eigen::Vector3d>) {
      if (kind_ != Kind::topology) {
        const double dp = std::hypot(target(0) - point(0), target(1) - point(1));
        const double dtheta = std::abs(wrap_angle(target(2) - point(2)));
        if (std::max(rate_position_ * dp, rate_heading_ * dtheta) > best) return std::numeric_limits<double>::infinity();
      }
    }
    return (*this)(point, target);
  }

  /// The distance from a point of the tree to the target state.
  double operator()(const State& point, const State& target) const {
    if constexpr (std::is_same_v<State, Eigen::Vector3d>) {
      const State& from = reversed_ ? target : point;
      const State& to = reversed_ ? point : target;
      if (kind_ == Kind::car) return car_.cost(from, to);
      if (kind_ == Kind::drive) return drive_.cost(from, to);
    }
    return topology_.distance(point, target);
  }

private:
  enum class Kind { topology, car, drive };
  Topology topology_;
  Kind kind_ = Kind::topology;
  bool reversed_ = false;
  double dominance_ = 1.0;
  int candidates_ = 0;
  double rate_position_ = 0.0, rate_heading_ = 0.0;  // lower_bound_rates of the curve
  // The steering function in use (kind_); the other one is the default system's, never called.
  CarSteering car_{systems::SimpleCar(), "RdtMetric"};
  DriveSteering drive_{systems::DifferentialDrive(), "RdtMetric"};
};

template <class State>
RdtMetric<State> with_candidates(RdtMetric<State> metric, const PlannerOptions& options) {
  metric.set_candidates(options.curve_candidates);
  return metric;
}

/// The metric of an RDT tree of `sys` (`reversed`: the backward tree): its optimal-curve cost when
/// options.curve_metric is set and it has one (SimpleCar except the tricycle, DifferentialDrive
/// in wheel form), else the weighted topology metric.
template <class S>
RdtMetric<typename S::State> rdt_metric(const S& sys, const PlannerOptions& options, bool reversed) {
  using State = typename S::State;
  if constexpr (std::is_same_v<S, systems::SimpleCar>) {
    if (options.curve_metric && sys.parameters().speeds != systems::CarSpeeds::tricycle)
      return with_candidates(RdtMetric<State>(metric_topology(sys.topology(), options), CarSteering(sys, "rdt"), reversed), options);
  } else if constexpr (std::is_same_v<S, systems::DifferentialDrive>) {
    if (options.curve_metric && sys.parameters().form == systems::DriveForm::wheels)
      return with_candidates(RdtMetric<State>(metric_topology(sys.topology(), options), DriveSteering(sys, "rdt"), reversed), options);
  }
  return RdtMetric<State>(metric_topology(sys.topology(), options));
}

}  // namespace kinoplan::planners
