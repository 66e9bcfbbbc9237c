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
/// - Backward and bidirectional versions (Section 14.4.2: "backward and bidirectional versions of
///   the search can be made"): a second tree grows from the centre of X_G by the reverse-time
///   model (14.20), x' = -f(x, u), over the same cells; the smaller tree is expanded. The search
///   ends when a new vertex lands in a cell that holds a vertex of the other tree (for the
///   backward search, the forward tree is x_I alone): the plan is the forward tree's actions to
///   its vertex, the exact steering maneuver between the two vertices when S has one
///   (steering.hpp; otherwise the gap, less than a cell, is left open), and the backward tree's
///   actions from its vertex to the centre of X_G, re-simulated from x_I and re-checked; when
///   the open gap has carried the end out of X_G the search goes on, and the next vertex to
///   arrive in that cell tries again. When the centre of X_G is
///   not valid the backward search fails and the bidirectional one grows its forward tree only.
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
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/extend.hpp"
#include "kinoplan/planners/goal_steer.hpp"
#include "kinoplan/planners/lattice.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kinoplan::planners {

/// The direction of a cell-based search (cell.hpp).
enum class CellDirection {
  forward,        ///< from x_I until X_G is reached (Figure 14.17)
  backward,       ///< from the centre of X_G in reverse time (14.20) until x_I's cell is reached
  bidirectional,  ///< both, until a cell holds a vertex of each
};

namespace detail {

/// The cubical partition of X (see the file comment): each real coordinate's sample interval and
/// each angle's circle in `cells` equal cells, a quaternion block's four components over [-1, 1];
/// a cell is numbered in mixed radix. Shared by the cell-based search and the maneuver
/// automaton's search (maneuver_automaton.hpp).
class CellPartition {
public:
  CellPartition(const Topology& system, const collision::StateBounds& bounds, const char* where)
      : topology_(sample_topology(system, bounds, where)), where_(where) {}

  /// Sets the cells per axis (>= 1), checking that cells^dim can be numbered.
  void set_cells(int cells) {
    cells_ = cells;
    const double count = std::pow(static_cast<double>(cells_), topology_.dim());
    if (!(count < 1.8e19))
      check::fail(where_, "cells_per_axis^dim = " + std::to_string(cells_) + "^" + std::to_string(topology_.dim()) +
                             " cells are too many to number (fewer cells per axis, or fewer refinements)");
  }
  int cells() const { return cells_; }

  /// Whether every real coordinate of x lies within its sample interval.
  template <class State>
  bool in_bounds(const State& x) const {
    for (int i = 0; i < topology_.dim(); ++i)
      if (topology_.kind(i) == CoordinateKind::real && !(x(i) >= topology_.lower(i) && x(i) <= topology_.upper(i)))
        return false;
    return true;
  }

  /// The cell of each coordinate in [0, cells), combined in mixed radix. A quaternion block
  /// takes the sign that makes its first nonzero component positive (q and -q are one rotation).
  template <class State>
  std::uint64_t key(const State& x) const {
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

private:
  std::uint64_t cell_index(double fraction) const {
    const double c = std::floor(fraction * cells_);
    return static_cast<std::uint64_t>(std::clamp(c, 0.0, static_cast<double>(cells_ - 1)));
  }

  Topology topology_;
  const char* where_;
  int cells_ = 1;
};

/// One run of the cell-based search of cell.hpp.
template <System S, class Checker>
class CellSearchRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;

  CellSearchRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
                const collision::StateBounds& bounds, const PlannerOptions& options,
                CellDirection direction = CellDirection::forward, const char* where = "cell")
      : sys_(sys), reversed_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_), x0_(start),
        partition_(sys.topology(), bounds, where), direction_(direction), where_(where),
        bridge_(sys, checker, options_.step, direction != CellDirection::forward, where) {}

  PlanResult<S> run() {
    PlanResult<S> result;
    std::string why;
    for (int level = 0; level <= options_.max_refinements; ++level) {
      why = search(level, result);
      if (result.exact || why != "cells exhausted") break;
    }
    const auto& forward = sides_[0].vertices;
    if (!result.exact && best_vertex_ > 0)
      approximate_solution(sys_, checker_, goal_, x0_, node_edges(forward, best_vertex_), options_.step, result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(forward.size() + sides_[1].vertices.size());
    result.tree = export_tree();
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

  /// The cells per axis of the last resolution searched.
  int cells_per_axis() const { return partition_.cells(); }
  /// The cell number of x at the last resolution (two states share a cell iff equal numbers).
  std::uint64_t cell_of(const State& x) const { return cell_key(x); }
  /// The vertices of the last resolution's forward search graph.
  std::vector<State> vertex_states() const {
    std::vector<State> out;
    for (const Vertex& v : sides_[0].vertices) out.push_back(v.state);
    return out;
  }

private:
  struct Vertex {
    State state;
    Action action;  // held along the edge from the parent (in reverse time on the backward side)
    int parent = -1;
    int steps = 0;  // the edge lasts steps * h
  };
  // One search tree: side 0 grows forward from x_I, side 1 backward from the centre of X_G.
  struct Side {
    std::vector<Vertex> vertices;
    FlatIndexMap visited;  // cell -> vertex
    std::deque<int> queue;
  };

  std::string search(int level, PlanResult<S>& result) {
    for (Side& side : sides_) {
      side.vertices.clear();
      side.visited.clear();
      side.queue.clear();
    }
    best_vertex_ = -1;
    partition_.set_cells(options_.cells_per_axis << level);
    const DiscreteTimeModel<Action> model = discrete_time_model(sys_, options_, level, where_);
    path_.assign(static_cast<std::size_t>(model.steps + 1), x0_);
    best_distance_ = std::min(best_distance_, goal_.distance(x0_));
    best_vertex_ = 0;
    add_root(sides_[0], x0_);
    if (goal_.contains(x0_) && accept(0, result)) return "goal reached";
    if (direction_ != CellDirection::forward) {
      State xg = zero_vector<State>(sys_.state_dim());
      for (int i = 0; i < sys_.state_dim(); ++i) xg(i) = goal_.center()(i);
      sys_.topology().normalize(xg);
      // Without a valid centre the bidirectional search goes on forward only.
      if (checker_.is_valid(xg)) {
        add_root(sides_[1], xg);
        const int w = sides_[1].visited.find(cell_key(x0_));
        if (w >= 0 && connect(0, w, result)) return "goal reached";
      } else if (direction_ == CellDirection::backward) {
        return "the centre of X_G is not valid: no root for the backward search";
      }
    }
    const bool forward = direction_ != CellDirection::backward;
    const bool backward = !sides_[1].vertices.empty();
    while (true) {
      const std::string why = clock_.stop_reason(
          stats_, static_cast<std::uint64_t>(sides_[0].vertices.size() + sides_[1].vertices.size()), best_distance_);
      if (!why.empty()) return why;
      const bool can_forward = forward && !sides_[0].queue.empty();
      const bool can_backward = backward && !sides_[1].queue.empty();
      if (!can_forward && !can_backward) return "cells exhausted";
      // The smaller tree grows (as the bidirectional RDT does).
      const bool forward_turn =
          can_forward && (!can_backward || sides_[0].vertices.size() <= sides_[1].vertices.size());
      ++stats_.iterations;
      const bool done = forward_turn ? expand<true>(sys_, model, result) : expand<false>(reversed_, model, result);
      if (done) return "goal reached";
    }
  }

  void add_root(Side& side, const State& x) {
    Vertex root;
    root.state = x;
    root.action = zero_vector<Action>(sys_.action_dim());
    side.vertices.push_back(root);
    side.visited.insert(cell_key(x), 0);
    side.queue.push_back(0);
  }

  // Expands the front of one side's queue: REACHED(x_cur) with each u of U_d over Delta t, in
  // reverse time on the backward side. Returns whether a verified plan was found.
  template <bool Forward, class Model>
  bool expand(const Model& model_sys, const DiscreteTimeModel<Action>& model, PlanResult<S>& result) {
    Side& side = sides_[Forward ? 0 : 1];
    Side& other = sides_[Forward ? 1 : 0];
    const int steps = model.steps;
    const int current = side.queue.front();
    side.queue.pop_front();
    // A copy: the vertex array grows (and may move) while x_cur's successors are added.
    const State from = side.vertices[static_cast<std::size_t>(current)].state;
    RK4 integrator;
    for (const Action& u : model.fixed) {  // REACHED(x_cur)
      path_[0] = from;
      integrator.integrate(model_sys, from, u, steps * options_.step, steps,
                           [this](int k, const State& xk) { path_[static_cast<std::size_t>(k)] = xk; });
      stats_.propagations += static_cast<std::uint64_t>(steps);
      int kept = steps;
      bool in_goal = false;
      for (int k = 1; k <= steps; ++k) {
        sys_.topology().normalize(path_[static_cast<std::size_t>(k)]);
        if (Forward && !in_goal && goal_.contains(path_[static_cast<std::size_t>(k)])) {
          kept = k;
          in_goal = true;
        }
      }
      const State& x = path_[static_cast<std::size_t>(kept)];
      const std::uint64_t key = cell_key(x);
      if (!in_goal && (!in_bounds(x) || side.visited.find(key) >= 0)) continue;
      const int valid = valid_prefix(checker_, path_.data(), kept);
      stats_.collision_checks += static_cast<std::uint64_t>(std::min(std::max(valid, 0) + 1, kept));
      if (valid < kept) continue;
      Vertex vertex;
      vertex.state = x;
      vertex.action = u;
      vertex.parent = current;
      vertex.steps = kept;
      side.vertices.push_back(vertex);
      const int id = static_cast<int>(side.vertices.size()) - 1;
      if (Forward) {
        const double d = goal_.distance(x);
        if (d < best_distance_) {
          best_distance_ = d;
          best_vertex_ = id;
        }
        if (in_goal) {
          if (accept(id, result)) return true;
          continue;  // rounding put the re-simulated plan just outside X_G: go on
        }
      }
      // The trees meet in a cell: the plan through both, its gap closed by the steering function
      // when S has one, else left to the re-simulation. When the plan fails its re-check the
      // vertex is kept out of the cells (the other tree covers this one), so that later arrivals
      // in the cell, with other gaps, try again: a backward search meets x_I's cell only there.
      const int w = other.visited.find(key);
      if (w >= 0) {
        if (Forward ? connect(id, w, result) : connect(w, id, result)) return true;
        continue;
      }
      side.visited.insert(key, id);
      side.queue.push_back(id);
    }
    return false;
  }

  // The plan x_I -> forward vertex f, (bridge), backward vertex b -> centre of X_G, re-simulated
  // from x_I and accepted when valid and ending in X_G.
  bool connect(int f, int b, PlanResult<S>& result) {
    const auto& fv = sides_[0].vertices;
    const auto& bv = sides_[1].vertices;
    auto controls = edge_controls(node_edges(fv, f), options_.step);
    // The backward edge into w, integrated in reverse time from parent(w), is the motion from w to
    // parent(w) under the same action forward in time: walk from b to the root.
    auto back = node_edges(bv, b);
    std::reverse(back.begin(), back.end());
    if (bridge_.enabled() && bridge_.attempt(fv[static_cast<std::size_t>(f)].state, bv[static_cast<std::size_t>(b)].state,
                                             stats_))
      bridge_.maneuver().append_to(controls);
    controls.append(edge_controls(back, options_.step));
    if (controls.empty()) return false;
    return accept_controls(sys_, checker_, goal_, x0_, std::move(controls), options_.step, result, clock_.start(),
                           options_, stats_);
  }

  bool accept(int v, PlanResult<S>& result) {
    return accept_solution(sys_, checker_, goal_, x0_, node_edges(sides_[0].vertices, v), options_.step, result,
                           clock_.start(), options_, stats_);
  }

  // Both trees in one PlanTree: the forward tree's vertices, then the backward tree's (its root
  // has parent -1 too; its swaths integrated in reverse time from the parent).
  PlanTree<State, Action> export_tree() const {
    const auto exported = [this](const auto& model, const Side& side) {
      return export_primitive_tree<std::decay_t<decltype(model)>>(
          model, options_.step, static_cast<int>(side.vertices.size()),
          [&side](int v) { return side.vertices[static_cast<std::size_t>(v)].state; },
          [&side](int v) { return side.vertices[static_cast<std::size_t>(v)].parent; },
          [&side](int v) { return side.vertices[static_cast<std::size_t>(v)].action; },
          [&side](int v) { return side.vertices[static_cast<std::size_t>(v)].steps; });
    };
    PlanTree<State, Action> tree = exported(sys_, sides_[0]);
    if (sides_[1].vertices.empty()) return tree;
    append_tree(tree, exported(reversed_, sides_[1]));
    return tree;
  }

  bool in_bounds(const State& x) const { return partition_.in_bounds(x); }
  std::uint64_t cell_key(const State& x) const { return partition_.key(x); }

  const S& sys_;
  ReversedSystem<S> reversed_;
  const Checker& checker_;
  const Goal& goal_;
  const PlannerOptions& options_;
  RunClock<S> clock_;
  State x0_;
  CellPartition partition_;
  CellDirection direction_;
  const char* where_;
  SteeringShot<S, Checker> bridge_;  // closes the gap where the trees meet, when S can steer
  PlannerStats stats_;
  Side sides_[2];
  std::vector<State> path_;
  int best_vertex_ = -1;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

}  // namespace detail

/// The cell-based search of Figure 14.17 (see the file comment) from `start` to `goal` with cells
/// over `bounds` (finite for the real coordinates), forward, backward or in both directions.
/// Throws kinoplan::invalid_argument for bad options, a start that is not valid, or a partition
/// too fine to number.
template <System S, class Checker>
PlanResult<S> cell_search(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                          const collision::StateBounds& bounds, const PlannerOptions& options,
                          CellDirection direction = CellDirection::forward) {
  const char* where = direction == CellDirection::forward    ? "cell"
                      : direction == CellDirection::backward ? "cell-backward"
                                                             : "cell-bidirectional";
  PlannerOptions o = options;
  o.local_planner = LocalPlanner::best_control;  // U_d, not random controls
  const typename S::State x0 = detail::checked_start(sys, checker, start, goal, o, where);
  detail::CellSearchRun<S, Checker> run(sys, checker, x0, goal, bounds, o, direction, where);
  return run.run();
}

}  // namespace kinoplan::planners
