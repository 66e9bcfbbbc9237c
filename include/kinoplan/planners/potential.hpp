#pragma once
/// \file potential.hpp
/// The randomized potential field under differential constraints (Section 14.4.4, adapting the
/// randomized potential field planner of Section 5.4.3, Barraquand and Latombe): a single path
/// grown from x_I by descending a potential with motion primitives, random walks of random
/// primitives to escape local minima, and backtracking when the walks keep failing.
///
///     x <- x_I
///     loop:
///       if x in X_G: verify the plan (verify.hpp); done if it passes
///       DESCENT: apply every u of the candidate set (U_d, or the grid of U: candidate_controls)
///         for Delta t; move along the violation-free one whose end has the least potential, if
///         that is below phi(x) (Section 14.4.4: "each u in U_d can be applied over Delta t, and
///         the one for which the next state has the lowest potential value should be selected")
///       else (a local minimum): RANDOM WALK of `walk_length` random primitives (a random u of U
///         for 1 .. Delta t / h steps each; "random actions can be chosen instead"); after
///         `escapes_per_minimum` walks that found no lower potential than the minimum's,
///         BACKTRACK: cut the path at a uniformly random earlier point and go on from there
///
/// - Potential phi = Goal::distance (the weighted topology distance to X_G; 0 inside). The book
///   warns that designing a good potential is "extremely challenging" under differential
///   constraints: this one ignores obstacles and drift, so the random walks do the real work in
///   cluttered worlds; it is a baseline, not a competitive planner.
/// - Every primitive is integrated with RK4 and step h; each step's motion is checked with
///   checker.segment_valid and the primitive is cut at the first violation (kept when at least
///   one step is free) and at the first state in X_G.
/// - One iteration = one descent step or one random-walk primitive.
/// - Without a verified solution the plan to the path point nearest X_G ever held is not kept
///   (backtracking forgets it): the current path's point nearest X_G is returned (exact = false).
///
/// Deterministic under the seed; no allocation per state in the loop (the path grows amortised,
/// the candidate buffers are reused).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan::planners {
namespace detail {

template <System S, class Checker>
class PotentialRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  static constexpr const char* where = "potential";
  /// Random primitives per walk, and walks per local minimum before backtracking.
  static constexpr int walk_length = 10;
  static constexpr int escapes_per_minimum = 5;

  PotentialRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
               const collision::StateBounds& sample_bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_),
        sampler_(sample_topology(sys.topology(), sample_bounds, where), options.seed) {
    require_random_controls(sys.action_set(), where);
    candidates_ = candidate_controls<Action>(sys.action_set(), where);
    steps_ = options.primitive_steps();
    scratch_.assign(static_cast<std::size_t>(steps_ + 1), zero_vector<State>(sys.state_dim()));
    best_.assign(static_cast<std::size_t>(steps_ + 1), zero_vector<State>(sys.state_dim()));
    Point root;
    root.state = start;
    root.action = zero_vector<Action>(sys.action_dim());
    path_.push_back(root);
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    std::string why;
    double minimum = std::numeric_limits<double>::infinity();  // potential of the current minimum
    int escapes = 0;
    bool in_walk = false;
    int walked = 0;
    for (;;) {
      const State x = path_.back().state;
      if (path_.back().in_goal || (path_.size() == 1 && goal_.contains(x))) {
        if (try_solution(result)) {
          why = "goal reached";
          break;
        }
        path_.pop_back();  // refused by the re-check: step back and go on
        if (path_.empty()) break;
        continue;
      }
      why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(path_.size()), best_distance_);
      if (!why.empty()) break;
      ++stats_.iterations;
      const double phi = goal_.distance(x);
      if (in_walk) {  // RANDOM WALK
        const Action u = random_control<Action>(sys_.action_set(), [this] { return sampler_.uniform(); });
        const int n = 1 + std::min(steps_ - 1, static_cast<int>(sampler_.uniform() * static_cast<double>(steps_)));
        bool reached = false;
        const int kept = propagate(x, u, n, scratch_, reached);
        if (kept > 0) push(u, kept, scratch_, reached);
        if (++walked >= walk_length || reached) {
          in_walk = false;
          if (!(goal_.distance(path_.back().state) < minimum) && ++escapes >= escapes_per_minimum) {
            // BACKTRACK to a uniformly random earlier point.
            const auto keep = 1 + std::min(path_.size() - 1, static_cast<std::size_t>(sampler_.uniform() *
                                                                                     static_cast<double>(path_.size())));
            path_.resize(std::max<std::size_t>(1, std::min(keep, path_.size())));
            escapes = 0;
            minimum = std::numeric_limits<double>::infinity();
          }
        }
        continue;
      }
      // DESCENT: the candidate whose end has the least potential.
      double best_phi = std::numeric_limits<double>::infinity();
      int best_kept = 0;
      bool best_reached = false;
      Action best_u = path_.back().action;
      for (const Action& u : candidates_) {
        bool reached = false;
        const int kept = propagate(x, u, steps_, scratch_, reached);
        if (kept == 0) continue;
        const double p = goal_.distance(scratch_[static_cast<std::size_t>(kept)]);
        if (p < best_phi) {
          best_phi = p;
          best_kept = kept;
          best_reached = reached;
          best_u = u;
          std::swap(best_, scratch_);
        }
      }
      if (best_kept > 0 && best_phi < phi) {
        push(best_u, best_kept, best_, best_reached);
        continue;
      }
      // A local minimum: remember its potential (the walks must beat it) and start a walk.
      if (phi < minimum) {
        minimum = phi;
        escapes = 0;
      }
      in_walk = true;
      walked = 0;
    }
    if (!result.exact) approximate(result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(path_.size());
    result.tree = export_primitive_tree(
        sys_, options_.step, static_cast<int>(path_.size()),
        [&](int v) -> const State& { return path_[static_cast<std::size_t>(v)].state; },
        [&](int v) { return v - 1; },
        [&](int v) -> const Action& { return path_[static_cast<std::size_t>(v)].action; },
        [&](int v) { return path_[static_cast<std::size_t>(v)].steps; });
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

private:
  struct Point {
    State state;
    Action action;  // of the primitive into this point
    int steps = 0;
    bool in_goal = false;
  };

  // u from x for up to n steps into buffer (buffer[0] = x); returns the steps kept (cut at the
  // first violation and at the first state in X_G).
  int propagate(const State& x, const Action& u, int n, std::vector<State>& buffer, bool& reached) {
    buffer[0] = x;
    RK4 integrator;
    integrator.integrate(sys_, x, u, n * options_.step, n,
                         [&buffer](int k, const State& xk) { buffer[static_cast<std::size_t>(k)] = xk; });
    stats_.propagations += static_cast<std::uint64_t>(n);
    int kept = 0;
    reached = false;
    for (int k = 1; k <= n; ++k) {
      ++stats_.collision_checks;
      if (!checker_.segment_valid(buffer[static_cast<std::size_t>(k - 1)], buffer[static_cast<std::size_t>(k)])) break;
      kept = k;
      if (goal_.contains(buffer[static_cast<std::size_t>(k)])) {
        reached = true;
        break;
      }
    }
    return kept;
  }

  void push(const Action& u, int kept, const std::vector<State>& buffer, bool reached) {
    Point p;
    p.state = buffer[static_cast<std::size_t>(kept)];
    p.action = u;
    p.steps = kept;
    p.in_goal = reached;
    path_.push_back(p);
    best_distance_ = std::min(best_distance_, goal_.distance(p.state));
  }

  std::vector<std::pair<Action, int>> edges(std::size_t end) const {
    std::vector<std::pair<Action, int>> out;
    for (std::size_t v = 1; v <= end; ++v) out.emplace_back(path_[v].action, path_[v].steps);
    return out;
  }

  bool try_solution(PlanResult<S>& result) {
    return accept_solution(sys_, checker_, goal_, path_[0].state, edges(path_.size() - 1), options_.step, result,
                           clock_.start(), options_, stats_);  // verify.hpp
  }

  void approximate(PlanResult<S>& result, std::string& why) const {
    if (path_.size() < 2) return;
    std::size_t best = 0;
    double best_d = goal_.distance(path_[0].state);
    for (std::size_t v = 1; v < path_.size(); ++v) {
      const double d = goal_.distance(path_[v].state);
      if (d < best_d) {
        best_d = d;
        best = v;
      }
    }
    if (best == 0) return;
    approximate_solution(sys_, checker_, goal_, path_[0].state, edges(best), options_.step, result, why);
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  RunClock<S> clock_;  // rdt.hpp
  RandomSampler<State> sampler_;
  std::vector<Action> candidates_;
  int steps_ = 1;
  std::vector<State> scratch_, best_;  // (steps + 1) states of a primitive
  std::vector<Point> path_;
  double best_distance_ = std::numeric_limits<double>::infinity();
  PlannerStats stats_;
};

}  // namespace detail

/// Plans with the randomized potential field (see the file comment). `sample_bounds` are checked
/// as by the other planners (the potential field itself samples nothing but controls).
/// Throws kinoplan::invalid_argument ("potential: ...") as sst() does.
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> potential(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                        const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, "potential");  // rdt.hpp
  detail::PotentialRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options);
  return run.run();
}

}  // namespace kinoplan::planners
