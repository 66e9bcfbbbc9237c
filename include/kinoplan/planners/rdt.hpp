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
///   the integration-step boundaries (the approximate swath, tree.hpp), by nn::KdTree, under the
///   tree's metric rho (metric.hpp): the Dubins / Reeds-Shepp length or Balkcom-Mason time for
///   the wheeled systems that have one (PlannerOptions::curve_metric), else the weighted topology
///   metric of the system (Topology::distance). The LPM ranks its candidates by the same rho.
/// - LPM (PlannerOptions::local_planner): the best control of a candidate set over Delta t, or a
///   random control ("rrt-random"). The candidates are U_d (action_set().discrete()) when the
///   system offers one, else the grid {lower, middle, upper} of each coordinate of the box U (the
///   allowed values of a restricted coordinate, e.g. Reeds-Shepp speeds, instead), at most
///   `max_candidates` of U_d or `grid_candidates` of the grid per extension (a random subset of the untried ones when there are
///   more), plus `random_controls` random controls. A candidate of that fixed set is never applied twice from
///   the same point (Section 14.4.3), including the action of the edge through an intermediate
///   point (it would retrace the edge); a point with nothing left to try leaves the search.
/// - Integration: RK4 (14.18) with the fixed step h; each step's motion is checked with
///   checker.segment_valid (so collisions between the samples are caught: the clearance
///   certificate of collision/segment.hpp), and only a prefix of the collision-free part is kept
///   (obstacle_fraction: "travel only part of the way", L2358).
/// - Clipping (PlannerOptions::clip_at_sample): a candidate is cut at its indexed state nearest
///   alpha(i), except toward the samples drawn in X_G, which get whole primitives.
/// - Goal steering (PlannerOptions::goal_steer, goal_steer.hpp): where the system has an exact
///   steering function, a new vertex may try the exact maneuver to the centre of X_G; a
///   violation-free one ends the search (after the same verification as every plan).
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
#include "kinoplan/planners/extend.hpp"
#include "kinoplan/planners/goal_steer.hpp"
#include "kinoplan/planners/tree.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kinoplan::planners {
namespace detail {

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

/// alpha(i) of Figure 14.19, line 2, with the goal bias: with probability goal_bias a state
/// drawn inside X_G (sample_goal), otherwise the next state of the dense sequence of `sampler`.
template <class State>
struct GoalBiasedSample {
  State alpha;
  bool in_goal = false;  ///< drawn inside X_G
};

template <class State, class Sampler>
GoalBiasedSample<State> goal_biased_sample(const Goal& goal, double goal_bias, Sampler& sampler) {
  const bool in_goal = goal_bias > 0.0 && sampler.uniform() < goal_bias;
  return {in_goal ? sample_goal<State>(goal, sampler) : sampler.sample(), in_goal};
}

/// A discrete-time model of the RDT: the fixed candidate controls, the primitive length in steps
/// of h, and how many untried candidates are applied per extension.
template <class Action>
struct DiscreteTimeModel {
  std::vector<Action> fixed;
  int steps = 1;
  int per_extension = 1;
};

/// The discrete-time model k of the resolution-complete RDT (Figure 14.7): Delta t_k = Delta t /
/// 2^k (at least one step h) and U_d,k = the LPM's candidates for k = 0 (U_d, max_candidates per
/// extension; or the 3-value grid of U, grid_candidates per extension), a grid of 2^k + 1 values
/// per unrestricted coordinate of U for k >= 1 (U_d itself when U is finite; grid_candidates).
template <System S>
DiscreteTimeModel<typename S::Action> discrete_time_model(const S& sys, const PlannerOptions& options, int k,
                                                           const char* where) {
  using Action = typename S::Action;
  const int steps = std::max(1, static_cast<int>(std::llround(std::ldexp(options.primitive_steps(), -k))));
  if (options.local_planner != LocalPlanner::best_control) return {std::vector<Action>{}, steps, 1};
  const auto& set = sys.action_set();
  if (!set.discrete().empty() && (k == 0 || set.is_finite()))
    return {candidate_controls<Action>(set, where), steps, options.max_candidates};
  return {control_grid<Action>(set, k == 0 ? 3 : (1 << k) + 1, where), steps, options.grid_candidates_for(set.dim())};
}

/// A TreeExtender rooted at `root` with the discrete-time model 0 of `sys` (for the backward tree
/// of the bidirectional RDT, sys is the ReversedSystem: the same action set).
template <System S, class Checker>
TreeExtender<S, Checker> make_extender(const S& sys, const Checker& checker, const typename S::State& root,
                                       const PlannerOptions& options, RandomSampler<typename S::State>& random,
                                       PlannerStats& stats, RdtMetric<typename S::State> metric, bool refine,
                                       const char* where) {
  auto model = discrete_time_model(sys, options, 0, where);
  const int stride = swath_stride(sys, options, model.steps, refine);
  return TreeExtender<S, Checker>(sys, checker, root, options, random, stats, std::move(metric), std::move(model.fixed),
                                  model.steps, model.per_extension, stride);
}

/// Bookkeeping of the RDT runs: clock, limits, statistics, progress, and the point of the
/// forward tree nearest X_G (for an approximate plan).
template <System S>
class RunClock {
public:
  using Clock = std::chrono::steady_clock;
  explicit RunClock(const PlannerOptions& options) : options_(options), start_(Clock::now()), progress_(options_) {}

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  Clock::time_point start() const { return start_; }

  /// Why the loop must stop now ("" to go on); reports progress (`best_cost`: of the best
  /// solution so far, for the anytime planners).
  const char* stop_reason(const PlannerStats& stats, std::uint64_t nodes, double goal_distance,
                          double best_cost = std::numeric_limits<double>::infinity()) {
    if (stats.iterations >= options_.max_iterations) return "iteration limit";
    if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) return "cancelled";
    const double now = elapsed();
    if (now >= options_.time_limit) return "time limit";
    progress_.report(now, stats.iterations, nodes, best_cost, goal_distance);
    return "";
  }

  void finish(PlanResult<S>& result, PlannerStats& stats, double goal_distance) {
    stats.time = elapsed();
    result.stats = stats;
    result.time = stats.time;
    progress_.finish(stats.time, stats.iterations, stats.nodes,
                     result.exact ? result.cost : std::numeric_limits<double>::infinity(),
                     result.solved ? result.goal_distance : goal_distance);
  }

private:
  const PlannerOptions& options_;
  Clock::time_point start_;
  ProgressReporter progress_;
};

/// The plan from the root of `tree` to vertex v as (action, steps) edges, root first.
template <class Tree>
auto edges_to(const Tree& tree, int v) {
  std::vector<std::pair<typename std::decay_t<decltype(tree.vertex(0).action)>, int>> edges;
  const std::vector<int> path = tree.path_to(v);
  for (std::size_t j = 1; j < path.size(); ++j) edges.emplace_back(tree.vertex(path[j]).action, tree.vertex(path[j]).steps);
  return edges;
}

/// One run of the RDT of Figure 14.19, or of the resolution-complete RDT when `refine` (the
/// zig-zag of Figure 14.7 over the discrete-time models of discrete_time_model).
template <System S, class Checker>
class RdtRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;

  RdtRun(const S& sys, const Checker& checker, const State& x0, const Goal& goal,
         const collision::StateBounds& sample_bounds, const PlannerOptions& options, bool refine, const char* where)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), where_(where), refine_(refine), clock_(options_),
        sampler_(sample_topology(sys.topology(), sample_bounds, where), options.seed),
        grower_(make_extender(sys, checker, x0, options_, sampler_, stats_, rdt_metric(sys, options_, false), refine,
                              where)),
        steering_(sys, checker, options_.step, options_.goal_steer > 0.0, where),
        shot_(steering_, sys, checker, goal, options_) {
    best_distance_ = goal_.distance(grower_.tree().point(0));
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    auto& tree = grower_.tree();
    bool done = goal_.contains(tree.point(0)) && accept(0, result);
    std::string why = done ? "goal reached" : "";
    const auto in_goal = [this](const State& x) { return goal_.contains(x); };
    while (!done) {
      why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(tree.vertex_count()), best_distance_);
      if (!why.empty()) break;
      if (refine_) next_model();
      ++stats_.iterations;
      const auto [alpha, goal_sample] = goal_biased_sample<State>(goal_, options_.goal_bias, sampler_);
      const nn::Neighbor near = grower_.nearest(alpha);  // Figure 14.19, line 3
      if (near.id < 0) {
        if (refine_ && grower_.model_count() > 1) continue;  // other models may have primitives left
        why = "no extensible point left";
        break;
      }
      const auto ext = grower_.extend(near.id, alpha, in_goal, !goal_sample);  // lines 4-6
      track_nearest(ext);
      // Section 14.3.4 step 5: a solution is declared only once the simulator confirms it.
      if (ext.stopped) {
        done = accept(ext.vertex, result);
      } else if (ext.vertex >= 0 && shot_.attempt(tree.state(ext.vertex), sampler_, stats_)) {
        done = shot_.accept(edges_to(tree, ext.vertex), tree.point(0), result, clock_.start(), options_, stats_);
      }
      if (done) why = "goal reached";
    }
    if (!done) approximate(result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(tree.vertex_count());
    stats_.swath_points = static_cast<std::uint64_t>(tree.point_count() - tree.vertex_count());
    stats_.splits = tree.splits();
    result.tree = tree.export_tree();
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

private:
  // The zig-zag of Figure 14.7: the models 0 .. top are swept up and down,
  // `resolution_iterations` iterations per visit, and each bounce at model 0 raises top by one
  // (up to max_models - 1): 0, 1, 0, 1, 2, 1, 0, 1, 2, 3, 2, ...
  void next_model() {
    if (++spent_ < options_.resolution_iterations) return;
    spent_ = 0;
    int k = grower_.model() + direction_;
    if (k < 0) {
      top_ = std::min(top_ + 1, options_.max_models - 1);
      direction_ = 1;
      k = std::min(1, top_);
    } else if (k > top_) {
      direction_ = -1;
      k = std::max(0, top_ - 1);
    }
    while (k >= grower_.model_count()) {
      auto model = discrete_time_model(sys_, options_, grower_.model_count(), where_);
      grower_.add_model(std::move(model.fixed), model.steps, model.per_extension);
    }
    if (k != grower_.model()) grower_.use_model(k);
  }

  template <class Extension>
  void track_nearest(const Extension& ext) {
    for (int id = ext.first_point; id < ext.end_point; ++id) {
      const double d = goal_.distance(grower_.tree().point(id));
      if (d < best_distance_) {
        best_distance_ = d;
        best_point_ = id;
      }
    }
  }

  // Section 14.3.4 step 5 (verify.hpp): vertex v, found in X_G, is the solution if its
  // re-simulated plan is valid and ends in X_G.
  bool accept(int v, PlanResult<S>& result) {
    const auto& tree = grower_.tree();
    return accept_solution(sys_, checker_, goal_, tree.point(0), edges_to(tree, v), options_.step, result,
                           clock_.start(), options_, stats_);
  }

  // No verified solution: the plan to the point of the graph nearest X_G (made a vertex), when it
  // is not the root.
  void approximate(PlanResult<S>& result, std::string& why) {
    if (best_point_ == 0) return;
    auto& tree = grower_.tree();
    const int end = tree.make_vertex(best_point_);
    approximate_solution(sys_, checker_, goal_, tree.point(0), edges_to(tree, end), options_.step, result, why);
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  const char* where_;
  bool refine_;
  PlannerStats stats_;
  RunClock<S> clock_;
  RandomSampler<State> sampler_;
  TreeExtender<S, Checker> grower_;
  SteeringShot<S, Checker> steering_;  // built only when goal_steer > 0
  GoalSteer<S, Checker> shot_;
  int best_point_ = 0;
  double best_distance_ = std::numeric_limits<double>::infinity();
  std::uint64_t spent_ = 0;  // iterations in the current model (refine)
  int top_ = 0;              // the highest model of the current sweep
  int direction_ = -1;       // the first move bounces at model 0 and goes up
};

/// One run of the bidirectional RDT (Section 14.3.4, Figure 14.11d; the balanced bidirectional
/// RDT of Figure 5.24 with differential constraints): a forward tree from x_I and a backward tree
/// from a state of X_G grown by reverse-time simulation (14.20). In each iteration the smaller
/// tree is extended toward alpha(i) and the other toward the new state. A point of one tree within
/// connection_tolerance of a point of the other is a connection: the gap between them is closed
/// by concatenating the forward tree's action trajectory to the point with the backward tree's
/// from its point to X_G (shifted in time), and the whole is re-simulated from x_I; it is accepted
/// only if the re-simulated trajectory is violation-free and ends in X_G ("if there is a gap, the
/// new state trajectory must be checked using the system simulator", Section 14.3.4). Where the
/// system has an exact steering function (steering.hpp) the gap is closed by the maneuver between
/// the two points instead, when it is violation-free (Section 14.4.4's BVP solver for the last
/// gap). The forward tree also stops in X_G on its own, as in the RDT.
template <System S, class Checker>
class BiRdtRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  static constexpr const char* where = "birdt";

  BiRdtRun(const S& sys, const Checker& checker, const State& x0, const Goal& goal,
           const collision::StateBounds& sample_bounds, const PlannerOptions& options)
      : sys_(sys), reversed_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_),
        topology_(metric_topology(sys.topology(), options)), sampling_(sample_topology(sys.topology(), sample_bounds, where)),
        sampler_(sampling_, options.seed),
        forward_(make_extender(sys, checker, x0, options_, sampler_, stats_, rdt_metric(sys, options_, false), false,
                               where)),
        backward_(make_extender(reversed_, checker, goal_root(), options_, sampler_, stats_, rdt_metric(sys, options_, true),
                                false, where)),
        bridge_(sys, checker, options_.step, true, where), shot_(bridge_, sys, checker, goal, options_) {
    best_distance_ = goal_.distance(forward_.tree().point(0));
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    bool done = goal_.contains(forward_.tree().point(0)) && accept(edges_to(forward_.tree(), 0), result);
    std::string why = done ? "goal reached" : "";
    const double tolerance = options_.connection_tolerance;
    const Topology& topology = topology_;
    while (!done) {
      const auto nodes = static_cast<std::uint64_t>(forward_.tree().vertex_count() + backward_.tree().vertex_count());
      why = clock_.stop_reason(stats_, nodes, best_distance_);
      if (!why.empty()) break;
      ++stats_.iterations;
      const auto [alpha, goal_sample] = goal_biased_sample<State>(goal_, options_.goal_bias, sampler_);
      // Balanced (Figure 5.24): the smaller tree explores, the other follows its new state.
      const bool forward_explores = forward_.tree().vertex_count() <= backward_.tree().vertex_count();
      State target = alpha;
      for (int turn = 0; turn < 2 && !done; ++turn) {
        const bool forward_turn = (turn == 0) == forward_explores;
        const auto near = forward_turn ? forward_.nearest(target) : backward_.nearest(target);
        if (near.id < 0) continue;
        const bool follows = turn == 1;
        const State goal_point = target;
        const auto close = [&](const State& x) { return follows && topology.distance(x, goal_point) <= tolerance; };
        if (forward_turn) {
          const auto ext = forward_.extend(
              near.id, target, [&](const State& x) { return goal_.contains(x) || close(x); }, follows || !goal_sample);
          if (ext.vertex < 0) break;
          track_nearest(ext);
          if (ext.stopped && goal_.contains(forward_.tree().state(ext.vertex))) {
            done = accept(edges_to(forward_.tree(), ext.vertex), result);
            if (done) break;
          }
          const State& reached = forward_.tree().state(ext.vertex);
          if (!ext.stopped && shot_.attempt(reached, sampler_, stats_)) {
            done = shot_.accept(edges_to(forward_.tree(), ext.vertex), forward_.tree().point(0), result,
                                clock_.start(), options_, stats_);
            if (done) break;
          }
          done = connect(ext, true, result);
          target = forward_.tree().state(ext.vertex);
        } else {
          const auto ext = backward_.extend(near.id, target, close, follows || !goal_sample);
          if (ext.vertex < 0) break;
          done = connect(ext, false, result);
          target = backward_.tree().state(ext.vertex);
        }
      }
    }
    if (done) why = "goal reached";
    else approximate(result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(forward_.tree().vertex_count() + backward_.tree().vertex_count());
    stats_.swath_points = static_cast<std::uint64_t>(forward_.tree().point_count() + backward_.tree().point_count()) -
                          stats_.nodes;
    stats_.splits = forward_.tree().splits() + backward_.tree().splits();
    result.tree = merged_tree();
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

private:
  // The backward tree's root: the centre of X_G when it is a valid state, else the first valid
  // state drawn in X_G (at most 1000 draws, from a generator of its own so that the planner's
  // sequence does not depend on it).
  State goal_root() const {
    State c = zero_vector<State>(sys_.state_dim());
    for (int i = 0; i < sys_.state_dim(); ++i) c(i) = goal_.center()(i);
    sys_.topology().normalize(c);
    if (checker_.is_valid(c)) return c;
    RandomSampler<State> draw(sampling_, options_.seed ^ 0x9e3779b97f4a7c15ULL);
    for (int k = 0; k < 1000; ++k) {
      const State x = sample_goal<State>(goal_, draw);
      if (goal_.contains(x) && checker_.is_valid(x)) return x;
    }
    check::fail(where, "found no valid state in the goal region for the backward tree (1000 draws)");
  }

  template <class Extension>
  void track_nearest(const Extension& ext) {
    for (int id = ext.first_point; id < ext.end_point; ++id) {
      const double d = goal_.distance(forward_.tree().point(id));
      if (d < best_distance_) {
        best_distance_ = d;
        best_point_ = id;
      }
    }
  }

  // The new points of an extension of one tree against the other: the first pair within the
  // connection tolerance whose concatenated plan verifies ends the search.
  template <class Extension>
  bool connect(const Extension& ext, bool from_forward, PlanResult<S>& result) {
    for (int id = ext.first_point; id < ext.end_point; ++id) {
      const State& x = from_forward ? forward_.tree().point(id) : backward_.tree().point(id);
      const nn::Neighbor other = from_forward ? backward_.tree().nearest(x) : forward_.tree().nearest(x);
      if (other.id < 0 || other.distance > options_.connection_tolerance) continue;
      const int f = forward_.tree().make_vertex(from_forward ? id : other.id);
      const int b = backward_.tree().make_vertex(from_forward ? other.id : id);
      auto edges = edges_to(forward_.tree(), f);
      // The backward tree's edge into w, integrated in reverse time from parent(w), is the motion
      // from w to parent(w) under the same action forward in time: walk from b to the root.
      std::vector<std::pair<Action, int>> back;
      const auto& bt = backward_.tree();
      for (int w = b; bt.vertex(w).parent >= 0; w = bt.vertex(w).parent)
        back.emplace_back(bt.vertex(w).action, bt.vertex(w).steps);
      // With a steering function the gap is closed exactly when the maneuver between the two
      // points is free: a gap left open grows along the backward trajectory (a car's heading
      // error turns into a lateral one) and mostly misses a small X_G.
      if (bridge_.enabled() && bridge_.attempt(forward_.tree().state(f), bt.state(b), stats_)) {
        auto controls = edge_controls(edges, options_.step);
        bridge_.maneuver().append_to(controls);
        controls.append(edge_controls(back, options_.step));
        if (accept_controls(sys_, checker_, goal_, forward_.tree().point(0), std::move(controls), options_.step, result,
                            clock_.start(), options_, stats_))
          return true;
        continue;
      }
      edges.insert(edges.end(), back.begin(), back.end());
      if (accept(edges, result)) return true;  // else the gap did not close: the search goes on
    }
    return false;
  }

  bool accept(const std::vector<std::pair<Action, int>>& edges, PlanResult<S>& result) {
    return accept_solution(sys_, checker_, goal_, forward_.tree().point(0), edges, options_.step, result,
                           clock_.start(), options_, stats_);  // verify.hpp
  }

  void approximate(PlanResult<S>& result, std::string& why) {
    if (best_point_ == 0) return;
    auto& tree = forward_.tree();
    const int end = tree.make_vertex(best_point_);
    approximate_solution(sys_, checker_, goal_, tree.point(0), edges_to(tree, end), options_.step, result, why);
  }

  // Both trees in one PlanTree: the forward tree's vertices, then the backward tree's (its root
  // has parent -1 too). A backward edge into w is integrated in reverse time from its parent; its
  // swath runs from the parent toward w.
  PlanTree<State, Action> merged_tree() const {
    PlanTree<State, Action> t = forward_.tree().export_tree();
    append_tree(t, backward_.tree().export_tree());
    return t;
  }

  const S& sys_;
  ReversedSystem<S> reversed_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  PlannerStats stats_;
  RunClock<S> clock_;
  Topology topology_;
  Topology sampling_;  // the topology bounded by the sample bounds
  RandomSampler<State> sampler_;
  TreeExtender<S, Checker> forward_;
  TreeExtender<ReversedSystem<S>, Checker> backward_;
  SteeringShot<S, Checker> bridge_;  // closes the gap of a connection exactly, when S can steer
  GoalSteer<S, Checker> shot_;       // shoots with bridge_
  int best_point_ = 0;
  double best_distance_ = std::numeric_limits<double>::infinity();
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
  const auto x0 = detail::checked_start(sys, checker, start, goal, options, "rdt");
  detail::RdtRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options, false, "rdt");
  return run.run();
}

/// The resolution-complete RDT (Section 14.4.3, "Ensuring resolution completeness"; planner name
/// "rrt-rc"): the RDT whose discrete-time model is varied during execution in the zig-zag of
/// Figure 14.7 over models k = 0 .. max_models - 1 with Delta t / 2^k and, for an infinite U, a
/// grid of 2^k + 1 values per coordinate of U (options.resolution_iterations iterations per
/// visit). Each model keeps its own "never the same primitive twice" marks, so every primitive of
/// every model is eventually tried from every point. Throws as rdt ("rdt-rc: ...").
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> rdt_resolution_complete(const S& sys, const Checker& checker, const typename S::State& start,
                                      const Goal& goal, const collision::StateBounds& sample_bounds,
                                      const PlannerOptions& options = {}) {
  const auto x0 = detail::checked_start(sys, checker, start, goal, options, "rdt-rc");
  detail::RdtRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options, true, "rdt-rc");
  return run.run();
}

/// The bidirectional RDT with gap closing (detail::BiRdtRun; planner name "birrt"). The result's
/// tree holds both trees (PlanTree: the backward tree's vertices follow the forward tree's).
/// Throws as rdt ("birdt: ..."), and when no valid state of X_G is found for the backward tree.
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> rdt_bidirectional(const S& sys, const Checker& checker, const typename S::State& start,
                                const Goal& goal, const collision::StateBounds& sample_bounds,
                                const PlannerOptions& options = {}) {
  const auto x0 = detail::checked_start(sys, checker, start, goal, options, "birdt");
  detail::BiRdtRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options);
  return run.run();
}

}  // namespace kinoplan::planners
