#pragma once
/// \file goal_steer.hpp
/// Goal steering for the RDT family (PlannerOptions::goal_steer): when the system has an exact
/// steering function (steering.hpp: Dubins or Reeds-Shepp paths of the simple car, Balkcom-Mason
/// paths of the differential drive, time-optimal maneuvers of the double integrator), a new
/// vertex of the forward tree tries, with probability goal_steer, the exact maneuver from its
/// state to the centre of X_G. If the whole maneuver is violation-free the plan is the tree's
/// action trajectory to the vertex followed by the maneuver, and it goes through the same
/// re-simulation and re-check as every other plan (verify.hpp) before it is declared a solution.
///
/// This is the "connect to the goal with a BVP solver" of Section 14.4.4 used inside the RDT: the
/// tree explores with motion primitives (no BVP is needed to grow it), and the solver closes the
/// last gap exactly, which the primitives alone reach only by chance within the tolerance of a
/// small X_G (parallel parking: 0.6 x 0.3 x 0.2 in a 33.6 x 9 x 2 pi space). The analytic
/// expansion of the Hybrid A* planner (Dolgov et al. 2010) is the same idea in a lattice search.
///
/// A shot is all or nothing. A coarse pass first tests about every eighth substep's state, from
/// the goal end (a shot mostly fails near the goal, where the obstacles are): for the car and the
/// drive the exact poses of the optimal curve (CurvePath::at), before anything is integrated;
/// otherwise the integrated states. Then the shot is integrated as kinoplan::simulate will
/// re-simulate it (integrate_maneuver: ceil(d / h) substeps per segment) and all its segments
/// are checked (the checker's valid_prefix, the clearance certificate of collision/segment.hpp).
/// The plan ends at the centre of X_G, to the integrator's rounding.

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/extend.hpp"
#include "kinoplan/planners/steering.hpp"
#include "kinoplan/planners/verify.hpp"

namespace kinoplan::planners::detail {

/// An exact steering maneuver between two states, checked all or nothing (see the file comment),
/// when the system has a steering function (enabled()).
template <System S, class Checker>
class SteeringShot {
  struct None {
    using Path = Maneuver<typename S::Action, 1>;
  };

public:
  using State = typename S::State;
  using Steering = typename std::conditional_t<has_steering_v<S>, SteeringFor<S>, std::type_identity<None>>::type;
  using Path = typename Steering::Path;

  /// Enabled when `enable` and S has a steering function for these parameters.
  SteeringShot(const S& sys, const Checker& checker, double step, bool enable, const char* where)
      : sys_(sys), checker_(checker), step_(step) {
    if constexpr (has_steering_v<S>) {
      if (!enable) return;
      try {
        steering_ = std::make_unique<Steering>(make_steering(sys, where));
      } catch (const invalid_argument&) {
        return;  // these parameters have none (the tricycle, the drive in (13.17) form, ...)
      }
    }
  }

  bool enabled() const { return steering_ != nullptr; }

  /// The maneuver from `from` to `to` (maneuver(); empty when they coincide to rounding); true when
  /// it is violation-free. Counts its substeps and checks in `stats`.
  bool attempt(const State& from, const State& to, PlannerStats& stats) {
    if constexpr (has_steering_v<S>) {
      constexpr int stride = 8;  // the coarse pass tests about every eighth substep
      const bool planar_curve = requires { steering_->curve(from, to); };
      if constexpr (requires { steering_->curve(from, to); }) {
        // An optimal curve of the car or the drive: its exact poses (CurvePath::at) are tested
        // before anything is integrated.
        const curves::CurvePath curve = steering_->curve(from, to);
        shot_ = steering_->maneuver(curve);
        const int coarse = static_cast<int>(std::ceil(shot_.duration() / (stride * step_)));
        for (int j = 1; j < coarse; ++j) {
          ++stats.collision_checks;
          if (!checker_.is_valid(State(curve.at(curve.length() * (1.0 - static_cast<double>(j) / coarse)))))
            return false;
        }
      } else {
        shot_ = steering_->steer(from, to);
      }
      if (shot_.size == 0) return true;
      states_.clear();
      states_.push_back(from);
      integrate_maneuver(sys_, from, shot_, step_, stats.propagations, [&](const State&, const State& next, double) {
        states_.push_back(next);
        return true;
      });
      const int n = static_cast<int>(states_.size()) - 1;
      if (!planar_curve)
        for (int k = n; k > 0; k -= stride) {
          ++stats.collision_checks;
          if (!checker_.is_valid(states_[static_cast<std::size_t>(k)])) return false;
        }
      stats.collision_checks += static_cast<std::uint64_t>(n);
      return valid_prefix(checker_, states_.data(), n) == n;
    } else {
      (void)from;
      (void)to;
      (void)stats;
      return false;
    }
  }

  const Path& maneuver() const { return shot_; }

private:
  const S& sys_;
  const Checker& checker_;
  double step_ = 0.05;
  std::unique_ptr<Steering> steering_;
  Path shot_{};
  std::vector<State> states_;
};

/// The exact maneuver from tree states to the centre of X_G (see the file comment), shot with a
/// SteeringShot the planner owns (birdt also closes its connections' gaps with it), when the
/// shot is enabled and options.goal_steer > 0; otherwise enabled() is false.
template <System S, class Checker>
class GoalSteer {
public:
  using State = typename S::State;

  GoalSteer(SteeringShot<S, Checker>& shot, const S& sys, const Checker& checker, const Goal& goal,
            const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), probability_(options.goal_steer), step_(options.step), shot_(shot) {
    if (!shot_.enabled() || !(probability_ > 0.0)) return;
    target_ = goal.center();
    sys.topology().normalize(target_);
    enabled_ = checker.is_valid(target_);  // otherwise no shot can end there
  }

  bool enabled() const { return enabled_; }

  /// With probability goal_steer (a draw from `random` only when enabled), tries the maneuver
  /// from x, a new vertex, to the centre of X_G; true when it is violation-free. Counts the shot,
  /// its substeps and its checks in `stats`.
  template <class Random>
  bool attempt(const State& x, Random& random, PlannerStats& stats) {
    if (!enabled() || !(random.uniform() < probability_)) return false;
    ++stats.goal_shots;
    // An empty maneuver: x is the centre already, which the tree's own goal test handles.
    return shot_.attempt(x, target_, stats) && shot_.maneuver().size > 0;
  }

  /// Section 14.3.4 step 5 (verify.hpp) for the plan of `edges` from x0 (the tree's, root first)
  /// followed by the last successful shot; true when it became the solution in `result`.
  bool accept(const std::vector<std::pair<typename S::Action, int>>& edges, const State& x0, PlanResult<S>& result,
              std::chrono::steady_clock::time_point start_time, const PlannerOptions& options, PlannerStats& stats) {
    auto controls = edge_controls(edges, step_);
    shot_.maneuver().append_to(controls);
    return accept_controls(sys_, checker_, goal_, x0, std::move(controls), step_, result, start_time, options, stats);
  }

private:
  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  double probability_ = 0.0;
  double step_ = 0.05;
  SteeringShot<S, Checker>& shot_;
  bool enabled_ = false;
  State target_{};
};

}  // namespace kinoplan::planners::detail
