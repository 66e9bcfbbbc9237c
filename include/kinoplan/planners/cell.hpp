#pragma once
/// \file cell.hpp
/// Cell-based search (Section 14.4.2, Figure 14.17; Barraquand and Latombe's dynamic
/// programming method, generalised as the book does): a systematic search of the discrete-time
/// reachability graph in which each cell of a cubical partition of X holds at most one vertex.
///
///     CELL_BASED_SEARCH(x_I, X_G)                                       Figure 14.17
///       Q.insert(x_I); G.init(x_I); mark cell(x_I) visited
///       while Q != {} and X_G not reached
///         x_cur <- Q.pop()                                   least cost (time) first
///         for each (u~_t, x) in REACHED(x_cur)               each u in U_d over Delta t
///           if cell(x) is unvisited
///             Q.insert(x); G.add_vertex(x); G.add_edge(u~_t); mark cell(x) visited
///
/// - The partition: each real coordinate's sample interval and each angle's circle are split
///   into `cells_per_axis` equal cells (a quaternion block's four components over [-1, 1] after
///   the sign that makes the first nonzero one positive); visited cells are kept in a hash table
///   (the book's alternative to the exponential array), keyed by the cell's mixed-radix number.
/// - REACHED(x): each u of U_d (the system's finite U_d, else the grid of 3 values per action
///   coordinate) held for Delta t = primitive_duration, integrated by RK4 at step h; a motion is
///   kept only if every step is violation-free (the checker's valid_prefix), and it is cut at its
///   first state in X_G, which ends the search when its re-simulated plan passes the re-check
///   (Section 14.3.4). States outside the sample bounds are not part of X here.
/// - Q is ordered by cost = time from x_I; every edge lasts Delta t (or less when cut at X_G), so
///   this is Dijkstra's order and, up to those last edges, breadth-first.
/// - Resolution issues (Section 14.4.2): when Q empties without reaching X_G, the search starts
///   again with the cells halved, Delta t halved (at least one step h) and U_d refined (the grid of
///   2^k + 1 values per coordinate of a continuous U, as the resolution-complete RDT does), up to
///   max_refinements times.
///
/// Deterministic (no randomness; ties in Q go to the older vertex).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/extend.hpp"
#include "kinoplan/planners/lattice.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan::planners {
namespace detail {

/// One run of the cell-based search of cell.hpp.
template <System S, class Checker>
class CellSearchRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  static constexpr const char* where = "cell";

  CellSearchRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
                const collision::StateBounds& bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_), x0_(start),
        topology_(sample_topology(sys.topology(), bounds, where)) {}

  PlanResult<S> run() {
    PlanResult<S> result;
    std::string why;
    for (int level = 0; level <= options_.max_refinements; ++level) {
      why = search(level, result);
      if (result.exact || why != "cells exhausted") break;
    }
    if (!result.exact && best_vertex_ > 0)
      approximate_solution(sys_, checker_, goal_, x0_, node_edges(vertices_, best_vertex_), options_.step, result,
                           why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(vertices_.size());
    result.tree = export_primitive_tree<S>(
        sys_, options_.step, static_cast<int>(vertices_.size()),
        [this](int v) { return vertices_[static_cast<std::size_t>(v)].state; },
        [this](int v) { return vertices_[static_cast<std::size_t>(v)].parent; },
        [this](int v) { return vertices_[static_cast<std::size_t>(v)].action; },
        [this](int v) { return vertices_[static_cast<std::size_t>(v)].steps; });
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

  /// The cells per axis of the last resolution searched.
  int cells_per_axis() const { return cells_; }
  /// The cell number of x at the last resolution (two states share a cell iff equal numbers).
  std::uint64_t cell_of(const State& x) const { return cell_key(x); }
  /// The vertices of the last resolution's search graph.
  std::vector<State> vertex_states() const {
    std::vector<State> out;
    for (const Vertex& v : vertices_) out.push_back(v.state);
    return out;
  }

private:
  struct Vertex {
    State state;
    Action action;  // held along the edge from the parent
    int parent = -1;
    int steps = 0;  // the edge lasts steps * h
  };

  std::string search(int level, PlanResult<S>& result) {
    vertices_.clear();
    visited_.clear();
    best_vertex_ = -1;
    cells_ = options_.cells_per_axis << level;
    check_cell_count();
    const DiscreteTimeModel<Action> model = discrete_time_model(sys_, options_, level, where);
    const int steps = model.steps;
    path_.assign(static_cast<std::size_t>(steps + 1), x0_);
    Vertex root;
    root.state = x0_;
    root.action = zero_vector<Action>(sys_.action_dim());
    vertices_.push_back(root);
    visited_.insert(cell_key(x0_), 0);
    best_distance_ = std::min(best_distance_, goal_.distance(x0_));
    best_vertex_ = 0;
    if (goal_.contains(x0_) && accept(0, result)) return "goal reached";
    std::deque<int> queue{0};
    RK4 integrator;
    while (!queue.empty()) {
      const std::string why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(vertices_.size()), best_distance_);
      if (!why.empty()) return why;
      const int current = queue.front();
      queue.pop_front();
      ++stats_.iterations;
      // A copy: vertices_ grows (and may move) while x_cur's successors are added.
      const State from = vertices_[static_cast<std::size_t>(current)].state;
      for (const Action& u : model.fixed) {  // REACHED(x_cur)
        path_[0] = from;
        integrator.integrate(sys_, from, u, steps * options_.step, steps,
                             [this](int k, const State& xk) { path_[static_cast<std::size_t>(k)] = xk; });
        stats_.propagations += static_cast<std::uint64_t>(steps);
        int kept = steps;
        bool in_goal = false;
        for (int k = 1; k <= steps; ++k) {
          sys_.topology().normalize(path_[static_cast<std::size_t>(k)]);
          if (!in_goal && goal_.contains(path_[static_cast<std::size_t>(k)])) {
            kept = k;
            in_goal = true;
          }
        }
        const State& x = path_[static_cast<std::size_t>(kept)];
        if (!in_goal && (!in_bounds(x) || visited_.find(cell_key(x)) >= 0)) continue;
        const int valid = valid_prefix(checker_, path_.data(), kept);
        stats_.collision_checks += static_cast<std::uint64_t>(std::min(std::max(valid, 0) + 1, kept));
        if (valid < kept) continue;
        Vertex vertex;
        vertex.state = x;
        vertex.action = u;
        vertex.parent = current;
        vertex.steps = kept;
        vertices_.push_back(vertex);
        const int id = static_cast<int>(vertices_.size()) - 1;
        const double d = goal_.distance(x);
        if (d < best_distance_) {
          best_distance_ = d;
          best_vertex_ = id;
        }
        if (in_goal) {
          if (accept(id, result)) return "goal reached";
          continue;  // rounding put the re-simulated plan just outside X_G: go on
        }
        visited_.insert(cell_key(x), id);
        queue.push_back(id);
      }
    }
    return "cells exhausted";
  }

  bool accept(int v, PlanResult<S>& result) {
    return accept_solution(sys_, checker_, goal_, x0_, node_edges(vertices_, v), options_.step, result, clock_.start(),
                           options_, stats_);
  }

  bool in_bounds(const State& x) const {
    for (int i = 0; i < topology_.dim(); ++i)
      if (topology_.kind(i) == CoordinateKind::real && !(x(i) >= topology_.lower(i) && x(i) <= topology_.upper(i)))
        return false;
    return true;
  }

  // The cell of each coordinate in [0, cells_), combined in mixed radix (cells_^n < 2^64 checked
  // per resolution). A quaternion block takes the sign that makes its first nonzero component
  // positive (q and -q are one rotation).
  std::uint64_t cell_key(const State& x) const {
    std::uint64_t key = 0;
    const auto n = static_cast<std::uint64_t>(cells_);
    for (int i = 0; i < topology_.dim(); ++i) {
      double fraction = 0.0;
      switch (topology_.kind(i)) {
        case CoordinateKind::real: {
          const double lo = topology_.lower(i), hi = topology_.upper(i);
          fraction = hi > lo ? (x(i) - lo) / (hi - lo) : 0.0;
          break;
        }
        case CoordinateKind::angle:
          fraction = (x(i) + std::numbers::pi) / (2.0 * std::numbers::pi);
          fraction -= std::floor(fraction);  // whatever range the angle is given in
          break;
        case CoordinateKind::quaternion: {
          double sign = 1.0;
          for (int j = 0; j < 4; ++j)
            if (x(i + j) != 0.0) {
              sign = x(i + j) > 0.0 ? 1.0 : -1.0;
              break;
            }
          for (int j = 0; j < 4; ++j)
            key = key * n + cell_index(0.5 * (sign * x(i + j) / x.segment(i, 4).norm() + 1.0));
          i += 3;
          continue;
        }
      }
      key = key * n + cell_index(fraction);
    }
    return key;
  }
  std::uint64_t cell_index(double fraction) const {
    const double c = std::floor(fraction * cells_);
    return static_cast<std::uint64_t>(std::clamp(c, 0.0, static_cast<double>(cells_ - 1)));
  }
  void check_cell_count() const {
    const double count = std::pow(static_cast<double>(cells_), topology_.dim());
    if (!(count < 1.8e19))
      check::fail(where, "cells_per_axis^dim = " + std::to_string(cells_) + "^" + std::to_string(topology_.dim()) +
                             " cells are too many to number (fewer cells per axis, or fewer refinements)");
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  const PlannerOptions& options_;
  RunClock<S> clock_;
  State x0_;
  Topology topology_;
  PlannerStats stats_;
  int cells_ = 0;
  std::vector<Vertex> vertices_;
  std::vector<State> path_;
  FlatIndexMap visited_;
  int best_vertex_ = -1;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

}  // namespace detail

/// The cell-based search of Figure 14.17 (see the file comment) from `start` to `goal` with cells
/// over `bounds` (finite for the real coordinates). Throws kinoplan::invalid_argument for bad
/// options, a start that is not valid, or a partition too fine to number.
template <System S, class Checker>
PlanResult<S> cell_search(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                          const collision::StateBounds& bounds, const PlannerOptions& options) {
  PlannerOptions o = options;
  o.local_planner = LocalPlanner::best_control;  // U_d, not random controls
  const typename S::State x0 = detail::checked_start(sys, checker, start, goal, o, "cell");
  detail::CellSearchRun<S, Checker> run(sys, checker, x0, goal, bounds, o);
  return run.run();
}

}  // namespace kinoplan::planners
