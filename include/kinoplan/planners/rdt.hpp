#pragma once
/// \file rdt.hpp
/// The rapidly exploring dense tree under differential constraints (Section 14.4.3, Figure 14.19),
/// an instance of the general framework of Section 14.3.4:
///
///     G.init(x_I)
///     for i = 1 to k:
///       x_n <- NEAREST(S(G), alpha(i))          swath-point selection (SSM)
///       (u~p, x_r) <- LOCAL_PLANNER(x_n, alpha(i))   LPM; may fail, then skip the rest
///       G.add_vertex(x_r); G.add_edge(u~p)       splitting the edge through x_n (Figure 14.20)
///     until a new state lies in X_G
///
/// - alpha: uniform random states in the sample bounds (angles over (-pi, pi], quaternion blocks
///   uniform on S^3: core/sampler.hpp), with probability goal_bias a state drawn inside X_G.
/// - NEAREST: exact nearest point among the vertices and the intermediate points of every edge at
///   the integration-step boundaries (the approximate swath, tree.hpp), under the weighted
///   topology metric of the system (Topology::distance), by nn::KdTree.
/// - LPM (PlannerOptions::local_planner): the best control of a candidate set over Delta t, or a
///   random control ("rrt-random"). The candidates are U_d (action_set().discrete()) when the
///   system offers one, else the grid {lower, middle, upper} of each coordinate of the box U (the
///   allowed values of a restricted coordinate, e.g. Reeds-Shepp speeds, instead), at most
///   `max_candidates` of them per extension (a random subset of the untried ones when there are
///   more), plus `random_controls` random controls. A candidate of that fixed set is never applied twice from
///   the same point (Section 14.4.3), including the action of the edge through an intermediate
///   point (it would retrace the edge); a point with nothing left to try leaves the search.
/// - Integration: RK4 (14.18) with the fixed step h; each step's motion is checked with
///   checker.segment_valid (so collisions between the samples are caught: the clearance
///   certificate of collision/segment.hpp), and only a prefix of the collision-free part is kept
///   (obstacle_fraction: "travel only part of the way", L2358).
/// - Solution check (Section 14.3.4 step 5): every new state is tested with Goal::contains, and the
///   edge is cut at the first state in X_G. The plan (action trajectory root -> goal vertex) is
///   re-simulated from x_I with the same integrator and step by kinoplan::simulate and re-checked
///   with checker.trajectory_valid and goal.contains; only then is it declared a solution (a plan
///   refused, e.g. because rounding puts the re-simulated end just outside X_G, does not stop the
///   search). Without an exact solution, the plan to the point of the graph nearest X_G
///   (Goal::distance) is returned (exact = false), re-simulated and re-checked as well.
///
/// Deterministic: one seeded std::mt19937_64 (RandomSampler) drives every random choice, and
/// nearest-neighbour ties go to the older point; only the time limit and cancellation depend on
/// the clock. The hot loop makes no virtual calls and allocates only per inserted edge (for
/// fixed-size states; a system with dynamic-size states allocates in its own f).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/tree.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kinoplan::planners {
namespace detail {

/// The fixed candidate controls of the best-control LPM: U_d when the action set has one, else
/// the grid of the box (lower, middle, upper per coordinate, or the allowed values of a
/// restricted coordinate). Throws (naming `where`) when the box is unbounded and there is no U_d.
template <class Action, class Set>
std::vector<Action> candidate_controls(const Set& set, std::string_view where) {
  // (The set's Action may differ from the system's in its storage bound: copy element-wise.)
  if (!set.discrete().empty()) return std::vector<Action>(set.discrete().begin(), set.discrete().end());
  const int m = set.dim();
  std::vector<std::vector<double>> axis(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    std::vector<double>& a = axis[static_cast<std::size_t>(i)];
    if (!set.values(i).empty()) {
      a = set.values(i);
      continue;
    }
    const double lo = set.lower()(i), hi = set.upper()(i);
    if (!std::isfinite(lo) || !std::isfinite(hi))
      check::fail(where, "the action set has no U_d and coordinate " + std::to_string(i) +
                             " of its box is unbounded; a grid of controls needs finite bounds");
    a.push_back(lo);
    if (hi > lo) {
      if (0.5 * (lo + hi) > lo && 0.5 * (lo + hi) < hi) a.push_back(0.5 * (lo + hi));
      a.push_back(hi);
    }
  }
  std::size_t total = 1;
  for (const auto& a : axis) {
    total *= a.size();
    if (total > 100000) check::fail(where, "the grid of controls has more than 100000 elements; give U_d");
  }
  std::vector<Action> out;
  out.reserve(total);
  std::vector<std::size_t> digit(static_cast<std::size_t>(m), 0);
  for (std::size_t n = 0; n < total; ++n) {
    Action u = zero_vector<Action>(m);
    for (int i = 0; i < m; ++i) u(i) = axis[static_cast<std::size_t>(i)][digit[static_cast<std::size_t>(i)]];
    out.push_back(u);
    for (int i = 0; i < m; ++i) {  // odometer increment
      if (++digit[static_cast<std::size_t>(i)] < axis[static_cast<std::size_t>(i)].size()) break;
      digit[static_cast<std::size_t>(i)] = 0;
    }
  }
  return out;
}

/// A uniformly random element of U: of U_d when U is finite, else uniform in the box with each
/// restricted coordinate drawn among its allowed values. Requires finite bounds (checked by
/// the planner before).
template <class Action, class Set, class Uniform>
Action random_control(const Set& set, Uniform&& uniform) {
  const auto pick = [&](std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n)));
  };
  if (set.is_finite()) return Action(set.discrete()[pick(set.discrete().size())]);
  Action u = zero_vector<Action>(set.dim());
  for (int i = 0; i < set.dim(); ++i) {
    const auto& values = set.values(i);
    if (!values.empty()) {
      u(i) = values[pick(values.size())];
    } else {
      const double lo = set.lower()(i), hi = set.upper()(i);
      u(i) = std::min(hi, lo + uniform() * (hi - lo));
    }
  }
  return u;
}

/// A state drawn inside X_G (for the goal bias): for a box, each coordinate uniform within its
/// tolerance of the centre (an infinite tolerance: uniform over the sample range); for a ball,
/// uniform in the ellipsoid sum_i (w_i d_i)^2 <= r^2 over the real and angle coordinates of
/// positive weight (others uniform over the sample range). Quaternion blocks: in a box, the
/// centre's block perturbed within the tolerances and normalised (uniform if a tolerance is
/// infinite); in a ball, the centre's block. Angles are wrapped.
template <class State, class Sampler>
State sample_goal(const Goal& goal, Sampler& sampler) {
  State x = sampler.sample();  // the free coordinates
  const Topology& topology = goal.topology();
  const Eigen::VectorXd& c = goal.center();
  const int n = topology.dim();
  if (goal.kind() == Goal::Kind::box) {
    const Eigen::VectorXd& tol = *goal.tolerance();
    for (int i = 0; i < n; ++i) {
      if (topology.kind(i) == CoordinateKind::quaternion) {
        bool bounded = true;
        for (int k = i; k < i + 4; ++k) bounded = bounded && std::isfinite(tol(k));
        if (bounded) {
          double norm2 = 0.0;
          for (int k = i; k < i + 4; ++k) {
            x(k) = c(k) + (2.0 * sampler.uniform() - 1.0) * tol(k);
            norm2 += x(k) * x(k);
          }
          if (norm2 > 0.0)
            for (int k = i; k < i + 4; ++k) x(k) /= std::sqrt(norm2);
        }
        i += 3;
        continue;
      }
      if (!std::isfinite(tol(i))) continue;
      x(i) = c(i) + (2.0 * sampler.uniform() - 1.0) * tol(i);
      if (topology.kind(i) == CoordinateKind::angle) x(i) = wrap_angle(x(i));
    }
    return x;
  }
  // Ball: z uniform in the unit ball of the d eligible coordinates (Gaussian direction by
  // Box-Muller, radius U^(1/d)), x_i = c_i + r z_i / w_i.
  const double r = *goal.radius();
  int d = 0;
  std::array<int, 64> index{};
  std::array<double, 64> z{};
  for (int i = 0; i < n && d < 64; ++i) {
    if (topology.kind(i) == CoordinateKind::quaternion) {
      for (int k = i; k < i + 4; ++k) x(k) = c(k);
      i += 3;
      continue;
    }
    if (topology.weight(i) > 0.0) index[static_cast<std::size_t>(d++)] = i;
  }
  if (d == 0) return x;
  double norm2 = 0.0;
  for (int j = 0; j < d; j += 2) {
    const double u1 = 1.0 - sampler.uniform();  // in (0, 1]
    const double u2 = sampler.uniform();
    const double rho = std::sqrt(-2.0 * std::log(u1));
    z[static_cast<std::size_t>(j)] = rho * std::cos(2.0 * pi * u2);
    if (j + 1 < d) z[static_cast<std::size_t>(j + 1)] = rho * std::sin(2.0 * pi * u2);
  }
  for (int j = 0; j < d; ++j) norm2 += z[static_cast<std::size_t>(j)] * z[static_cast<std::size_t>(j)];
  const double scale = norm2 > 0.0 ? std::pow(sampler.uniform(), 1.0 / d) / std::sqrt(norm2) : 0.0;
  for (int j = 0; j < d; ++j) {
    const int i = index[static_cast<std::size_t>(j)];
    x(i) = c(i) + r * scale * z[static_cast<std::size_t>(j)] / topology.weight(i);
    if (topology.kind(i) == CoordinateKind::angle) x(i) = wrap_angle(x(i));
  }
  return x;
}

/// The planner state of one rdt() run.
template <System S, class Checker>
class RdtRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  using Clock = std::chrono::steady_clock;
  static constexpr const char* where = "rdt";

  RdtRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
         const collision::StateBounds& sample_bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), start_time_(Clock::now()),
        topology_(sys.topology()),
        sampler_(sample_topology(sys.topology(), sample_bounds, where), options.seed),
        tree_(sys.topology(), normalized(sys, start), zero_vector<Action>(sys.action_dim()), options.step) {
    steps_ = options.primitive_steps();
    if (options.local_planner == LocalPlanner::best_control)
      fixed_ = candidate_controls<Action>(sys.action_set(), where);
    const bool needs_random = options.local_planner == LocalPlanner::random_control || options.random_controls > 0;
    if (needs_random && !sys.action_set().is_finite())
      for (int i = 0; i < sys.action_dim(); ++i)
        if (sys.action_set().values(i).empty() &&
            !(std::isfinite(sys.action_set().lower()(i)) && std::isfinite(sys.action_set().upper()(i))))
          check::fail(where, "random controls need a bounded action set, coordinate " + std::to_string(i) +
                                 " is unbounded");
    words_ = (fixed_.size() + 63) / 64;
    const std::size_t slots =
        options.local_planner == LocalPlanner::best_control
            ? std::min(fixed_.size(), static_cast<std::size_t>(options.max_candidates)) +
                  static_cast<std::size_t>(options.random_controls)
            : 1;
    untried_.resize(fixed_.size());
    candidates_.resize(slots);
    order_.resize(slots);
    buffer_.assign(slots * static_cast<std::size_t>(steps_ + 1), zero_vector<State>(sys.state_dim()));
    tried_.assign(words_, 0);  // the root
    best_point_ = 0;
    best_distance_ = goal_.distance(tree_.point(0));
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    bool done = goal_.contains(tree_.point(0)) && accept(0, result);
    std::string why = done ? "goal reached" : "";
    while (!done) {
      if (stats_.iterations >= options_.max_iterations) {
        why = "iteration limit";
        break;
      }
      if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) {
        why = "cancelled";
        break;
      }
      if (std::chrono::duration<double>(Clock::now() - start_time_).count() >= options_.time_limit) {
        why = "time limit";
        break;
      }
      ++stats_.iterations;
      // alpha(i): goal-biased dense random sequence.
      const State alpha = options_.goal_bias > 0.0 && sampler_.uniform() < options_.goal_bias
                              ? sample_goal<State>(goal_, sampler_)
                              : sampler_.sample();
      const nn::Neighbor near = tree_.nearest(alpha);  // Figure 14.19, line 3
      if (near.id < 0) {
        why = "no extensible point left";
        break;
      }
      const int goal_vertex = extend(near.id, alpha);  // lines 4-6
      // Section 14.3.4 step 5: a solution is declared only once the simulator confirms it.
      if (goal_vertex >= 0) {
        done = accept(goal_vertex, result);
        if (done) why = "goal reached";
        else ++stats_.rejected_solutions;
      }
    }
    if (!done) approximate(result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(tree_.vertex_count());
    stats_.swath_points = static_cast<std::uint64_t>(tree_.point_count() - tree_.vertex_count());
    stats_.splits = tree_.splits();
    result.tree = tree_.export_tree();
    stats_.time = std::chrono::duration<double>(Clock::now() - start_time_).count();
    result.stats = stats_;
    result.time = stats_.time;
    return result;
  }

private:
  struct Candidate {
    Action action;
    int control;  // index into fixed_, -1 for a random control
    int steps;    // steps to keep (clipped)
    double score;
  };

  static State normalized(const S& sys, State x) {
    sys.topology().normalize(x);
    return x;
  }

  bool tried(int point, int control) const {
    return (tried_[static_cast<std::size_t>(point) * words_ + static_cast<std::size_t>(control) / 64] >>
            (static_cast<unsigned>(control) % 64)) & 1u;
  }
  void mark_tried(int point, int control) {
    tried_[static_cast<std::size_t>(point) * words_ + static_cast<std::size_t>(control) / 64] |=
        std::uint64_t{1} << (static_cast<unsigned>(control) % 64);
  }
  bool exhausted(int point) const {
    if (options_.local_planner != LocalPlanner::best_control || options_.random_controls > 0) return false;
    for (std::size_t j = 0; j < fixed_.size(); ++j)
      if (!tried(point, static_cast<int>(j))) return false;
    return true;
  }

  // The LPM from point `pid` toward alpha, then the insertion. Returns the new vertex when it
  // reached X_G, else -1.
  int extend(int pid, const State& alpha) {
    const State xn = tree_.point(pid);
    std::size_t count = 0;
    if (options_.local_planner == LocalPlanner::best_control) {
      std::size_t untried = 0;
      for (std::size_t j = 0; j < fixed_.size(); ++j)
        if (!tried(pid, static_cast<int>(j))) untried_[untried++] = static_cast<int>(j);
      // More than max_candidates: a uniformly random subset (partial Fisher-Yates shuffle).
      const std::size_t take = std::min(untried, static_cast<std::size_t>(options_.max_candidates));
      if (take < untried)
        for (std::size_t i = 0; i < take; ++i) {
          const std::size_t left = untried - i;
          const auto offset = static_cast<std::size_t>(sampler_.uniform() * static_cast<double>(left));
          const std::size_t j = i + std::min(left - 1, offset);
          std::swap(untried_[i], untried_[j]);
        }
      for (std::size_t i = 0; i < take; ++i)
        candidates_[count++] = {fixed_[static_cast<std::size_t>(untried_[i])], untried_[i], 0, 0.0};
      for (int r = 0; r < options_.random_controls; ++r)
        candidates_[count++] = {random_control<Action>(sys_.action_set(), uniform()), -1, 0, 0.0};
    } else {
      candidates_[count++] = {random_control<Action>(sys_.action_set(), uniform()), -1, 0, 0.0};
    }
    if (count == 0) {
      tree_.deactivate(pid);
      return -1;
    }
    // Apply each candidate for Delta t (no collision checking yet) and score it by rho to alpha.
    RK4 integrator;
    const double duration = steps_ * options_.step;
    for (std::size_t c = 0; c < count; ++c) {
      State* path = &buffer_[c * static_cast<std::size_t>(steps_ + 1)];
      path[0] = xn;
      integrator.integrate(sys_, xn, candidates_[c].action, duration, steps_,
                           [path](int k, const State& xk) { path[k] = xk; });
      stats_.propagations += static_cast<std::uint64_t>(steps_);
      Candidate& cand = candidates_[c];
      if (options_.clip_at_sample) {
        cand.score = std::numeric_limits<double>::infinity();
        for (int k = 1; k <= steps_; ++k) {
          const double d = topology_.distance(path[k], alpha);
          if (d < cand.score) {
            cand.score = d;
            cand.steps = k;
          }
        }
      } else {
        cand.score = topology_.distance(path[steps_], alpha);
        cand.steps = steps_;
      }
      order_[c] = c;
    }
    // Best first; ties keep the candidate order (deterministic). Insertion sort: a handful of
    // candidates, and std::stable_sort may allocate.
    for (std::size_t i = 1; i < count; ++i)
      for (std::size_t j = i; j > 0 && candidates_[order_[j - 1]].score > candidates_[order_[j]].score; --j)
        std::swap(order_[j - 1], order_[j]);
    int result = -1;
    for (std::size_t o = 0; o < count; ++o) {
      const Candidate& cand = candidates_[order_[o]];
      const State* path = &buffer_[order_[o] * static_cast<std::size_t>(steps_ + 1)];
      if (cand.control >= 0) mark_tried(pid, cand.control);
      // Violation-free prefix, step by step, cut at the first state in X_G.
      int free = 0;
      bool reached = false;
      for (int k = 1; k <= cand.steps; ++k) {
        ++stats_.collision_checks;
        if (!checker_.segment_valid(path[k - 1], path[k])) break;
        free = k;
        if (goal_.contains(path[k])) {
          reached = true;
          break;
        }
      }
      if (free == 0) continue;  // the first step already collides: try the next candidate
      int kept = free;
      if (!reached && free < cand.steps)  // ran into X_obs: keep only part of the way (L2358)
        kept = std::max(1, static_cast<int>(std::floor(options_.obstacle_fraction * free)));
      const int parent = tree_.make_vertex(pid);  // splits the edge through x_n (Figure 14.20)
      const int first_new = tree_.point_count();
      const int v = tree_.add_edge(parent, cand.action, cand.control, path, kept);
      // Tried-masks of the new points: an intermediate point must not retrace its own edge.
      tried_.resize(static_cast<std::size_t>(tree_.point_count()) * words_, 0);
      for (int id = first_new; id < tree_.point_count(); ++id) {
        if (cand.control >= 0 && tree_.vertex_of(id) < 0) mark_tried(id, cand.control);
        const double d = goal_.distance(tree_.point(id));
        if (d < best_distance_) {
          best_distance_ = d;
          best_point_ = id;
        }
      }
      if (reached) result = v;
      break;
    }
    if (exhausted(pid)) tree_.deactivate(pid);
    return result;
  }

  auto uniform() {
    return [this] { return sampler_.uniform(); };
  }

  // The plan root -> v: the action trajectory (consecutive equal actions merged), re-simulated
  // from x_I with the planner's integrator and step, and re-checked. Returns whether the
  // re-simulated trajectory is valid; `in_goal` tells whether it ends in X_G.
  bool build_plan(int v, PlanResult<S>& plan, bool& in_goal) const {
    const std::vector<int> path = tree_.path_to(v);
    std::vector<std::pair<Action, int>> merged;
    for (std::size_t j = 1; j < path.size(); ++j) {
      const auto& w = tree_.vertex(path[j]);
      if (!merged.empty() && merged.back().first == w.action) merged.back().second += w.steps;
      else merged.emplace_back(w.action, w.steps);
    }
    plan.controls = ActionTrajectoryOf<S>();
    for (const auto& [u, n] : merged) plan.controls.append(u, n * options_.step);
    RK4 integrator;
    plan.trajectory = simulate(sys_, tree_.point(0), plan.controls, integrator, options_.step);
    const State& final_state = plan.trajectory.final_state();
    in_goal = goal_.contains(final_state);
    plan.goal_distance = goal_.distance(final_state);
    plan.cost = plan.controls.duration();
    return checker_.trajectory_valid(plan.trajectory).valid;
  }

  // Accepts vertex v (found in X_G) as the solution if its re-simulated plan is valid and ends
  // in X_G. The re-simulation can differ from the tree's states by rounding (the step of a
  // segment of n steps is (n h) / n), so a state on the boundary of X_G may fall outside; the
  // search then goes on.
  bool accept(int v, PlanResult<S>& result) const {
    PlanResult<S> plan;
    bool in_goal = false;
    if (!build_plan(v, plan, in_goal) || !in_goal) return false;
    result.controls = std::move(plan.controls);
    result.trajectory = std::move(plan.trajectory);
    result.goal_distance = plan.goal_distance;
    result.cost = plan.cost;
    result.solved = result.exact = true;
    return true;
  }

  // No verified solution: the plan to the point of the graph nearest X_G (made a vertex), when it
  // is not the root.
  void approximate(PlanResult<S>& result, std::string& why) {
    if (best_point_ == 0) return;
    const int end = tree_.make_vertex(best_point_);
    bool in_goal = false;
    const bool valid = build_plan(end, result, in_goal);
    if (valid) {
      result.solved = true;
      result.exact = in_goal;
    } else {
      why = "verification failed: the re-simulated plan to the point nearest the goal is not valid (" + why + ")";
    }
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  Clock::time_point start_time_;
  Topology topology_;
  RandomSampler<State> sampler_;
  SearchTree<State, Action> tree_;
  int steps_ = 1;
  std::vector<Action> fixed_;
  std::size_t words_ = 0;
  std::vector<std::uint64_t> tried_;  // words_ per point: fixed candidates already applied from it
  std::vector<Candidate> candidates_;
  std::vector<std::size_t> order_;
  std::vector<int> untried_;  // scratch: indices of the untried fixed candidates
  std::vector<State> buffer_;  // (steps + 1) states per candidate
  int best_point_ = 0;
  double best_distance_ = std::numeric_limits<double>::infinity();
  PlannerStats stats_;
};

}  // namespace detail

/// Plans with the RDT of Figure 14.19 (see the file comment) from `start` to `goal` for system
/// `sys` with validity checker `checker` (collision/validity.hpp or validity3d.hpp), drawing
/// samples in `sample_bounds` (finite for every real coordinate; angles and quaternions use their
/// own ranges).
///
/// Throws kinoplan::invalid_argument ("rdt: ...") on bad options (PlannerOptions::validate), a
/// start of the wrong dimension, non-finite or not valid (in collision, outside the checker's
/// bounds, violating a phase constraint), a goal of another dimension, or bad sample bounds.
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> rdt(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                  const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  constexpr const char* where = "rdt";
  options.validate(where);
  check::dimension(start.size(), sys.state_dim(), where, "start");
  check::finite(start, where, "start");
  check::dimension(goal.dim(), sys.state_dim(), where, "goal");
  typename S::State x0 = start;
  sys.topology().normalize(x0);
  if (!checker.is_valid(x0))
    check::fail(where, "start is not valid (in collision, outside the bounds or violating a phase constraint)");
  detail::RdtRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options);
  return run.run();
}

}  // namespace kinoplan::planners
