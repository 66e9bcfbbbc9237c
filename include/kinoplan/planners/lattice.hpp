#pragma once
/// \file lattice.hpp
/// Search on the integrator lattices (Section 14.4.1, "A double-integrator lattice" and
/// "Multiple, independent double integrators"; Exercise 2 for the triple integrator;
/// Implementation 10 for the speed-adaptive lattice), for the chains of integrators of order
/// n = 1, 2, 3 (q^(n) = u, q in R^d, |u_i| <= a_i; systems/integrator_chain.hpp), and the
/// acceleration lattice of fully actuated mechanical systems (Figure 14.15, "Unconstrained
/// mechanical systems").
///
/// The lattice. With U_d = {-a_i, 0, a_i} per axis and a constant action over each step, the
/// state after any action sequence from x_1 = (q_1, 0, ..., 0) is, per axis, by (14.21)-(14.22),
///
///     q_k = q_1 + p a_i (Delta t)^2 / 2,    q'_k = w a_i Delta t,    p, w integers      (14.23)
///
/// (the book's (14.23) with a_max = a_i; the q'_1 (k - 1) Delta t term it leaves out vanishes
/// because x_1 has speed 0). Action u_i = s a_i, s in {-1, 0, 1}, maps (p, w) to
/// (p + 2 w + s, w + s). Exercise 2: the same holds for every order. Write derivative j of an
/// axis as c_j a_i delta^(n-j) / (n-j)! (for n = 2 and delta = Delta t: c_0 = p, c_1 = w).
/// Holding s a_i for m delta maps, by Taylor's formula, z_j(T) = sum_k z_{j+k} T^k / k! +
/// s a_i T^(n-j) / (n-j)!,
///
///     c'_j = sum_{k=0}^{n-1-j} C(n-j, k) m^k c_{j+k} + m^(n-j) s,                  (14.23')
///
/// integers again. For the triple integrator (n = 3, m = 1): (c_0, c_1, c_2) -> (c_0 + 3 c_1 +
/// 3 c_2 + s, c_1 + 2 c_2 + s, c_2 + s); higher orders follow the same binomial rows (Exercise
/// 2b; the planner stops at 3, where the extremes of each coordinate along an edge are still
/// roots of a quadratic). Vertices are the integer vectors c, hashed (never an array over the
/// whole lattice); |q^(j)| is bounded by the sample bounds of those coordinates (v_max of the
/// book), and positions by those of the positions, so each resolution has finitely many
/// vertices. Edges are polynomial arcs, evaluated in closed form, never integrated: the planar
/// checker's clearance certifies them by bisection with the motion bound of the arc (its length
/// over [t_a, t_b] is at most (t_b - t_a) times a bound on |q'| there: the larger end for
/// n = 2, q' being affine in t; per axis the ends and the interior extreme for n = 3) for a
/// translating robot; any other robot is checked on the closed-form states at every step h.
/// The bounds are boxes and each derivative is a polynomial, so they are checked at the ends
/// and at the interior roots of the next derivative.
///
/// The speed-adaptive ("conveyor belt") lattice of Implementation 10 (options.
/// lattice_subdivisions = M > 1). The edges of the uniform lattice grow with the speed (Figure
/// 14.13: the belts carry the state farther per step the faster they run), so its resolution
/// is poorest where the motion is fastest. (14.23') shows that any step m delta, m integer,
/// keeps every successor on the fine lattice of delta = Delta t / M, which contains the coarse
/// one. So each vertex takes its own step: the largest m <= M whose edges are no longer than
/// the target length, the length bound of a nominal step Delta t at one nominal speed unit
/// (sum_k |q^(k)| T^k / k! + |a| T^n / n!, at |q'| = |a| Delta t^(n-1) / (n-1)!). At rest and
/// at low speed this is the uniform lattice of step Delta t; as |q'| grows the step shortens
/// (down to delta), which places the reachable belts closer together at high speed, as
/// Section 14.4.1 suggests. Cost stays time, so A* and Dijkstra still return the least-time
/// plan over this lattice. kinoplan-bench lattice-di compares it with the uniform lattices of
/// Delta t and delta.
///
/// Enlarging U_d (options.lattice_action_levels = K > 1; Section 14.4.2, "Resolution issues"):
/// U_d = {-K, ..., K} a_i / K per axis. The units of (14.23') shrink by K, and s ranges over
/// {-K..K} in the same integer maps; the lattice of K = 1 embeds in it (scaled by K), so A*'s
/// plan time can only fall.
///
/// Fully actuated mechanical systems (Figure 14.15; FullyActuatedMechanical, e.g. the two-link
/// arm). q'' = h(q, q', u) is written q'' = u' with u' in U'(q, q') of (14.24), the accelerations
/// some torque in the torque box gives; for fixed (q, q') the map u -> q'' is affine, so U' is
/// a parallelogram (the box sheared by M(q)^-1, shifted by -M^-1 (C q' + g)). The lattice is that
/// of the double integrator with accelerations on the grid {-K, ..., K} A_i / K (K = 4 unless
/// set), so its vertices are exactly those of (14.23) with a_i = A_i / K. Grid extent A_i: the
/// bounding box of U'(x_I), but no more than reaches the speed bound in one Delta t. Figure
/// 14.15a: at each vertex the grid points outside U'(q, q') are refused. Figure 14.15b: U' moves
/// along the edge, so an acceleration admissible at its start may need more torque than there
/// is later; with a bound L_i on |du_i/dt| along the arc (the system's torque_rate_bound, from
/// differentiating the inverse dynamics) the edge is accepted when the torques at the ends are
/// within the box and, over each span of a bisection of [0, Delta t], the torque at the span's
/// midpoint lies within the box shrunk by L_i times the span's half-length: the book's safety
/// layer, thinned where the margin allows (torques_admissible). The torques of the plan are
/// then held constant over steps of at most h, each corrected until the re-simulated speeds at
/// the step's end are the lattice arc's (tracking_torque), so the arm follows the lattice to
/// rounding in its speeds. Joint angles are not wrapped on the lattice: the sample bounds
/// (joint limits) bound them. The A* bound uses A_i.
///
/// Connecting x_I and x_G (Figure 14.14). A start with nonzero derivatives is off the lattice
/// (its origin is (q_I, 0, ..., 0)); a goal region may hold no lattice point. Both are joined to
/// the lattice by the n-piece connection over a duration T: u_0 .. u_{n-1}, each held for T / n,
/// which reaches z_1 from z_0 exactly when, per axis,
///
///     z_1 = Phi(T) z_0 + sum_p Phi((n - 1 - p) T / n) Gamma(T / n) u_p
///
/// (Phi and Gamma: the chain's transition over a time, and the response to a unit input; an
/// n x n linear system, invertible as the chain is controllable), and is admissible when
/// |u_p| <= a_i: a time-limited reachable set of the kind of Figure 14.14. For n = 2 this is
/// u1 + u2 = 2 (v1 - v0) / T, 3 u1 + u2 = 8 (q1 - q0 - v0 T) / T^2. The start is joined to
/// every vertex of its step's sub-lattice it reaches so with T = one or two of its steps; a
/// vertex whose lower bound to X_G is at most two of its steps tries the connection to the
/// centre of X_G with T = one and two steps, and lattice vertices inside X_G are goals
/// themselves.
///
/// The search (Section 2.2): A* (default) with the admissible and consistent heuristic
/// h(x) = max over the axes of a lower bound on the minimum time to the goal's interval (see
/// double_integrator_time_to_box, applied to each pair of consecutive derivatives), Dijkstra
/// (h = 0), or breadth-first (FIFO; "approximately time-optimal" as the book says, since every
/// uniform lattice edge lasts Delta t). Cost = time. A goal is declared when popped, so A* and
/// Dijkstra return a plan of least time on the lattice (with its connections). Resolution
/// completeness (Section 14.4.1): when the search exhausts the lattice, Delta t is halved and
/// the search starts again, up to max_refinements times. The plan is re-simulated with RK4 at
/// step h and re-checked before it is returned (RK4 is exact for polynomial arcs of degree up to
/// 4, up to rounding).
///
/// Deterministic (no randomness; ties in the open list go to the larger g, then the older vertex).

#include <Eigen/Core>
#include <algorithm>
#include <array>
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
#include "kinoplan/collision/robot2d.hpp"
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

/// A fully actuated mechanical system q'' = h(q, q', u) (Sections 13.3-13.4, (13.148)) that the
/// acceleration lattice of Figure 14.15 applies to: state (q, q'), one torque per coordinate
/// within the box of its action set, the inverse dynamics u(q, q', q'') (the map (14.24) inverts)
/// and a bound on |du_i/dt| along an arc of constant acceleration given the speeds at its ends
/// (the safety margin of Figure 14.15b). systems::TwoLinkArm is one.
template <class S>
concept FullyActuatedMechanical =
    System<S> && requires(const S& s, const typename S::Configuration& q) {
      { s.inverse_dynamics(q, q, q) } -> std::convertible_to<typename S::Action>;
      { s.torque_rate_bound(q, q, q) } -> std::convertible_to<typename S::Action>;
      { s.mass_matrix(q) };
    };

namespace detail {

/// The highest order of integrator chain the lattice plans for: the extremes of a coordinate
/// along an edge are found in closed form as the roots of its derivative, of degree <= 2.
inline constexpr int kMaxLatticeOrder = 3;
/// The acceleration lattice's torque check halves a span of an edge at most this many times.
inline constexpr int kTorqueBisectionDepth = 12;

inline double factorial(int k) {
  double f = 1.0;
  for (int i = 2; i <= k; ++i) f *= i;
  return f;
}
inline std::int64_t binomial(int r, int k) {
  std::int64_t b = 1;
  for (int i = 1; i <= k; ++i) b = b * (r - k + i) / i;
  return b;
}

/// One axis of a chain of order n: its derivatives z_0 (position) .. z_{n-1}, and their lattice
/// coordinates.
using AxisState = std::array<double, kMaxLatticeOrder>;
using AxisIndex = std::array<int, kMaxLatticeOrder>;

/// z after t under the constant input u: z_j(t) = sum_k z_{j+k} t^k / k! + u t^(n-j) / (n-j)!
/// ((13.37) integrated; (14.21)-(14.22) for n = 2), by Horner's rule with z_n = u.
inline AxisState axis_after(int n, const AxisState& z, double u, double t) {
  AxisState y{};
  for (int j = 0; j < n; ++j) {
    double value = u;
    for (int k = n - j; k >= 1; --k) value = z[static_cast<std::size_t>(j + k - 1)] + value * t / k;
    y[static_cast<std::size_t>(j)] = value;
  }
  return y;
}

/// The n-piece connection of lattice.hpp's file comment over duration T for one axis: the
/// inputs u_0..u_{n-1}, each held for T / n, and whether all are within [-a, a] (up to rounding).
struct AxisConnection {
  AxisState u{};
  bool admissible = false;
};
inline AxisConnection connect_axis(int n, const AxisState& z0, const AxisState& z1, double T, double a) {
  // z(T) = Phi(T) z0 + sum_p Phi((n - 1 - p) tau) Gamma(tau) u_p with tau = T / n: an n x n
  // linear system, invertible because the chain is controllable (Section 15.4.2).
  const double tau = T / n;
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLatticeOrder, kMaxLatticeOrder>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLatticeOrder, 1>;
  Small m(n, n);
  SmallVector rhs(n);
  const AxisState drift = axis_after(n, z0, 0.0, T);
  for (int j = 0; j < n; ++j) rhs(j) = z1[static_cast<std::size_t>(j)] - drift[static_cast<std::size_t>(j)];
  for (int p = 0; p < n; ++p) {
    const AxisState column = axis_after(n, axis_after(n, AxisState{}, 1.0, tau), 0.0, (n - 1 - p) * tau);
    for (int j = 0; j < n; ++j) m(j, p) = column[static_cast<std::size_t>(j)];
  }
  const SmallVector u = m.partialPivLu().solve(rhs);
  AxisConnection c;
  const double slack = 1e-12 * a;
  c.admissible = true;
  for (int p = 0; p < n; ++p) {
    c.admissible = c.admissible && std::isfinite(u(p)) && std::abs(u(p)) <= a + slack;
    c.u[static_cast<std::size_t>(p)] = std::isfinite(u(p)) ? std::clamp(u(p), -a, a) : 0.0;
  }
  return c;
}

/// The lattice search of lattice.hpp for an IntegratorChain of order 1 to 3.
template <class S, class Checker>
class LatticeRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  /// Lattice coordinates of (14.23), laid out as the state: entry j d + i counts units
  /// a_i delta^(n-j) / (n-j)! of derivative j of axis i (q_I subtracted from the positions).
  /// Signs: one action's s in {-1, 0, 1}^d.
  using LatticeIndex = Eigen::Matrix<int, State::RowsAtCompileTime, 1>;
  using Signs = Eigen::Matrix<int, Action::RowsAtCompileTime, 1>;
  static constexpr const char* where = "lattice";
  /// The acceleration lattice of a fully actuated mechanical system (Figure 14.15) rather than
  /// an integrator chain: the lattice's actions are accelerations q'' = u', admissible where the
  /// torques they take stay within the torque box along the whole edge.
  static constexpr bool mechanical = FullyActuatedMechanical<S>;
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
    if constexpr (mechanical) {
      n_ = 2;
      d_ = sys.action_dim();
    } else {
      n_ = sys.order();
      if (n_ < 1 || n_ > kMaxLatticeOrder)
        check::fail(where, "the integrator lattice needs a chain of integrators of order 1 to 3, got order " +
                               std::to_string(n_));
      d_ = sys.dim();
    }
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
      if constexpr (mechanical) {
        if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
          check::fail(where, "the acceleration lattice needs finite torque limits on each joint, joint " +
                                 std::to_string(i) + " allows [" + check::format_number(lo) + ", " +
                                 check::format_number(hi) + "]");
      } else {
        accel_(i) = std::min(-lo, hi);
        if (!std::isfinite(accel_(i)) || !(accel_(i) > 0.0))
          check::fail(where, "the lattice needs a finite input bound a_i > 0 on each axis, axis " +
                                 std::to_string(i) + " allows [" + check::format_number(lo) + ", " +
                                 check::format_number(hi) + "]");
      }
    }
    if constexpr (mechanical) {
      // The grid's extent: U'(x_I)'s bounding box, but no more than a step of Delta t takes to
      // reach the speed bound (larger accelerations would leave the speed bounds at once, and
      // would coarsen the lattice's units for nothing).
      accel_ = start_acceleration_extent();
      for (int i = 0; i < d_; ++i) {
        const double speed = std::max(std::abs(lower_(d_ + i)), std::abs(upper_(d_ + i)));
        // (1 - 1e-6): the speed units then divide the bound with a little room, so that no vertex
        // sits exactly on it, where the re-simulated plan (rounding, or a tracking step clipped at
        // the torque limit: tracking_torque) could leave it.
        accel_(i) = std::min(accel_(i), speed / options.primitive_duration * (1.0 - 1e-6));
        if (!(accel_(i) > 0.0))
          check::fail(where, "the acceleration lattice needs room to move joint " + std::to_string(i) +
                                 ": its speed bounds and U'(x_I) allow no acceleration");
      }
    }
    levels_ = options.lattice_action_levels > 0 ? options.lattice_action_levels : (mechanical ? 4 : 1);
    if (options.lattice_subdivisions > 1 && n_ < 2)
      check::fail(where, "lattice_subdivisions > 1 (the speed-adaptive lattice) needs a chain of order 2 or 3, "
                         "got order " + std::to_string(n_));
    goal_lo_ = Eigen::VectorXd(n_ * d_);
    goal_hi_ = Eigen::VectorXd(n_ * d_);
    for (int i = 0; i < n_ * d_; ++i) {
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

  /// Every vertex of the last resolution's search with its lattice coordinates (LatticeIndex;
  /// start and goal connection vertices have none and are left out).
  std::vector<std::pair<State, LatticeIndex>> lattice_states() const {
    std::vector<std::pair<State, LatticeIndex>> out;
    for (const Vertex& v : vertices_)
      if (v.on_lattice) out.emplace_back(v.state, v.index);
    return out;
  }

  /// The lattice's finest time step delta of the last resolution searched: Delta t, or
  /// Delta t / lattice_subdivisions for the speed-adaptive lattice.
  double fine_step() const { return delta_; }

private:
  // One constant-action piece of an edge: `action` held for `duration` after the previous piece.
  struct Piece {
    Action action;
    double duration;
  };
  // An edge: up to n pieces (a lattice edge has one, a connection n); make it by empty_edge.
  struct Edge {
    std::array<Piece, kMaxLatticeOrder> pieces{};
    int count = 0;
    const Piece& piece(int p) const { return pieces[static_cast<std::size_t>(p)]; }
    Piece& piece(int p) { return pieces[static_cast<std::size_t>(p)]; }
    double duration() const {
      double t = 0.0;
      for (int k = 0; k < count; ++k) t += piece(k).duration;
      return t;
    }
  };
  struct Vertex {
    State state;
    LatticeIndex index;     // the lattice coordinates when on_lattice
    bool on_lattice = true;
    bool goal = false;      // reached X_G (a lattice vertex in X_G, or the goal connection's end)
    int parent = -1;
    Edge edge;              // from the parent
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

  // An edge of no pieces, every action zero (a fixed-size Action is not initialised otherwise).
  Edge empty_edge() const {
    Edge edge;
    for (auto& piece : edge.pieces) piece = {zero_vector<Action>(d_), 0.0};
    return edge;
  }

  // One search of the lattice of step dt: "goal reached" (result filled), "lattice exhausted",
  // or the clock's reason.
  std::string search(double dt, PlanResult<S>& result) {
    dt_ = dt;
    subdivisions_ = options_.lattice_subdivisions;
    delta_ = dt / subdivisions_;
    vertices_.clear();
    index_of_.clear();
    open_ = {};
    fifo_.clear();
    best_vertex_ = -1;
    unit_ = Eigen::VectorXd(n_ * d_);
    index_bound_ = Eigen::VectorXi(n_ * d_);
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < d_; ++i) {
        const int c = j * d_ + i;
        unit_(c) = accel_(i) / levels_ * std::pow(delta_, n_ - j) / factorial(n_ - j);
        if (j == 0) {
          index_bound_(c) = static_cast<int>(std::min(1e9, std::ceil((upper_(c) - lower_(c)) / unit_(c)) + 1.0));
        } else {
          const double bound = std::max(std::abs(lower_(c)), std::abs(upper_(c)));
          index_bound_(c) = static_cast<int>(std::min(1e9, std::floor(bound / unit_(c))));
        }
      }
    // The segment length every edge is held near on the speed-adaptive lattice: that of a
    // nominal step Delta t at one nominal speed unit (a Delta t^(n-1) / (n-1)! per axis).
    if (n_ >= 2) {
      State one = zero_vector<State>(n_ * d_);
      for (int i = 0; i < d_; ++i) one(d_ + i) = accel_(i) * std::pow(dt, n_ - 1) / factorial(n_ - 1);
      target_length_ = length_bound(one, dt);
    }
    check_key_range();
    // x_I: on the lattice when at rest (its origin); otherwise joined to the vertices it reaches
    // by an n-piece connection of one or two of its steps.
    const bool at_rest = x0_.tail((n_ - 1) * d_).isZero(0.0);
    const int root = add_vertex(x0_, LatticeIndex::Zero(n_ * d_), at_rest, -1, empty_edge(), 0.0);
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

  // Upper bound on the length of the path of the positions over t from x under any action:
  // sum_k |q^(k)| t^k / k! + |a| t^n / n! (Euclidean norms over the axes).
  double length_bound(const State& x, double t) const {
    double length = accel_.norm() * std::pow(t, n_) / factorial(n_);
    for (int k = 1; k < n_; ++k) length += x.segment(k * d_, d_).norm() * std::pow(t, k) / factorial(k);
    return length;
  }

  // The speed-adaptive step of Implementation 10 at x, in units of delta: the largest m <=
  // lattice_subdivisions whose edges from x are no longer than the target length (at least 1).
  // Uniform lattice (lattice_subdivisions = 1): always 1. Any multiple of delta keeps the
  // successors on the fine lattice (see the file comment), so the vertices stay exact.
  int step_multiple(const State& x) const {
    for (int m = subdivisions_; m > 1; --m)
      if (length_bound(x, m * delta_) <= target_length_ * (1.0 + 1e-12)) return m;
    return 1;
  }

  // The lattice successors of v ((2K + 1)^d actions over its step m delta, K = levels_; the zero action at rest is
  // skipped) and, when v may be near enough, the connection to the centre of X_G.
  void expand(int v) {
    const Vertex from = vertices_[static_cast<std::size_t>(v)];
    const double clearance_from = clearance_at(from.state);
    const int m = step_multiple(from.state);
    if (!from.on_lattice && v == 0) connect_start(v, clearance_from, m);
    if (from.on_lattice) {
      const bool at_rest = from.index.tail((n_ - 1) * d_).isZero();
      Signs signs = Signs::Constant(d_, -levels_);
      while (true) {
        if (!(signs.isZero() && at_rest)) try_lattice_edge(v, from, clearance_from, signs, m);
        int i = 0;
        while (i < d_ && signs(i) == levels_) signs(i++) = -levels_;
        if (i == d_) break;
        ++signs(i);
      }
    }
    const double step = m * delta_;
    if (time_to_goal_bound(from.state) > 2.0 * step) return;
    for (const double T : {step, 2.0 * step}) {
      Edge edge = empty_edge();
      if (!connection(from.state, goal_.center(), T, edge)) continue;
      if (!edge_valid(from.state, clearance_from, edge)) continue;
      const int id = add_vertex(goal_center_state(), LatticeIndex::Zero(n_ * d_), false, v, edge, from.g + T);
      vertices_[static_cast<std::size_t>(id)].goal = goal_.contains(vertices_[static_cast<std::size_t>(id)].state);
      push(id);
    }
  }

  // The successor of `from` under the signs s held for m delta: by (14.23) generalised, per
  // axis c'_j = sum_{k < n-j} C(n-j, k) m^k c_{j+k} + m^(n-j) s (integers, see the file comment).
  void try_lattice_edge(int v, const Vertex& from, double clearance_from, const Signs& signs, int m) {
    LatticeIndex next(n_ * d_);
    for (int i = 0; i < d_; ++i)
      for (int j = 0; j < n_; ++j) {
        std::int64_t c = ipow(m, n_ - j) * signs(i);
        for (int k = 0; j + k < n_; ++k) c += binomial(n_ - j, k) * ipow(m, k) * from.index((j + k) * d_ + i);
        if (std::abs(c) > index_bound_(j * d_ + i)) return;
        next(j * d_ + i) = static_cast<int>(c);
      }
    const double duration = m * delta_;
    const double g = from.g + duration;
    const std::uint64_t k = key(next);
    const int found = index_of_.find(k);
    if (found >= 0 && !(g < vertices_[static_cast<std::size_t>(found)].g)) return;
    ++stats_.propagations;
    const State x = lattice_state(next);
    Edge edge = empty_edge();
    edge.count = 1;
    edge.piece(0).duration = duration;
    for (int i = 0; i < d_; ++i) edge.piece(0).action(i) = signs(i) * accel_(i) / levels_;
    if (!edge_valid(from.state, clearance_from, edge)) return;
    reach(v, x, next, k, found, edge, g);
  }

  static std::int64_t ipow(int base, int exponent) {
    std::int64_t p = 1;
    for (int k = 0; k < exponent; ++k) p *= base;
    return p;
  }

  // The lattice vertex x (coordinates `index`, key k, id `found` or -1 when new) reached from
  // `parent` by `edge` at cost g, cheaper than before: added, or relaxed and queued again (A*
  // with reopening).
  void reach(int parent, const State& x, const LatticeIndex& index, std::uint64_t k, int found, const Edge& edge,
             double g) {
    if (found >= 0) {
      Vertex& old = vertices_[static_cast<std::size_t>(found)];
      old.parent = parent;
      old.edge = edge;
      old.g = g;
      push(found);
      return;
    }
    const int id = add_vertex(x, index, true, parent, edge, g);
    index_of_.insert(k, id);
    vertices_[static_cast<std::size_t>(id)].goal = goal_.contains(x);
    push(id);
  }

  // x_I joined to the lattice vertices its n-piece connections of m delta and 2 m delta reach
  // (m: its adaptive step). Candidates are the vertices of the sub-lattice of step m delta
  // (coordinates multiples of m^(n-j)) within the reachable box of each axis: derivative j lies
  // within a T^(n-j) / (n-j)! of its drift, the exact extent of the time-limited reachable set
  // (Figure 14.14) along that coordinate.
  void connect_start(int root, double clearance_start, int m) {
    for (const double T : {m * delta_, 2.0 * m * delta_}) {
      std::vector<std::vector<AxisIndex>> axis(static_cast<std::size_t>(d_));  // per axis: admissible indices
      bool any = true;
      for (int i = 0; i < d_ && any; ++i) {
        const double a = accel_(i);
        const AxisState z0 = axis_of(x0_, i), drift = axis_after(n_, z0, 0.0, T);
        AxisIndex lo{}, hi{}, stride{};
        for (int j = 0; j < n_; ++j) {
          const int c = j * d_ + i;
          stride[static_cast<std::size_t>(j)] = static_cast<int>(ipow(m, n_ - j));
          const double unit = unit_(c) * stride[static_cast<std::size_t>(j)];
          const double offset = j == 0 ? x0_(i) : 0.0;
          const double extent = a * std::pow(T, n_ - j) / factorial(n_ - j);
          lo[static_cast<std::size_t>(j)] = static_cast<int>(std::ceil((drift[static_cast<std::size_t>(j)] - offset - extent) / unit));
          hi[static_cast<std::size_t>(j)] = static_cast<int>(std::floor((drift[static_cast<std::size_t>(j)] - offset + extent) / unit));
          if (lo[static_cast<std::size_t>(j)] > hi[static_cast<std::size_t>(j)]) any = false;
        }
        AxisIndex pick = lo;
        auto& list = axis[static_cast<std::size_t>(i)];
        while (any) {
          AxisIndex index{};
          AxisState z1{};
          bool inside = true;
          for (int j = 0; j < n_; ++j) {
            index[static_cast<std::size_t>(j)] = pick[static_cast<std::size_t>(j)] * stride[static_cast<std::size_t>(j)];
            inside = inside && std::abs(index[static_cast<std::size_t>(j)]) <= index_bound_(j * d_ + i);
            z1[static_cast<std::size_t>(j)] = (j == 0 ? x0_(i) : 0.0) + index[static_cast<std::size_t>(j)] * unit_(j * d_ + i);
          }
          if (inside && connect_axis(n_, z0, z1, T, a).admissible) list.push_back(index);
          int j = 0;
          while (j < n_ && ++pick[static_cast<std::size_t>(j)] > hi[static_cast<std::size_t>(j)])
            pick[static_cast<std::size_t>(j)] = lo[static_cast<std::size_t>(j)], ++j;
          if (j == n_) break;
        }
        any = !list.empty();
      }
      if (!any) continue;
      // Every combination over the axes.
      std::vector<std::size_t> pick(static_cast<std::size_t>(d_), 0);
      while (true) {
        LatticeIndex index(n_ * d_);
        for (int i = 0; i < d_; ++i)
          for (int j = 0; j < n_; ++j)
            index(j * d_ + i) = axis[static_cast<std::size_t>(i)][pick[static_cast<std::size_t>(i)]][static_cast<std::size_t>(j)];
        const State x = lattice_state(index);
        Edge edge = empty_edge();
        const std::uint64_t k = key(index);
        const int found = index_of_.find(k);
        if ((found < 0 || T < vertices_[static_cast<std::size_t>(found)].g) && connection(x0_, x, T, edge) &&
            edge_valid(x0_, clearance_start, edge)) {
          ++stats_.propagations;
          reach(root, x, index, k, found, edge, T);
        }
        std::size_t i = 0;
        while (i < pick.size() && ++pick[i] == axis[i].size()) pick[i++] = 0;
        if (i == pick.size()) break;
      }
    }
  }

  AxisState axis_of(const auto& x, int i) const {
    AxisState z{};
    for (int j = 0; j < n_; ++j) z[static_cast<std::size_t>(j)] = x(j * d_ + i);
    return z;
  }

  // The n-piece connection from x to y over T (false when an axis needs more than a_i).
  bool connection(const State& x, const Eigen::VectorXd& y, double T, Edge& edge) const {
    edge.count = n_;
    for (int p = 0; p < n_; ++p) edge.piece(p).duration = T / n_;
    for (int i = 0; i < d_; ++i) {
      const AxisConnection c = connect_axis(n_, axis_of(x, i), axis_of(y, i), T, accel_(i));
      if (!c.admissible) return false;
      for (int p = 0; p < n_; ++p) edge.piece(p).action(i) = c.u[static_cast<std::size_t>(p)];
    }
    return true;
  }

  // The state t after x under the constant action u, in closed form (axis_after per axis).
  State arc_state(const State& x, const Action& u, double t) const {
    State y = x;
    for (int i = 0; i < d_; ++i) {
      const AxisState z = axis_after(n_, axis_of(x, i), u(i), t);
      for (int j = 0; j < n_; ++j) y(j * d_ + i) = z[static_cast<std::size_t>(j)];
    }
    return y;
  }

  // The edge's pieces in turn from x: violation-free (bounds, phase constraints and
  // collision), checked in closed form. (`clearance_x`: clearance_at(x), computed once for all
  // the edges from x.)
  bool edge_valid(const State& x, double clearance_x, const Edge& edge) {
    State at = x;
    double clearance = clearance_x;
    for (int p = 0; p < edge.count; ++p) {
      const Piece& piece = edge.piece(p);
      if (p > 0) clearance = clearance_at(at);
      if (!arc_valid(at, clearance, piece.action, piece.duration)) return false;
      at = arc_state(at, piece.action, piece.duration);
    }
    return true;
  }

  // The clearance at x when arcs are certified by clearance, else NaN (unused).
  double clearance_at(const State& x) const {
    if constexpr (certifies_arcs) {
      if (certify_) return checker_.clearance(x);
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  // The times in (0, T) where derivative j of axis i is extreme along the arc: the roots of
  // derivative j + 1, a polynomial of degree n - 1 - j <= 2 in t.
  template <class F>
  void for_each_extreme(const State& x, const Action& u, double T, F&& f) const {
    for (int i = 0; i < d_; ++i) {
      const AxisState z = axis_of(x, i);
      for (int j = 0; j + 1 < n_; ++j) {
        // derivative j + 1 at t: c0 + c1 t + c2 t^2.
        const int degree = n_ - 1 - j;
        const double c0 = z[static_cast<std::size_t>(j + 1)];
        const double c1 = degree >= 2 ? z[static_cast<std::size_t>(j + 2)] : u(i);
        const double c2 = degree >= 2 ? 0.5 * u(i) : 0.0;
        if (c2 == 0.0) {
          if (c1 != 0.0) {
            const double t = -c0 / c1;
            if (t > 0.0 && t < T) f(t);
          }
          continue;
        }
        const double disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc < 0.0) continue;
        const double root = std::sqrt(disc);
        for (const double t : {(-c1 - root) / (2.0 * c2), (-c1 + root) / (2.0 * c2)})
          if (t > 0.0 && t < T) f(t);
      }
    }
  }

  // Upper bound on the speed |q'(t)| over [0, T]: for n = 2 the larger end (q' is affine, its
  // norm convex); otherwise per axis the largest |q'_i| at the ends and its extremes.
  double speed_bound(const State& x, const State& end, const Action& u, double T) const {
    if (n_ == 1) return u.norm();
    if (n_ == 2) return std::max(x.segment(d_, d_).norm(), end.segment(d_, d_).norm());
    double sum = 0.0;
    for (int i = 0; i < d_; ++i) {
      double peak = std::max(std::abs(x(d_ + i)), std::abs(end(d_ + i)));
      const double acc = x(2 * d_ + i);
      if (u(i) != 0.0) {
        const double t = -acc / u(i);
        if (t > 0.0 && t < T) peak = std::max(peak, std::abs(arc_state(x, u, t)(d_ + i)));
      }
      sum += peak * peak;
    }
    return std::sqrt(sum);
  }

  bool arc_valid(const State& x, double clearance_x, const Action& u, double T) {
    if constexpr (mechanical) {
      if (!torques_admissible(x, u, T)) return false;
    }
    // Each derivative is a polynomial in t and the bounds are boxes: the ends and the interior
    // extremes decide them, checked there (with the phase constraints).
    ++stats_.collision_checks;
    const State end = arc_state(x, u, T);
    if (!in_bounds(end) || !checker_.is_valid(end)) return false;
    bool extremes_valid = true;
    for_each_extreme(x, u, T, [&](double t) {
      if (!extremes_valid) return;
      const State extreme = arc_state(x, u, t);
      extremes_valid = in_bounds(extreme) && checker_.is_valid(extreme);
    });
    if (!extremes_valid) return false;
    if constexpr (certifies_arcs) {
      if (certify_) {
        const double motion = speed_bound(x, end, u, T) * T;  // the arc's length bound over s in [0, 1]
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

  // Derivative j of every axis of x (j = 0: the positions q, 1: the speeds q'), copied
  // coefficient by coefficient (GCC warns falsely about Eigen's packet loads from a dynamic
  // block of a fixed-size state).
  Action derivative(const State& x, int j) const {
    Action v = zero_vector<Action>(d_);
    for (int i = 0; i < d_; ++i) v(i) = x(j * d_ + i);
    return v;
  }

  // The torques u = inverse_dynamics(q, q', a) that hold the acceleration a at x.
  Action torque_at(const State& x, const Action& a) const
    requires mechanical
  {
    return sys_.inverse_dynamics(derivative(x, 0), derivative(x, 1), a);
  }

  // A mechanical system takes torques, held constant over steps of tau <= h: the torque of
  // step k of the arc of acceleration a from `at`, with `simulated` the re-simulated state at
  // the step's start (advanced here, exactly as verify_controls will simulate it: RK4, one step).
  // It starts from the arc's torque at the step's midpoint (within the torque box, as the
  // whole arc is; held, it gives a at the midpoint and a + O(tau) around it) and is corrected by
  // Newton steps du = M(q) dw / tau until the simulated speeds at the step's end are the arc's
  // (up to rounding). Without this the simulated motion would drift from the arc by O(tau^2) per
  // unit time, and a vertex on a speed bound would leave it; with it the drift is in the
  // positions only, O(tau^3) per step. The torque is kept within the box.
  Action tracking_torque(State& simulated, const State& at, const Action& a, int k, double tau) const
    requires mechanical
  {
    RK4 integrator;
    const State target = arc_state(at, a, (k + 1) * tau);
    Action torque = torque_at(arc_state(at, a, (k + 0.5) * tau), a);
    const Action& lo = sys_.action_set().lower();
    const Action& hi = sys_.action_set().upper();
    State next = advance(integrator, sys_, simulated, torque, tau, options_.step);
    for (int iteration = 0; iteration < 4; ++iteration) {
      const Action error = derivative(target, 1) - derivative(next, 1);
      if (!(error.norm() > 1e-14 * (1.0 + derivative(target, 1).norm()))) break;
      torque = (torque + sys_.mass_matrix(derivative(next, 0)) * error / tau).cwiseMax(lo).cwiseMin(hi);
      next = advance(integrator, sys_, simulated, torque, tau, options_.step);
    }
    simulated = next;
    return torque;
  }

  // The acceleration lattice's extent A_i: the bounding box of U'(x_I) of (14.24), the
  // parallelogram M(q_I)^-1 (U - c(x_I)) with c = C q' + g (Figure 14.15a), over its corners.
  // The grid {-K, ..., K} A_i / K covers it; the points outside U'(q, q') at a vertex are
  // refused there by the torque check.
  Eigen::VectorXd start_acceleration_extent() const
    requires mechanical
  {
    const auto inverse = sys_.mass_matrix(derivative(x0_, 0)).inverse().eval();
    const Action bias = torque_at(x0_, zero_vector<Action>(d_));
    Eigen::VectorXd extent = Eigen::VectorXd::Zero(d_);
    for (int corner = 0; corner < (1 << d_); ++corner) {
      Action torque = zero_vector<Action>(d_);
      for (int i = 0; i < d_; ++i)
        torque(i) = (corner >> i & 1) ? sys_.action_set().upper()(i) : sys_.action_set().lower()(i);
      const Action a = inverse * (torque - bias);
      for (int i = 0; i < d_; ++i) extent(i) = std::max(extent(i), std::abs(a(i)));
    }
    return extent;
  }

  // Whether the torques u(t) = inverse_dynamics(q(t), q'(t), a) stay within the torque box for
  // every t in [0, T] along the arc of constant acceleration a from x (Figure 14.15b). The ends
  // are checked first (a grid point outside U'(q, q') of the vertex fails at once); then each
  // span [t0, t1] of a bisection is certified when, with L_i = torque_rate_bound over the span
  // and r = (t1 - t0) / 2, the torque at its midpoint lies within the box shrunk by L_i r: the
  // book's safety layer, removed from U' over the span only. A midpoint outside the box refutes
  // the edge; a span that is neither is halved, up to kTorqueBisectionDepth times (then the
  // edge is refused, conservatively).
  bool torques_admissible(const State& x, const Action& a, double T) const
    requires mechanical
  {
    const Action& lo = sys_.action_set().lower();
    const Action& hi = sys_.action_set().upper();
    const auto within = [&](const Action& u, const Action& margin) {
      return ((u - margin).array() >= lo.array()).all() && ((u + margin).array() <= hi.array()).all();
    };
    const Action none = zero_vector<Action>(d_);
    const State end = arc_state(x, a, T);
    if (!within(torque_at(x, a), none) || !within(torque_at(end, a), none)) return false;
    struct Span {
      double t0, t1;
      int depth;
    };
    std::array<Span, kTorqueBisectionDepth + 2> stack{};
    int top = 0;
    stack[0] = {0.0, T, 0};
    while (top >= 0) {
      const Span span = stack[static_cast<std::size_t>(top--)];
      const double mid = 0.5 * (span.t0 + span.t1), radius = 0.5 * (span.t1 - span.t0);
      const State at = arc_state(x, a, mid);
      const Action torque = torque_at(at, a);
      if (!within(torque, none)) return false;
      const Action w0 = derivative(x, 1) + a * span.t0, w1 = derivative(x, 1) + a * span.t1;
      if (within(torque, sys_.torque_rate_bound(w0, w1, a) * radius)) continue;
      if (span.depth == kTorqueBisectionDepth) return false;
      stack[static_cast<std::size_t>(++top)] = {span.t0, mid, span.depth + 1};
      stack[static_cast<std::size_t>(++top)] = {mid, span.t1, span.depth + 1};
    }
    return true;
  }

  State lattice_state(const LatticeIndex& index) const {
    State x = zero_vector<State>(n_ * d_);
    for (int c = 0; c < n_ * d_; ++c) x(c) = (c < d_ ? x0_(c) : 0.0) + index(c) * unit_(c);
    return x;
  }

  State goal_center_state() const {
    State x = zero_vector<State>(n_ * d_);
    for (int i = 0; i < n_ * d_; ++i) x(i) = goal_.center()(i);
    return x;
  }

  // The lattice's own bounds (the sample bounds; the checker may have none).
  bool in_bounds(const State& x) const {
    for (int i = 0; i < n_ * d_; ++i)
      if (!(x(i) >= lower_(i) && x(i) <= upper_(i))) return false;
    return true;
  }

  // A* (lattice_search 0): the consistent lower bound on the time to X_G; 0 for the others.
  double heuristic(const State& x) const { return options_.lattice_search == 0 ? time_to_goal_bound(x) : 0.0; }

  // A lower bound on the time to X_G: the max over the axes and over the consecutive pairs of
  // derivatives (q^(j), q^(j+1)) of double_integrator_time_to_box into X_G's intervals, with
  // q^(j+2) bounded by a_i (j + 2 = n) or by its sample bounds (every lattice motion keeps it
  // within them), and q^(j+1) by its sample bounds. Each pair is the exact minimum time of a
  // relaxation (a double integrator whose input is the next derivative), so the maximum is
  // admissible and consistent. Order 1: the distance to the interval over a_i.
  double time_to_goal_bound(const State& x) const {
    double h = 0.0;
    for (int i = 0; i < d_; ++i) {
      if (n_ == 1) {
        const double gap = std::max({goal_lo_(i) - x(i), x(i) - goal_hi_(i), 0.0});
        h = std::max(h, gap / accel_(i));
        continue;
      }
      for (int j = 0; j + 1 < n_; ++j) {
        const int c = j * d_ + i, next = c + d_;
        const double input = j + 2 == n_ ? accel_(i)
                                         : std::max(std::abs(lower_(next + d_)), std::abs(upper_(next + d_)));
        const double cap = std::max(std::abs(lower_(next)), std::abs(upper_(next)));
        if (!(input > 0.0)) continue;  // a derivative bounded to 0: no motion bound from this pair
        h = std::max(h, double_integrator_time_to_box(x(c), x(next), goal_lo_(c), goal_hi_(c), goal_lo_(next),
                                                      goal_hi_(next), input, cap));
      }
    }
    return h;
  }

  int add_vertex(const State& x, const LatticeIndex& index, bool on_lattice, int parent, const Edge& edge,
                 double g) {
    Vertex v;
    v.state = x;
    v.index = index;
    v.on_lattice = on_lattice;
    v.parent = parent;
    v.edge = edge;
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

  // Mixed-radix key of the lattice coordinates, each offset by its bound.
  std::uint64_t key(const LatticeIndex& index) const {
    std::uint64_t k = 0;
    for (int c = 0; c < n_ * d_; ++c)
      k = k * static_cast<std::uint64_t>(2 * index_bound_(c) + 1) + static_cast<std::uint64_t>(index(c) + index_bound_(c));
    return k;
  }
  void check_key_range() const {
    double cells = 1.0;
    for (int c = 0; c < n_ * d_; ++c) cells *= 2.0 * index_bound_(c) + 1.0;
    if (!(cells < 1.8e19))
      check::fail(where, "the lattice of Delta t = " + check::format_number(dt_) +
                             (subdivisions_ > 1 ? " / " + std::to_string(subdivisions_) : std::string()) +
                             " has too many vertices to index (" + check::format_number(cells) + ")");
  }

  // The action trajectory x_I -> v; when `accept`, re-simulated and re-checked into `result`
  // as the solution (returns whether it was accepted); otherwise as the approximate plan.
  bool plan_controls(int v, PlanResult<S>& result, std::string& why, bool accept = false) {
    std::vector<int> chain;
    for (int u = v; u > 0; u = vertices_[static_cast<std::size_t>(u)].parent) chain.push_back(u);
    std::reverse(chain.begin(), chain.end());
    ActionTrajectoryOf<S> controls;
    State simulated = x0_;  // the arm's re-simulated state (mechanical systems)
    for (const int u : chain) {
      const Vertex& x = vertices_[static_cast<std::size_t>(u)];
      State at = vertices_[static_cast<std::size_t>(x.parent)].state;
      for (int p = 0; p < x.edge.count; ++p) {
        const Piece& piece = x.edge.piece(p);
        if (!(piece.duration > 0.0)) continue;
        if constexpr (mechanical) {
          const int steps = substeps_for(piece.duration, options_.step);
          const double tau = piece.duration / steps;
          for (int k = 0; k < steps; ++k)
            controls.append(tracking_torque(simulated, at, piece.action, k, tau), tau);
          at = arc_state(at, piece.action, piece.duration);
        } else {
          controls.append(piece.action, piece.duration);
        }
      }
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
      const double total = v.edge.duration();
      t.states.push_back(v.state);
      t.parents.push_back(v.parent);
      if constexpr (mechanical) {  // the torques at the edge's start
        t.actions.push_back(v.parent < 0 ? v.edge.piece(0).action
                                         : torque_at(vertices_[static_cast<std::size_t>(v.parent)].state,
                                                     v.edge.piece(0).action));
      } else {
        t.actions.push_back(v.edge.piece(0).action);
      }
      t.durations.push_back(total);
      t.swath_begin.push_back(t.swath.size());
      if (v.parent < 0) continue;
      const int steps = static_cast<int>(std::ceil(total / options_.step - 1e-9));
      State at = vertices_[static_cast<std::size_t>(v.parent)].state;
      double begin = 0.0;  // the start time of piece p
      int p = 0;
      for (int k = 1; k < steps; ++k) {
        const double t_k = total * k / steps;
        while (p + 1 < v.edge.count && t_k > begin + v.edge.piece(p).duration) {
          at = arc_state(at, v.edge.piece(p).action, v.edge.piece(p).duration);
          begin += v.edge.piece(p).duration;
          ++p;
        }
        t.swath.push_back(arc_state(at, v.edge.piece(p).action, t_k - begin));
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
  int n_ = 2, d_ = 0;
  Eigen::VectorXd lower_, upper_, accel_, goal_lo_, goal_hi_, unit_;
  Eigen::VectorXi index_bound_;
  double dt_ = 0.0, delta_ = 0.0, target_length_ = 0.0;
  int subdivisions_ = 1, levels_ = 1;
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

/// The lattice planner (see the file comment) from `start` to `goal`, on the integrator lattice
/// of a chain of integrators or on the acceleration lattice of a fully actuated mechanical
/// system: Delta t = options.primitive_duration (halved up to options.max_refinements times
/// when the lattice is exhausted), options.lattice_subdivisions > 1 for the speed-adaptive
/// lattice, options.lattice_action_levels for U_d, search by options.lattice_search, the plan
/// re-simulated with RK4 at options.step. `bounds` bound every coordinate of the lattice
/// (finite). Throws kinoplan::invalid_argument for another system, bad options, a start that is
/// not valid, an arm without finite torque limits.
template <System S, class Checker>
PlanResult<S> lattice(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                      const collision::StateBounds& bounds, const PlannerOptions& options) {
  if constexpr (!detail::is_integrator_chain<S> && !FullyActuatedMechanical<S>) {
    check::fail("lattice", "the lattice applies to chains of integrators (Integrators) of order 1 to 3 and to fully "
                           "actuated mechanical systems with inverse dynamics (TwoLinkArm) only");
  } else {
    const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, "lattice");
    detail::LatticeRun<S, Checker> run(sys, checker, x0, goal, bounds, options);
    return run.run();
  }
}

}  // namespace kinoplan::planners
