#pragma once
/// \file lattice.hpp
/// Search on the double-integrator lattice (Section 14.4.1, "A double-integrator lattice" and
/// "Multiple, independent double integrators"), for the chains of integrators of order 2
/// (q'' = u, q in R^d, |u_i| <= a_i; systems/integrator_chain.hpp).
///
/// The lattice. With U_d = {-a_i, 0, a_i} per axis and a constant action over each Delta t, the
/// state after any action sequence from x_1 = (q_1, 0) is, per axis, by (14.21)-(14.22),
///
///     q_k = q_1 + p a_i (Delta t)^2 / 2,    q'_k = w a_i Delta t,    p, w integers      (14.23)
///
/// (the book's (14.23) with a_max = a_i; the q'_1 (k - 1) Delta t term it leaves out vanishes
/// because x_1 has speed 0). Action u_i = s a_i, s in {-1, 0, 1}, maps (p, w) to
/// (p + 2 w + s, w + s). Vertices are the integer vectors (p, w), hashed (never an array over the
/// whole lattice); |q'_i| is bounded by the sample bounds of the speed coordinates (v_max of the
/// book), and positions by those of the positions, so each resolution has finitely many vertices.
/// Edges are the parabolic arcs (14.22), evaluated in closed form, never integrated: the planar
/// checker's clearance certifies them by bisection with the motion bound of the arc (its length
/// over [t_a, t_b] is at most (t_b - t_a) max(|q'(t_a)|, |q'(t_b)|), q' being affine in t) for
/// a translating robot; any other robot is checked on the closed-form states at every step h.
///
/// Connecting x_I and x_G (Figure 14.14). A start with nonzero speed is off the lattice (its
/// origin is (q_I, 0)); a goal region may hold no lattice point. Both are joined to the lattice by
/// the two-piece connection over a duration T: action u1 on [0, T/2], u2 on [T/2, T], which
/// reaches (q1, v1) from (q0, v0) exactly when, per axis,
///
///     u1 + u2 = 2 (v1 - v0) / T,    3 u1 + u2 = 8 (q1 - q0 - v0 T) / T^2,
///
/// and is admissible when |u1|, |u2| <= a_i: a time-limited reachable set of the kind of Figure
/// 14.14 (a constant action is u1 = u2). The start is joined to every lattice vertex it reaches
/// so with T = Delta t or 2 Delta t; a vertex whose lower bound to X_G is at most 2 Delta t tries
/// the connection to the centre of X_G with T = Delta t and 2 Delta t, and lattice vertices
/// inside X_G are goals themselves.
///
/// The search (Section 2.2): A* (default) with the admissible and consistent heuristic
/// h(x) = max over the axes of a lower bound on the minimum time to the goal's interval (see
/// double_integrator_time_to_box), Dijkstra (h = 0), or breadth-first (FIFO; "approximately
/// time-optimal" as the book says, since every lattice edge lasts Delta t). Cost = time. A goal is
/// declared when popped, so A* and Dijkstra return a plan of least time on the lattice (with its
/// connections). Resolution completeness (Section 14.4.1): when the search exhausts the lattice,
/// Delta t is halved and the search starts again, up to max_refinements times. The plan is
/// re-simulated with RK4 at step h and re-checked before it is returned (RK4 is exact for the
/// quadratic arcs up to rounding).
///
/// Deterministic (no randomness; ties in the open list go to the larger g, then the older vertex).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <limits>
#include <queue>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/flat_index_map.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/systems/integrator_chain.hpp"

namespace kinoplan::planners {

/// Minimum time for one double integrator q'' = u, |u| <= a, from (q0, v0) to (q1, v1) with no
/// speed bound: the bang-bang motion with one switch (Section 15.2.2, Example 15.4). Either
/// u = +a up to the peak speed v_p = sqrt(a dq + (v0^2 + v1^2) / 2) and then -a, when v_p >=
/// max(v0, v1); or u = -a down to -sqrt(-a dq + (v0^2 + v1^2) / 2) and then +a. The smaller of
/// the feasible ones.
inline double double_integrator_min_time(double q0, double v0, double q1, double v1, double a) {
  const double dq = q1 - q0, mean = 0.5 * (v0 * v0 + v1 * v1);
  double best = std::numeric_limits<double>::infinity();
  const double up = a * dq + mean;
  if (up >= 0.0) {
    const double peak = std::sqrt(up);
    if (peak >= std::max(v0, v1) - 1e-12 * (1.0 + std::abs(peak))) best = std::min(best, (2.0 * peak - v0 - v1) / a);
  }
  const double down = -a * dq + mean;
  if (down >= 0.0) {
    const double low = -std::sqrt(down);
    if (low <= std::min(v0, v1) + 1e-12 * (1.0 + std::abs(low))) best = std::min(best, (v0 + v1 - 2.0 * low) / a);
  }
  return std::max(0.0, best);
}

/// The minimum time in which one double integrator (|u| <= a) at (q, v) can enter the box
/// [q_lo, q_hi] x [v_lo, v_hi] of its phase plane, ignoring the speed bound except for the
/// lower bound d / v_max on the distance d to the position interval (v_max may be infinite).
///
/// From outside, a motion enters the box through its boundary, so the minimum is that of
/// double_integrator_min_time over the four edges. Along an edge each of the two bang-bang
/// orders is monotone where it is feasible (with v1 fixed, (2 v_p - v - v1) / a grows with q1 and
/// (v + v1 - 2 v_m) / a falls; with q1 fixed, the first falls with v1 and the second grows), so
/// the minimum over an edge is at its ends or where an order's feasibility ends (one phase of
/// zero length: v_p = max(v, v1) or v_m = min(v, v1)); those points are evaluated. With an
/// infinite bound (a free coordinate) the exact minima of the relaxed problems are used instead:
/// |v - [v_lo, v_hi]| / a for the speed, and for the position at distance d with speed s toward
/// it, (sqrt(s^2 + 2 a d) - s) / a (free final speed). Each is the exact minimum time of a
/// relaxation, so the bound is admissible and consistent: the lattice planner's A* heuristic.
inline double double_integrator_time_to_box(double q, double v, double q_lo, double q_hi, double v_lo, double v_hi,
                                            double a, double v_max) {
  double d = 0.0, toward = 0.0;
  if (q < q_lo) {
    d = q_lo - q;
    toward = v;
  } else if (q > q_hi) {
    d = q - q_hi;
    toward = -v;
  }
  const double dv = v < v_lo ? v_lo - v : (v > v_hi ? v - v_hi : 0.0);
  if (d == 0.0 && dv == 0.0) return 0.0;
  const double cruise = std::isfinite(v_max) ? d / v_max : 0.0;
  const bool bounded = std::isfinite(q_lo) && std::isfinite(q_hi) && std::isfinite(v_lo) && std::isfinite(v_hi);
  if (!bounded) {
    double t = dv / a;
    if (d > 0.0) t = std::max(t, (std::sqrt(toward * toward + 2.0 * a * d) - toward) / a);
    return std::max(t, cruise);
  }
  double best = std::numeric_limits<double>::infinity();
  const auto consider = [&](double q1, double v1) {
    best = std::min(best, double_integrator_min_time(q, v, std::clamp(q1, q_lo, q_hi), std::clamp(v1, v_lo, v_hi), a));
  };
  for (const double v1 : {v_lo, v_hi}) {  // the edges of fixed speed
    const double mean = 0.5 * (v * v + v1 * v1), high = std::max(v, v1), low = std::min(v, v1);
    consider(q_lo, v1);
    consider(q_hi, v1);
    consider(q + (high * high - mean) / a, v1);
    consider(q + (mean - low * low) / a, v1);
  }
  for (const double q1 : {q_lo, q_hi}) {  // the edges of fixed position
    const double dq = q1 - q;
    for (const double square : {v * v + 2.0 * a * dq, v * v - 2.0 * a * dq})
      if (square >= 0.0) {
        consider(q1, std::sqrt(square));
        consider(q1, -std::sqrt(square));
      }
  }
  return std::max(best, cruise);
}

namespace detail {

/// The two-piece connection of lattice.hpp's file comment over duration T for one axis: the
/// actions (u1, u2) on the two halves, and whether both are within [-a, a] (up to rounding).
struct AxisConnection {
  double u1 = 0.0, u2 = 0.0;
  bool admissible = false;
};
inline AxisConnection connect_axis(double q0, double v0, double q1, double v1, double T, double a) {
  AxisConnection c;
  const double sum = 2.0 * (v1 - v0) / T;              // u1 + u2
  const double weighted = 8.0 * (q1 - q0 - v0 * T) / (T * T);  // 3 u1 + u2
  c.u1 = 0.5 * (weighted - sum);
  c.u2 = sum - c.u1;
  const double slack = 1e-12 * a;
  c.admissible = std::abs(c.u1) <= a + slack && std::abs(c.u2) <= a + slack;
  c.u1 = std::clamp(c.u1, -a, a);
  c.u2 = std::clamp(c.u2, -a, a);
  return c;
}

/// The lattice search of lattice.hpp for an IntegratorChain of order 2.
template <class S, class Checker>
class LatticeRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  /// Lattice coordinates (p_1..p_d, w_1..w_d) of (14.23), and one action's signs s in {-1, 0, 1}^d.
  using LatticeIndex = Eigen::Matrix<int, State::RowsAtCompileTime, 1>;
  using Signs = Eigen::Matrix<int, Action::RowsAtCompileTime, 1>;
  static constexpr const char* where = "lattice";
  /// Whether the checker can certify arcs by clearance (PlanarValidityChecker: a translating
  /// robot, see the file comment).
  static constexpr bool certifies_arcs = requires(const Checker& c, const State& x) {
    c.robot().linkage();
    c.clearance(x);
    c.tolerance();
  };

  LatticeRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
             const collision::StateBounds& bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_), x0_(start) {
    if (sys.order() != 2)
      check::fail(where, "the double-integrator lattice needs a chain of integrators of order 2, got order " +
                             std::to_string(sys.order()));
    d_ = sys.dim();
    if constexpr (certifies_arcs) certify_ = checker.robot().linkage() == collision::Linkage::translating && d_ == 2;
    check::dimension(bounds.lower.size(), sys.state_dim(), where, "sample_bounds.lower");
    check::dimension(bounds.upper.size(), sys.state_dim(), where, "sample_bounds.upper");
    lower_ = bounds.lower;
    upper_ = bounds.upper;
    for (int i = 0; i < sys.state_dim(); ++i)
      if (!std::isfinite(lower_(i)) || !std::isfinite(upper_(i)) || !(lower_(i) <= upper_(i)))
        check::fail(where, "sample_bounds must be finite with lower <= upper, coordinate " + std::to_string(i) +
                               " is [" + check::format_number(lower_(i)) + ", " + check::format_number(upper_(i)) +
                               "]");
    accel_ = Eigen::VectorXd(d_);
    for (int i = 0; i < d_; ++i) {
      const double lo = sys.action_set().lower()(i), hi = sys.action_set().upper()(i);
      accel_(i) = std::min(-lo, hi);
      if (!std::isfinite(accel_(i)) || !(accel_(i) > 0.0))
        check::fail(where, "the lattice needs a finite acceleration bound a_i > 0 on each axis, axis " +
                               std::to_string(i) + " allows [" + check::format_number(lo) + ", " +
                               check::format_number(hi) + "]");
    }
    goal_lo_ = Eigen::VectorXd(2 * d_);
    goal_hi_ = Eigen::VectorXd(2 * d_);
    for (int i = 0; i < 2 * d_; ++i) {
      double half = std::numeric_limits<double>::infinity();
      if (goal.tolerance()) half = (*goal.tolerance())(i);
      else if (goal.radius() && goal.topology().weight(i) > 0.0) half = *goal.radius() / goal.topology().weight(i);
      goal_lo_(i) = goal.center()(i) - half;
      goal_hi_(i) = goal.center()(i) + half;
    }
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    std::string why;
    double dt = options_.primitive_duration;
    for (int level = 0; level <= options_.max_refinements; ++level, dt *= 0.5) {
      why = search(dt, result);
      if (result.exact || why != "lattice exhausted") break;
    }
    // No solution: the plan to the vertex nearest X_G (of the last resolution searched).
    if (!result.exact && best_vertex_ > 0) plan_controls(best_vertex_, result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(vertices_.size());
    result.tree = export_tree();
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

  /// Every vertex of the last resolution's search with its lattice coordinates (p_1..p_d,
  /// w_1..w_d) ((14.23); start and goal connection vertices have none and are left out).
  std::vector<std::pair<State, LatticeIndex>> lattice_states() const {
    std::vector<std::pair<State, LatticeIndex>> out;
    for (const Vertex& v : vertices_)
      if (v.on_lattice) out.emplace_back(v.state, v.index);
    return out;
  }

private:
  // One constant-action piece of an edge: `action` held for `duration` from the edge's start
  // or from the end of the previous piece.
  struct Piece {
    Action action;
    double duration;
  };
  struct Vertex {
    State state;
    LatticeIndex index;     // (p, w) when on_lattice
    bool on_lattice = true;
    bool goal = false;      // reached X_G (a lattice vertex in X_G, or the goal connection's end)
    int parent = -1;
    Piece first{}, second{};  // the edge from the parent (second.duration 0: a single piece)
    double g = 0.0;
  };
  struct Entry {
    double f, g;
    int id;
  };
  struct Later {  // the priority queue's order: least f first, then larger g, then older
    bool operator()(const Entry& a, const Entry& b) const {
      if (a.f != b.f) return a.f > b.f;
      if (a.g != b.g) return a.g < b.g;
      return a.id > b.id;
    }
  };

  // One search of the lattice of step dt: "goal reached" (result filled), "lattice exhausted",
  // or the clock's reason.
  std::string search(double dt, PlanResult<S>& result) {
    dt_ = dt;
    vertices_.clear();
    index_of_.clear();
    open_ = {};
    fifo_.clear();
    best_vertex_ = -1;
    velocity_cells_ = Eigen::VectorXi(d_);
    position_cells_ = Eigen::VectorXi(d_);
    position_unit_ = Eigen::VectorXd(d_);
    for (int i = 0; i < d_; ++i) {
      position_unit_(i) = 0.5 * accel_(i) * dt * dt;
      const double vmax = std::max(std::abs(lower_(d_ + i)), std::abs(upper_(d_ + i)));
      velocity_cells_(i) = static_cast<int>(std::floor(vmax / (accel_(i) * dt))) + 1;
      position_cells_(i) = static_cast<int>(std::ceil((upper_(i) - lower_(i)) / position_unit_(i))) + 1;
    }
    check_key_range();
    // x_I: on the lattice when at rest (its origin); otherwise joined to the vertices it reaches
    // by a two-piece connection of Delta t or 2 Delta t.
    const bool at_rest = x0_.tail(d_).isZero(0.0);
    const Piece none{zero_vector<Action>(d_), 0.0};
    const int root = add_vertex(x0_, LatticeIndex::Zero(2 * d_), at_rest, -1, none, none, 0.0);
    if (at_rest) index_of_.insert(key(vertices_[0].index), 0);
    vertices_[0].goal = goal_.contains(x0_);
    push(root);
    while (true) {
      const std::string why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(vertices_.size()), best_distance_);
      if (!why.empty()) return why;
      int v = -1;
      if (options_.lattice_search == 2) {
        if (fifo_.empty()) return "lattice exhausted";
        v = fifo_.front();
        fifo_.pop_front();
      } else {
        if (open_.empty()) return "lattice exhausted";
        const Entry e = open_.top();
        open_.pop();
        if (e.g > vertices_[static_cast<std::size_t>(e.id)].g) continue;  // superseded
        v = e.id;
      }
      ++stats_.iterations;
      if (vertices_[static_cast<std::size_t>(v)].goal) {
        std::string why_not;
        if (plan_controls(v, result, why_not, true)) return "goal reached";
        vertices_[static_cast<std::size_t>(v)].goal = false;  // rounding put it outside: go on
        continue;
      }
      expand(v);
    }
  }

  // The lattice successors of v (3^d actions; the zero action at rest is skipped) and, when v
  // may be near enough, the connection to the centre of X_G.
  void expand(int v) {
    const Vertex from = vertices_[static_cast<std::size_t>(v)];
    const double clearance_from = clearance_at(from.state);
    if (!from.on_lattice && v == 0) connect_start(v, clearance_from);
    if (from.on_lattice) {
      Signs signs = Signs::Constant(d_, -1);
      while (true) {
        if (!(signs.isZero() && from.index.tail(d_).isZero())) try_lattice_edge(v, from, clearance_from, signs);
        int i = 0;
        while (i < d_ && signs(i) == 1) signs(i++) = -1;
        if (i == d_) break;
        ++signs(i);
      }
    }
    if (time_to_goal_bound(from.state) > 2.0 * dt_) return;
    for (const double T : {dt_, 2.0 * dt_}) {
      Piece first, second;
      if (!connection(from.state, goal_.center(), T, first, second)) continue;
      if (!edge_valid(from.state, clearance_from, first, second)) continue;
      const int id = add_vertex(goal_center_state(), LatticeIndex::Zero(2 * d_), false, v, first, second, from.g + T);
      vertices_[static_cast<std::size_t>(id)].goal = goal_.contains(vertices_[static_cast<std::size_t>(id)].state);
      push(id);
    }
  }

  void try_lattice_edge(int v, const Vertex& from, double clearance_from, const Signs& signs) {
    LatticeIndex next(2 * d_);
    for (int i = 0; i < d_; ++i) {
      const int w = from.index(d_ + i) + signs(i);
      if (std::abs(w) >= velocity_cells_(i)) return;
      next(d_ + i) = w;
      next(i) = from.index(i) + 2 * from.index(d_ + i) + signs(i);
      if (std::abs(next(i)) > position_cells_(i)) return;
    }
    const double g = from.g + dt_;
    const std::uint64_t k = key(next);
    const int found = index_of_.find(k);
    if (found >= 0 && !(g < vertices_[static_cast<std::size_t>(found)].g)) return;
    ++stats_.propagations;
    const State x = lattice_state(next);
    Piece first{zero_vector<Action>(d_), dt_}, second{zero_vector<Action>(d_), 0.0};
    for (int i = 0; i < d_; ++i) first.action(i) = signs(i) * accel_(i);
    if (!edge_valid(from.state, clearance_from, first, second)) return;
    reach(v, x, next, k, found, first, second, g);
  }

  // The lattice vertex x (coordinates `index`, key k, id `found` or -1 when new) reached from
  // `parent` by the edge (first, second) at cost g, cheaper than before: added, or relaxed and
  // queued again (A* with reopening).
  void reach(int parent, const State& x, const LatticeIndex& index, std::uint64_t k, int found, const Piece& first,
             const Piece& second, double g) {
    if (found >= 0) {
      Vertex& old = vertices_[static_cast<std::size_t>(found)];
      old.parent = parent;
      old.first = first;
      old.second = second;
      old.g = g;
      push(found);
      return;
    }
    const int id = add_vertex(x, index, true, parent, first, second, g);
    index_of_.insert(k, id);
    vertices_[static_cast<std::size_t>(id)].goal = goal_.contains(x);
    push(id);
  }

  // x_I joined to the lattice vertices its two-piece connections of Delta t and 2 Delta t reach.
  void connect_start(int root, double clearance_start) {
    for (const double T : {dt_, 2.0 * dt_}) {
      // Per axis, the (p, w) within reach: |v1 - v0| <= a T and |q1 - q0 - v0 T| <= a T^2 / 2.
      std::vector<std::vector<std::pair<int, int>>> axis(static_cast<std::size_t>(d_));
      for (int i = 0; i < d_; ++i) {
        const double a = accel_(i), q0 = x0_(i), v0 = x0_(d_ + i);
        const int w_lo = static_cast<int>(std::ceil((v0 - a * T) / (a * dt_)));
        const int w_hi = static_cast<int>(std::floor((v0 + a * T) / (a * dt_)));
        for (int w = w_lo; w <= w_hi; ++w) {
          if (std::abs(w) >= velocity_cells_(i)) continue;
          const double drift = v0 * T;
          const int p_lo = static_cast<int>(std::ceil((drift - 0.5 * a * T * T) / position_unit_(i)));
          const int p_hi = static_cast<int>(std::floor((drift + 0.5 * a * T * T) / position_unit_(i)));
          for (int p = p_lo; p <= p_hi; ++p)
            if (connect_axis(q0, v0, q0 + p * position_unit_(i), w * a * dt_, T, a).admissible)
              axis[static_cast<std::size_t>(i)].emplace_back(p, w);
        }
        if (axis[static_cast<std::size_t>(i)].empty()) break;
      }
      // Every combination over the axes.
      std::vector<std::size_t> pick(static_cast<std::size_t>(d_), 0);
      bool any = true;
      for (const auto& a : axis) any = any && !a.empty();
      while (any) {
        LatticeIndex index(2 * d_);
        for (int i = 0; i < d_; ++i) {
          index(i) = axis[static_cast<std::size_t>(i)][pick[static_cast<std::size_t>(i)]].first;
          index(d_ + i) = axis[static_cast<std::size_t>(i)][pick[static_cast<std::size_t>(i)]].second;
        }
        const State x = lattice_state(index);
        Piece first, second;
        const std::uint64_t k = key(index);
        const int found = index_of_.find(k);
        if ((found < 0 || T < vertices_[static_cast<std::size_t>(found)].g) && connection(x0_, x, T, first, second) &&
            edge_valid(x0_, clearance_start, first, second)) {
          ++stats_.propagations;
          reach(root, x, index, k, found, first, second, T);
        }
        std::size_t i = 0;
        while (i < pick.size() && ++pick[i] == axis[i].size()) pick[i++] = 0;
        if (i == pick.size()) break;
      }
    }
  }

  // The two-piece connection from x to y over T (false when an axis needs more than a_i).
  bool connection(const State& x, const Eigen::VectorXd& y, double T, Piece& first, Piece& second) const {
    first = {zero_vector<Action>(d_), 0.5 * T};
    second = {zero_vector<Action>(d_), 0.5 * T};
    for (int i = 0; i < d_; ++i) {
      const AxisConnection c = connect_axis(x(i), x(d_ + i), y(i), y(d_ + i), T, accel_(i));
      if (!c.admissible) return false;
      first.action(i) = c.u1;
      second.action(i) = c.u2;
    }
    return true;
  }

  // The state t after x under the constant action u, by (14.21)-(14.22).
  State arc_state(const State& x, const Action& u, double t) const {
    State y = x;
    for (int i = 0; i < d_; ++i) {
      y(i) = x(i) + x(d_ + i) * t + 0.5 * u(i) * t * t;
      y(d_ + i) = x(d_ + i) + u(i) * t;
    }
    return y;
  }

  // The edge of pieces `first` then `second` from x: violation-free (bounds, phase constraints
  // and collision), checked in closed form.
  // (`clearance_x`: clearance_at(x), computed once for all the edges from x.)
  bool edge_valid(const State& x, double clearance_x, const Piece& first, const Piece& second) {
    if (!arc_valid(x, clearance_x, first.action, first.duration)) return false;
    if (second.duration <= 0.0) return true;
    const State middle = arc_state(x, first.action, first.duration);
    return arc_valid(middle, clearance_at(middle), second.action, second.duration);
  }

  // The clearance at x when arcs are certified by clearance, else NaN (unused).
  double clearance_at(const State& x) const {
    if constexpr (certifies_arcs) {
      if (certify_) return checker_.clearance(x);
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  bool arc_valid(const State& x, double clearance_x, const Action& u, double T) {
    // Speeds are affine in t and the bounds are boxes: the two ends decide them; a position is
    // extreme at an end or where its speed crosses 0, checked there too.
    ++stats_.collision_checks;
    const State end = arc_state(x, u, T);
    if (!in_bounds(end) || !checker_.is_valid(end)) return false;
    for (int i = 0; i < d_; ++i) {
      if (u(i) == 0.0) continue;
      const double t = -x(d_ + i) / u(i);
      if (t > 0.0 && t < T) {
        const State extreme = arc_state(x, u, t);
        if (!in_bounds(extreme) || !checker_.is_valid(extreme)) return false;
      }
    }
    if constexpr (certifies_arcs) {
      if (certify_) {
        const double speed = std::max(x.tail(d_).norm(), end.tail(d_).norm());
        const double motion = speed * T;  // the arc's length bound over s in [0, 1]
        if (motion == 0.0) return true;
        collision::check_segment_motion(motion, checker_.tolerance(), where);
        const auto at = [&](double s) { return arc_state(x, u, s * T); };
        // Both ends are valid (x is a vertex or checked before; the end just now).
        const auto hit = collision::bisect_segment(
            motion, checker_.tolerance(), clearance_x, checker_.clearance(end), std::nullopt,
            [&](double s) { return !checker_.is_valid(at(s)); }, [&](double s) { return checker_.clearance(at(s)); },
            false);
        return !hit;
      }
    }
    // Any other robot: the closed-form states at every step h, joined by the checker's segments.
    const int steps = std::max(1, static_cast<int>(std::ceil(T / options_.step - 1e-9)));
    State previous = x;
    for (int k = 1; k <= steps; ++k) {
      const State next = arc_state(x, u, T * k / steps);
      if (!checker_.segment_valid(previous, next)) return false;
      previous = next;
    }
    return true;
  }

  State lattice_state(const LatticeIndex& index) const {
    State x = zero_vector<State>(2 * d_);
    for (int i = 0; i < d_; ++i) {
      x(i) = x0_(i) + index(i) * position_unit_(i);
      x(d_ + i) = index(d_ + i) * accel_(i) * dt_;
    }
    return x;
  }

  State goal_center_state() const {
    State x = zero_vector<State>(2 * d_);
    for (int i = 0; i < 2 * d_; ++i) x(i) = goal_.center()(i);
    return x;
  }

  // The lattice's own bounds (the sample bounds; the checker may have none).
  bool in_bounds(const State& x) const {
    for (int i = 0; i < 2 * d_; ++i)
      if (!(x(i) >= lower_(i) && x(i) <= upper_(i))) return false;
    return true;
  }

  // A* (lattice_search 0): the consistent lower bound on the time to X_G; 0 for the others.
  double heuristic(const State& x) const { return options_.lattice_search == 0 ? time_to_goal_bound(x) : 0.0; }

  // max over the axes of double_integrator_time_to_box to X_G's interval of that axis.
  double time_to_goal_bound(const State& x) const {
    double h = 0.0;
    for (int i = 0; i < d_; ++i) {
      const double vmax = std::max(std::abs(lower_(d_ + i)), std::abs(upper_(d_ + i)));
      h = std::max(h, double_integrator_time_to_box(x(i), x(d_ + i), goal_lo_(i), goal_hi_(i), goal_lo_(d_ + i),
                                                    goal_hi_(d_ + i), accel_(i), vmax));
    }
    return h;
  }

  int add_vertex(const State& x, const LatticeIndex& index, bool on_lattice, int parent, const Piece& first,
                 const Piece& second, double g) {
    Vertex v;
    v.state = x;
    v.index = index;
    v.on_lattice = on_lattice;
    v.parent = parent;
    v.first = first.duration > 0.0 ? first : Piece{zero_vector<Action>(d_), 0.0};
    v.second = second.duration > 0.0 ? second : Piece{zero_vector<Action>(d_), 0.0};
    v.g = g;
    vertices_.push_back(v);
    const double d = goal_.distance(x);
    const int id = static_cast<int>(vertices_.size()) - 1;
    if (d < best_distance_ || best_vertex_ < 0) {
      best_distance_ = std::min(best_distance_, d);
      best_vertex_ = id;
    }
    return id;
  }

  void push(int id) {
    const Vertex& v = vertices_[static_cast<std::size_t>(id)];
    if (options_.lattice_search == 2) {
      fifo_.push_back(id);
    } else {
      open_.push({v.g + heuristic(v.state), v.g, id});
    }
  }

  // Mixed-radix key of (p, w): p_i offset by the position range on either side of q_I, w_i by
  // velocity_cells_.
  std::uint64_t key(const LatticeIndex& index) const {
    std::uint64_t k = 0;
    for (int i = 0; i < d_; ++i) {
      k = k * static_cast<std::uint64_t>(2 * position_cells_(i) + 1) +
          static_cast<std::uint64_t>(index(i) + position_cells_(i));
      k = k * static_cast<std::uint64_t>(2 * velocity_cells_(i) + 1) +
          static_cast<std::uint64_t>(index(d_ + i) + velocity_cells_(i));
    }
    return k;
  }
  void check_key_range() const {
    double cells = 1.0;
    for (int i = 0; i < d_; ++i) cells *= (2.0 * position_cells_(i) + 1.0) * (2.0 * velocity_cells_(i) + 1.0);
    if (!(cells < 1.8e19))
      check::fail(where, "the lattice of Delta t = " + check::format_number(dt_) +
                             " has too many vertices to index (" + check::format_number(cells) + ")");
  }

  // The action trajectory x_I -> v; when `accept`, re-simulated and re-checked into `result`
  // as the solution (returns whether it was accepted); otherwise as the approximate plan.
  bool plan_controls(int v, PlanResult<S>& result, std::string& why, bool accept = false) {
    std::vector<int> chain;
    for (int u = v; u > 0; u = vertices_[static_cast<std::size_t>(u)].parent) chain.push_back(u);
    std::reverse(chain.begin(), chain.end());
    ActionTrajectoryOf<S> controls;
    for (const int u : chain) {
      const Vertex& x = vertices_[static_cast<std::size_t>(u)];
      if (x.first.duration > 0.0) controls.append(x.first.action, x.first.duration);
      if (x.second.duration > 0.0) controls.append(x.second.action, x.second.duration);
    }
    if (accept)
      return accept_controls(sys_, checker_, goal_, x0_, std::move(controls), options_.step, result, clock_.start(),
                             options_, stats_);
    if (chain.empty()) return false;
    approximate_controls(sys_, checker_, goal_, x0_, std::move(controls), options_.step, result, why);
    return result.solved;
  }

  // The search graph of the last resolution (each vertex with its edge from its parent; the
  // swath is the edge's closed-form states at the steps of h).
  PlanTree<State, Action> export_tree() const {
    PlanTree<State, Action> t;
    for (const Vertex& v : vertices_) {
      t.states.push_back(v.state);
      t.parents.push_back(v.parent);
      t.actions.push_back(v.first.action);
      t.durations.push_back(v.first.duration + v.second.duration);
      t.swath_begin.push_back(t.swath.size());
      if (v.parent < 0) continue;
      const State& x = vertices_[static_cast<std::size_t>(v.parent)].state;
      const double total = v.first.duration + v.second.duration;
      const int steps = static_cast<int>(std::ceil(total / options_.step - 1e-9));
      const State mid = arc_state(x, v.first.action, v.first.duration);
      for (int k = 1; k < steps; ++k) {
        const double t_k = total * k / steps;
        t.swath.push_back(t_k <= v.first.duration ? arc_state(x, v.first.action, t_k)
                                                  : arc_state(mid, v.second.action, t_k - v.first.duration));
      }
    }
    t.swath_begin.push_back(t.swath.size());
    return t;
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  const PlannerOptions& options_;
  RunClock<S> clock_;
  State x0_;
  PlannerStats stats_;
  int d_ = 0;
  Eigen::VectorXd lower_, upper_, accel_, goal_lo_, goal_hi_, position_unit_;
  Eigen::VectorXi velocity_cells_, position_cells_;
  double dt_ = 0.0;
  bool certify_ = false;
  std::vector<Vertex> vertices_;
  FlatIndexMap index_of_;
  std::priority_queue<Entry, std::vector<Entry>, Later> open_;
  std::deque<int> fifo_;
  int best_vertex_ = -1;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

/// True for the systems the double-integrator lattice applies to.
template <class S>
inline constexpr bool is_integrator_chain = false;
template <int Order, int Dim>
inline constexpr bool is_integrator_chain<systems::IntegratorChain<Order, Dim>> = true;

}  // namespace detail

/// The double-integrator lattice planner (see the file comment) from `start` to `goal`: Delta t =
/// options.primitive_duration (halved up to options.max_refinements times when the lattice is
/// exhausted), search by options.lattice_search, the plan re-simulated with RK4 at options.step.
/// `bounds` bound the positions and speeds of the lattice (finite). Throws
/// kinoplan::invalid_argument for a system other than a chain of integrators of order 2, bad
/// options, a start that is not valid.
template <System S, class Checker>
PlanResult<S> lattice(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                      const collision::StateBounds& bounds, const PlannerOptions& options) {
  if constexpr (!detail::is_integrator_chain<S>) {
    check::fail("lattice", "the double-integrator lattice applies to chains of integrators of order 2 "
                           "(Integrators, order 2) only");
  } else {
    const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, "lattice");
    detail::LatticeRun<S, Checker> run(sys, checker, x0, goal, bounds, options);
    return run.run();
  }
}

}  // namespace kinoplan::planners
