#pragma once
/// \file common.hpp
/// What every planner of `kinoplan::planners` shares: the options (seed, limits, cancellation,
/// the discrete-time model of Section 14.2.2: primitive duration Delta t and integration step h),
/// the statistics, and the result (Section 14.3.4, step 5: the plan is an action trajectory,
/// re-simulated from x_I and re-checked before it is returned).

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kinoplan::planners {

/// The local planning method (LPM, Section 14.3.4 step 3) of the RDT (Section 14.4.3).
enum class LocalPlanner {
  /// Apply every candidate control (U_d, or a grid of U, plus `random_controls` random ones) for
  /// Delta t and keep the one whose state comes nearest to the sample alpha(i) (Section 14.4.3:
  /// "applying all u in U over time Delta t and selecting the one that minimizes rho(x_r,
  /// alpha(i))"); a primitive of U_d is never applied twice from the same point.
  best_control,
  /// Apply one uniformly random control for Delta t (the planner name "rrt-random").
  random_control,
};

/// What a running planner reports to PlannerOptions::progress (about every progress_interval
/// seconds, and once at the end with `finished` set).
struct PlannerProgress {
  std::uint64_t iterations = 0;  ///< samples drawn so far
  std::uint64_t nodes = 0;       ///< vertices of the search graph
  double time = 0.0;             ///< seconds since the planner started
  double time_limit = 0.0;       ///< the option, for a progress bar
  /// Cost of the best verified solution so far (+infinity before the first).
  double best_cost = std::numeric_limits<double>::infinity();
  /// Goal::distance of the state of the graph nearest X_G (0 once a solution is found).
  double goal_distance = std::numeric_limits<double>::infinity();
  bool finished = false;
};

/// One verified solution found by a planner: when (seconds since the start) and its cost. The
/// anytime planners (SST, RRT*) record every improvement; the others their single solution.
struct SolutionRecord {
  double time = 0.0;
  double cost = 0.0;
};

/// Options of the sampling-based planners. Every field is validated by `validate` (called by the
/// planners), which throws kinoplan::invalid_argument "<planner>: <option> <reason>".
struct PlannerOptions {
  /// Seed of the planner's only random number generator: the same seed, problem and options give
  /// the same result (except where the time limit or cancellation cuts a run short).
  std::uint64_t seed = 0;
  /// Wall-clock limit in seconds (> 0, may be +infinity), checked once per iteration.
  double time_limit = 1.0;
  /// Iteration limit (> 0): one iteration = one sample alpha(i) (Figure 14.19, line 2).
  std::uint64_t max_iterations = std::numeric_limits<std::uint64_t>::max();
  /// Optional flag set by another thread to stop the planner; read (relaxed) every iteration.
  const std::atomic<bool>* cancel = nullptr;
  /// Probability in [0, 1] that alpha(i) is drawn inside X_G instead of the sample bounds.
  double goal_bias = 0.05;
  /// Delta t > 0: the duration of one motion primitive (Section 14.2.2), a multiple of `step`.
  double primitive_duration = 0.5;
  /// h > 0: the fixed integration step (RK4, (14.18)); edges are integrated, split and
  /// collision-checked at multiples of h from their start.
  double step = 0.05;
  /// The LPM.
  LocalPlanner local_planner = LocalPlanner::best_control;
  /// At most this many of the fixed candidates (U_d or the grid) are applied per extension (> 0):
  /// when more are untried, a random subset of this size is (a grid over a 6-D action box has 729
  /// elements). The default leaves small U_d (cars: 6, differential drive: 4) whole.
  int max_candidates = 32;
  /// When U has no U_d (the candidates are the grid of the box U, e.g. 3^6 = 729 controls for six
  /// thrusters), this many of the untried grid controls, drawn at random, are applied per
  /// extension (>= 0); 0 = automatic, max(3, dim U). Measured (kinoplan-bench plan,
  /// docs/planners.md): trying all of a large grid costs more than the better extension gains (3
  /// halved the point mass's and the spacecraft's planning times); 3 suits the 2-D controls of
  /// the point mass and the second-order car (6 is 1.1x and 1.25x slower there), 6 the
  /// spacecraft's six thrusters (1.35x faster than 3).
  int grid_candidates = 0;

  /// grid_candidates, or when 0 the automatic max(3, action_dim).
  int grid_candidates_for(int action_dim) const { return grid_candidates > 0 ? grid_candidates : std::max(3, action_dim); }
  /// Random controls tried in addition to U_d per extension (best_control only; >= 0). They are
  /// fresh each time, so a point never runs out of primitives when this is positive.
  int random_controls = 0;
  /// Fraction in (0, 1] of the collision-free prefix kept when a primitive runs into X_obs: the
  /// advice of Section 14.4.3 (L2358) to "travel only part of the way (perhaps half) to the
  /// boundary" (at least one step is kept; a primitive whose first step collides fails).
  double obstacle_fraction = 0.5;
  /// Clip each primitive at the integration step nearest to alpha(i) (Section 14.4.3: "the
  /// trajectory may even be clipped early to avoid overshooting alpha(i)"); candidates are then
  /// ranked by the nearest state along them instead of their end state. Only at the indexed
  /// states (multiples of swath_stride): an edge ending elsewhere would end at a point NEAREST
  /// never returns, so with the automatic stride of a grid U (the primitive's length) primitives
  /// stay whole. Not toward the samples drawn in X_G (goal_bias): the point nearest a small X_G is
  /// extended again and again, and clipped primitives pile up short edges at the closest approach
  /// instead of driving past it on their whole length. Measured with kinoplan-bench plan
  /// (docs/planners.md).
  bool clip_at_sample = true;
  /// Resolution of the RDT family's indexed swath (tree.hpp): along each edge the states at
  /// multiples of this many steps from its start are the candidates for NEAREST (>= 0). 0 =
  /// automatic: every step for rrt-rc (its models shorten the primitives), half the primitive's
  /// length when the system gives U_d (a vertex runs out of untried primitives, and the middle
  /// of its edges keeps the tree extensible), else (a grid of a continuous U, or random
  /// controls) the primitive's length: the ends of whole primitives, not the ends of edges cut
  /// short by an obstacle, from which extensions mostly collide. Measured with kinoplan-bench
  /// plan (docs/planners.md): against every step, half the primitive is 4x faster on the
  /// corridors and 1.3x on parking; the primitive's length is 2.2x faster on the point mass and
  /// 2.6x on the spacecraft.
  int swath_stride = 0;
  /// When true, the RDT family (rrt, rrt-random, birrt, rrt-rc) measures nearness with the
  /// system's exact optimal-curve cost where there is one (Dubins or Reeds-Shepp length of the
  /// simple car, Balkcom-Mason time of the differential drive in wheel form: planners/metric.hpp);
  /// else with the weighted topology metric. Off by default: measured with kinoplan-bench plan
  /// (docs/planners.md), the curves cut the RDT's iterations on parallel parking 15-fold but cost
  /// more per iteration than they save on every scenario of the cars suite.
  bool curve_metric = false;
  /// When true, the weighted topology metric of nearest-neighbour queries, LPM scores, SST's
  /// radii and birrt's connection tolerance adds up the L2 distances of its blocks (runs of real
  /// coordinates of equal weight, each angle, each quaternion) instead of taking one L2 norm over
  /// all coordinates: OMPL's compound-space distance, for a comparison with OMPL's planners on
  /// the same metric (MetricCombination::block_sum; kinoplan-bench plan --ompl-metric). Not with
  /// curve_metric.
  bool block_sum_metric = false;
  /// With a curve metric: the nearest point of the swath under the curve is sought among this
  /// many nearest under the topology metric (approximate); 0 = exact (KdTree::nearest_dominating).
  int curve_candidates = 0;
  /// RDT family (rrt, rrt-random, birrt, rrt-rc), systems with an exact steering function only
  /// (Dubins / Reeds-Shepp car, differential drive in wheel form, double integrator): the
  /// probability in [0, 1] that a new vertex of the forward tree tries the exact maneuver to the
  /// centre of X_G, which ends the search when it is violation-free (planners/goal_steer.hpp).
  /// Ignored by systems without one. 0 turns it off.
  double goal_steer = 0.0;
  /// Called by the planner's thread about every `progress_interval` seconds and once when it
  /// returns (for progress bars; may be empty). It must not throw.
  std::function<void(const PlannerProgress&)> progress;
  /// Seconds between two progress reports (> 0).
  double progress_interval = 0.1;
  /// Called by the planner's thread with each verified solution (an anytime planner: each
  /// improvement) as it is found (may be empty). It must not throw.
  std::function<void(const SolutionRecord&)> on_solution;
  /// SST (sst.hpp): delta_BN > 0, the radius of the best-near selection among the active nodes
  /// (topology metric; OMPL's default is 0.2, ours measured on the built-in scenarios, see
  /// docs/planners.md "SST's radii").
  double selection_radius = 0.7;
  /// SST: delta_s > 0, the radius of the witness set's regions, within which only the node of
  /// least cost-to-come stays active (topology metric; OMPL's default is 0.1).
  double pruning_radius = 0.15;
  /// Anytime planners (SST, rrt*-steer): return at the first verified solution instead of
  /// improving it until the time or iteration limit.
  bool stop_at_first_solution = false;
  /// Steering planners (steer.hpp): an edge toward a sample is cut after this duration (> 0; the
  /// step size eta of RRT and RRT*; +infinity connects all the way). PRM: longer edges are not
  /// tried.
  double max_edge_duration = std::numeric_limits<double>::infinity();
  /// EST (est.hpp): edge length of the cells of the density grid over the projection of the
  /// state (> 0), or 0 for 1/20 of each projected coordinate's sample range.
  double density_cell_size = 0.0;
  /// Bidirectional RDT ("birrt"): a point of one tree within this distance (topology metric, > 0)
  /// of a point of the other is a connection; the gap is closed by concatenating the action
  /// trajectories and re-simulating from x_I (Section 14.3.4).
  double connection_tolerance = 0.1;
  /// Resolution-complete RDT ("rrt-rc"): iterations spent in one discrete-time model before the
  /// zig-zag of Figure 14.7 moves to the next (> 0).
  std::uint64_t resolution_iterations = 250;
  /// Resolution-complete RDT: the number of discrete-time models (>= 1): model k has Delta t / 2^k
  /// (at least one step h) and, for an infinite U, a grid of 2^k + 1 values per coordinate of U.
  int max_models = 6;
  /// Lattice search (lattice.hpp): 0 A* with the minimum-time lower bound, 1 Dijkstra,
  /// 2 breadth-first.
  int lattice_search = 0;
  /// Lattice search: the times Delta t is halved when the search exhausts the lattice without a
  /// solution (>= 0; resolution completeness, Section 14.4.1).
  int max_refinements = 4;
  /// Lattice search: M >= 1; M > 1 makes the speed-adaptive ("conveyor belt") lattice of
  /// Implementation 10, whose step at a vertex is m Delta t / M with the largest m <= M that
  /// keeps the edge about as long as a nominal one (1: the uniform lattice of step Delta t).
  int lattice_subdivisions = 1;
  /// Lattice search: K >= 1 action levels per side and axis, U_d = {-K, ..., K} a_i / K (an
  /// enlarged U_d, Section 14.4.2; the lattice's units shrink by K), or 0 = automatic: 1 for a
  /// chain of integrators (U_d = {-a_i, 0, a_i}), 4 for a fully actuated mechanical system
  /// (the acceleration grid of Figure 14.15a).
  int lattice_action_levels = 0;
  /// Cell-based search (cell.hpp): cells per coordinate of the cubical partition of X at the
  /// first resolution (>= 1; each refinement doubles it).
  int cells_per_axis = 64;
  /// Motion-primitive lattice (lattice_primitives.hpp): the number of headings K (a multiple of 4).
  int lattice_headings = 72;
  /// Motion-primitive lattice: the cell side r in m (> 0), or 0 = automatic (from the goal's
  /// tolerance, at most a quarter of the turning radius; see lattice_primitives.hpp).
  double lattice_resolution = 0.0;
  /// Motion-primitive lattice: the weight w >= 1 of weighted A* (f = g + w h; 1 is A*); with
  /// lattice_anytime, ARA*'s first weight.
  double lattice_weight = 1.5;
  /// Motion-primitive lattice: the cost factor (>= 1) of the backward primitives of a car with
  /// reverse gear.
  double lattice_reverse_cost = 2.0;
  /// Motion-primitive lattice: ARA* (the weight lowered by 0.5 after each plan, down to 1 or the
  /// time limit) instead of one weighted A* search with analytic expansion.
  bool lattice_anytime = false;

  /// The number of integration steps in a primitive, Delta t / h.
  int primitive_steps() const { return static_cast<int>(std::llround(primitive_duration / step)); }

  /// Throws kinoplan::invalid_argument naming `where` and the option on a bad value.
  void validate(std::string_view where) const {
    if (std::isnan(time_limit) || !(time_limit > 0.0))
      check::fail(where, "time_limit must be positive, got " + check::format_number(time_limit));
    if (max_iterations == 0) check::fail(where, "max_iterations must be positive, got 0");
    if (std::isnan(goal_bias) || goal_bias < 0.0 || goal_bias > 1.0)
      check::fail(where, "goal_bias must lie in [0, 1], got " + check::format_number(goal_bias));
    check::positive(primitive_duration, where, "primitive_duration");
    check::positive(step, where, "step");
    const double ratio = primitive_duration / step;
    const double n = std::round(ratio);
    if (!(n >= 1.0) || std::abs(ratio - n) > 1e-9 * n)
      check::fail(where, "primitive_duration (" + check::format_number(primitive_duration) +
                             ") must be a positive integer multiple of step (" + check::format_number(step) +
                             ")");
    if (n > 1e7)
      check::fail(where, "primitive_duration / step = " + check::format_number(n) + " steps is too many");
    if (max_candidates < 1)
      check::fail(where, "max_candidates must be positive, got " + std::to_string(max_candidates));
    if (grid_candidates < 0)
      check::fail(where, "grid_candidates must be non-negative (0: automatic), got " + std::to_string(grid_candidates));
    if (std::isnan(goal_steer) || goal_steer < 0.0 || goal_steer > 1.0)
      check::fail(where, "goal_steer must lie in [0, 1], got " + check::format_number(goal_steer));
    if (swath_stride < 0)
      check::fail(where, "swath_stride must be non-negative (0: automatic), got " + std::to_string(swath_stride));
    if (curve_metric && block_sum_metric)
      check::fail(where, "curve_metric and block_sum_metric exclude each other (the curve costs bound the L2 metric)");
    if (curve_candidates < 0)
      check::fail(where, "curve_candidates must be non-negative (0: exact nearest), got " +
                             std::to_string(curve_candidates));
    if (random_controls < 0)
      check::fail(where, "random_controls must be non-negative, got " + std::to_string(random_controls));
    if (random_controls > 1000)
      check::fail(where, "random_controls must be at most 1000, got " + std::to_string(random_controls));
    if (std::isnan(obstacle_fraction) || !(obstacle_fraction > 0.0) || obstacle_fraction > 1.0)
      check::fail(where, "obstacle_fraction must lie in (0, 1], got " + check::format_number(obstacle_fraction));
    check::positive(progress_interval, where, "progress_interval");
    check::positive(connection_tolerance, where, "connection_tolerance");
    if (resolution_iterations == 0) check::fail(where, "resolution_iterations must be positive, got 0");
    if (max_models < 1 || max_models > 16)
      check::fail(where, "max_models must lie in [1, 16], got " + std::to_string(max_models));
    if (lattice_subdivisions < 1 || lattice_subdivisions > 64)
      check::fail(where, "lattice_subdivisions must lie in [1, 64], got " + std::to_string(lattice_subdivisions));
    if (lattice_action_levels < 0 || lattice_action_levels > 64)
      check::fail(where, "lattice_action_levels must lie in [0, 64] (0: automatic), got " +
                             std::to_string(lattice_action_levels));
    if (lattice_search < 0 || lattice_search > 2)
      check::fail(where, "lattice_search must be 0 (A*), 1 (Dijkstra) or 2 (breadth-first), got " +
                             std::to_string(lattice_search));
    if (cells_per_axis < 1 || cells_per_axis > (1 << 20))
      check::fail(where, "cells_per_axis must lie in [1, 2^20], got " + std::to_string(cells_per_axis));
    if (lattice_headings < 4 || lattice_headings % 4 != 0 || lattice_headings > 4096)
      check::fail(where, "lattice_headings must be a multiple of 4 in [4, 4096], got " + std::to_string(lattice_headings));
    if (!std::isfinite(lattice_resolution) || lattice_resolution < 0.0)
      check::fail(where, "lattice_resolution must be finite and non-negative (0: automatic), got " +
                             check::format_number(lattice_resolution));
    if (!std::isfinite(lattice_weight) || !(lattice_weight >= 1.0))
      check::fail(where, "lattice_weight must be >= 1 and finite, got " + check::format_number(lattice_weight));
    if (!std::isfinite(lattice_reverse_cost) || !(lattice_reverse_cost >= 1.0))
      check::fail(where, "lattice_reverse_cost must be >= 1 and finite, got " +
                             check::format_number(lattice_reverse_cost));
    if (max_refinements < 0 || max_refinements > 20)
      check::fail(where, "max_refinements must lie in [0, 20], got " + std::to_string(max_refinements));
    if (std::isnan(max_edge_duration) || !(max_edge_duration > 0.0))
      check::fail(where, "max_edge_duration must be positive (may be +infinity), got " +
                             check::format_number(max_edge_duration));
    if (!std::isfinite(selection_radius) || !(selection_radius > 0.0))
      check::fail(where, "selection_radius must be positive and finite, got " + check::format_number(selection_radius));
    if (!std::isfinite(pruning_radius) || !(pruning_radius > 0.0))
      check::fail(where, "pruning_radius must be positive and finite, got " + check::format_number(pruning_radius));
    if (!std::isfinite(density_cell_size) || density_cell_size < 0.0)
      check::fail(where, "density_cell_size must be finite and non-negative (0: automatic), got " +
                             check::format_number(density_cell_size));
    if (local_planner != LocalPlanner::best_control && local_planner != LocalPlanner::random_control)
      check::fail(where, "local_planner is not a LocalPlanner value");
  }
};

/// The system's topology measured as the options say (PlannerOptions::block_sum_metric).
inline Topology metric_topology(Topology topology, const PlannerOptions& options) {
  topology.set_combination(options.block_sum_metric ? MetricCombination::block_sum : MetricCombination::euclidean);
  return topology;
}

/// Counters of one planner run.
struct PlannerStats {
  std::uint64_t iterations = 0;        ///< samples alpha(i) drawn
  std::uint64_t nodes = 0;             ///< vertices of the search graph at the end
  std::uint64_t swath_points = 0;      ///< intermediate states stored (excluding vertices)
  std::uint64_t propagations = 0;      ///< integration steps (of length h)
  std::uint64_t collision_checks = 0;  ///< checker calls (segment_valid, is_valid)
  std::uint64_t splits = 0;            ///< edges split (Figure 14.20)
  /// Goal vertices whose re-simulated plan was refused (ends just outside X_G by rounding, or
  /// invalid); the search went on after each.
  std::uint64_t rejected_solutions = 0;
  /// Exact maneuvers to the centre of X_G tried from new vertices (PlannerOptions::goal_steer).
  std::uint64_t goal_shots = 0;
  double time = 0.0;                   ///< seconds from the start of planning to the return
};

/// The search graph for plotting: vertex states, parent indices (-1 for the root), the action
/// and duration of the edge into each vertex (the root's: zero action, duration 0) and, for the
/// edge into each vertex v, its intermediate states at the integration steps (excluding both
/// ends): swath[swath_begin[v] .. swath_begin[v + 1]).
template <class State, class Action>
struct PlanTree {
  std::vector<State> states;
  std::vector<int> parents;
  std::vector<Action> actions;
  std::vector<double> durations;
  std::vector<State> swath;
  std::vector<std::size_t> swath_begin;  ///< size states.size() + 1
};

/// The result of a planner.
///
/// - `solved`: a plan is returned that was re-simulated from x_I (`trajectory`) and re-checked
///   by the validity checker (trajectory_valid); `exact` when its final state also lies in X_G.
///   An approximate plan (solved && !exact) ends at the point of the graph nearest X_G (by
///   Goal::distance).
/// - A goal vertex becomes the solution only if its re-simulated plan passes the re-check
///   (Section 14.3.4: "If it is verified by the system simulator that x~(x_I, u~) is
///   violation-free and the final state still lies in X_G, then a solution can be declared");
///   otherwise the search continues (stats.rejected_solutions counts these).
/// - `solved` is false when the graph holds only x_I, or when the re-check of the approximate
///   plan failed (`message` says so).
/// - `controls`: the action trajectory root -> final vertex (consecutive equal actions merged);
///   `cost` = its duration; `time` = stats.time.
template <System S>
struct PlanResult {
  using State = typename S::State;
  bool solved = false;
  bool exact = false;
  ActionTrajectoryOf<S> controls;
  TrajectoryOf<S> trajectory;
  double cost = std::numeric_limits<double>::infinity();
  double time = 0.0;
  /// Goal::distance of the final state (0 for an exact solution).
  double goal_distance = std::numeric_limits<double>::infinity();
  PlannerStats stats;
  PlanTree<State, typename S::Action> tree;
  /// Every verified solution in the order found (time, cost): one for the RDT; the improving
  /// sequence for anytime planners. The last is the returned plan.
  std::vector<SolutionRecord> solutions;
  /// Why the planner stopped: "goal reached", "time limit", "iteration limit", "cancelled",
  /// "no extensible point left", or a verification failure.
  std::string message;
};

namespace detail {

/// The topology used to sample alpha(i): the system's, with each real coordinate bounded by
/// `bounds` (finite, lower <= upper, of the state's dimension; angles and quaternion blocks keep
/// their own ranges, whatever the bounds say of them).
inline Topology sample_topology(const Topology& system, const collision::StateBounds& bounds, std::string_view where) {
  check::dimension(bounds.lower.size(), system.dim(), where, "sample_bounds.lower");
  check::dimension(bounds.upper.size(), system.dim(), where, "sample_bounds.upper");
  Topology out = system;
  for (int i = 0; i < system.dim(); ++i) {
    if (system.kind(i) != CoordinateKind::real) continue;
    const double lo = bounds.lower(i), hi = bounds.upper(i);
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo <= hi))
      check::fail(where, "sample_bounds must be finite with lower <= upper, coordinate " + std::to_string(i) +
                             " is [" + check::format_number(lo) + ", " + check::format_number(hi) + "]");
    out.set_real(i, lo, hi);
  }
  return out;
}

/// Calls PlannerOptions::progress at most every progress_interval seconds (`report`) and once at
/// the end (`finish`). Shared by the planners so that they all report alike.
class ProgressReporter {
public:
  explicit ProgressReporter(const PlannerOptions& options) : options_(options) {}

  /// `time`: seconds since the start of planning.
  void report(double time, std::uint64_t iterations, std::uint64_t nodes, double best_cost, double goal_distance) {
    if (!options_.progress || time < next_) return;
    next_ = time + options_.progress_interval;
    options_.progress(make(time, iterations, nodes, best_cost, goal_distance, false));
  }
  void finish(double time, std::uint64_t iterations, std::uint64_t nodes, double best_cost, double goal_distance) {
    if (options_.progress) options_.progress(make(time, iterations, nodes, best_cost, goal_distance, true));
  }

private:
  PlannerProgress make(double time, std::uint64_t iterations, std::uint64_t nodes, double best_cost,
                       double goal_distance, bool finished) const {
    PlannerProgress p;
    p.iterations = iterations;
    p.nodes = nodes;
    p.time = time;
    p.time_limit = options_.time_limit;
    p.best_cost = best_cost;
    p.goal_distance = goal_distance;
    p.finished = finished;
    return p;
  }

  const PlannerOptions& options_;
  double next_ = 0.0;
};

}  // namespace detail
}  // namespace kinoplan::planners

namespace kinoplan::planners {

/// What the planners need of a validity checker (collision/validity.hpp,
/// collision/validity3d.hpp): `is_valid(x)`, `segment_valid(x0, x1)` (both ends valid and the
/// motion between them collision-free, with the clearance certificate of collision/segment.hpp)
/// and `trajectory_valid(x~)` for the final re-check.
template <class C, class S>
concept PlanningChecker = System<S> && requires(const C& checker, const typename S::State& x,
                                                const TrajectoryOf<S>& trajectory) {
  { checker.is_valid(x) } -> std::convertible_to<bool>;
  { checker.segment_valid(x, x) } -> std::convertible_to<bool>;
  { checker.trajectory_valid(trajectory).valid } -> std::convertible_to<bool>;
};

}  // namespace kinoplan::planners
