#pragma once
/// \file segment.hpp
/// The two pieces every validity checker shares, whatever its world and robot:
///
/// - `StateConstraints`: the state bounds and phase constraints h_i(x) <= 0 of Section 14.1.3;
/// - `first_collision`: segment checking by bisection with a clearance certificate (the idea of
///   Section 5.3.4), for a robot whose points move by at most s-proportional amounts along the
///   segment.
///
/// Certificate: let the robot's configuration follow q(s), s in [0, 1], such that between s_a < s_b
/// no point of the robot moves farther than M (s_b - s_a) (M = the segment's motion bound), and by
/// at most lambda M (s_b - s_a) from s_a to s_a + lambda (s_b - s_a). If the robot at s_a and s_b
/// has clearances c_a and c_b and M (s_b - s_a) < c_a + c_b, no configuration in between touches
/// an obstacle: a robot point in an obstacle at fraction lambda would have moved at least c_a from
/// s_a and at least c_b from s_b, so lambda M' >= c_a and (1 - lambda) M' >= c_b with
/// M' = M (s_b - s_a), i.e. M' >= c_a + c_b.
///
/// A piece whose motion bound is at most `tolerance` is not split further: both its ends have been
/// checked collision-free, and it is accepted without certificate; every robot point in it stays
/// within tolerance / 2 of its position at one of the two collision-free ends, so no point lies
/// deeper than tolerance / 2 inside an obstacle.

#include <Eigen/Core>
#include <array>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"

namespace kinoplan::collision {

/// Result of `trajectory_valid`: `valid`, and when not, the earliest time found invalid.
struct TrajectoryValidity {
  bool valid = true;
  double first_invalid_time = std::numeric_limits<double>::quiet_NaN();
};

/// Per-coordinate state bounds lower <= x <= upper (Section 14.1.3: e.g. velocity bounds as phase
/// constraints). Entries may be infinite; lower <= upper is required entrywise. Checked as closed
/// sets up to rounding (StateConstraints::bound_slack: 1e-12 max(1, |bound|)).
struct StateBounds {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

/// Bounds and phase constraints h_i(x) <= 0 on states of type State, validated at construction.
///
/// Phase constraints are std::function: they are called once per state check, not in the inner
/// loop of segment bisection, so the indirect call is acceptable.
template <class State>
class StateConstraints {
public:
  using Constraint = std::function<double(const State&)>;

  StateConstraints() = default;
  /// `bounds`: optional, both vectors of dimension `state_dim`, lower <= upper, no NaN.
  /// `phase_constraints`: h_i with h_i(x) <= 0 meaning allowed; none may be empty.
  /// Errors name `where`.
  StateConstraints(int state_dim, std::optional<StateBounds> bounds, std::vector<Constraint> phase_constraints,
                   const char* where)
      : bounds_(std::move(bounds)), constraints_(std::move(phase_constraints)) {
    if (bounds_) {
      check::dimension(bounds_->lower.size(), state_dim, where, "bounds.lower");
      check::dimension(bounds_->upper.size(), state_dim, where, "bounds.upper");
      for (Eigen::Index i = 0; i < bounds_->lower.size(); ++i) {
        const double lo = bounds_->lower(i), hi = bounds_->upper(i);
        if (std::isnan(lo) || std::isnan(hi) || !(lo <= hi))
          check::fail(where, "bounds must satisfy lower <= upper, entry " + std::to_string(i) + " is [" +
                                 check::format_number(lo) + ", " + check::format_number(hi) + "]");
      }
    }
    for (std::size_t i = 0; i < constraints_.size(); ++i)
      if (!constraints_[i]) check::fail(where, "phase_constraints[" + std::to_string(i) + "] is empty");
  }

  const std::optional<StateBounds>& bounds() const { return bounds_; }
  std::size_t constraint_count() const { return constraints_.size(); }

  /// A bound is a closed set up to rounding: x_i <= upper_i + bound_slack(upper_i), likewise below.
  /// A coordinate that reaches its bound exactly in exact arithmetic (the speed s = 1 after
  /// accelerating at 0.5 for 2 s) lands on either side of it by an ulp depending on how the
  /// integration steps were rounded; without the slack a planner's re-simulation of a plan (step
  /// (k h) / k instead of h) would flip such states and refuse valid plans.
  static double bound_slack(double bound) { return 1e-12 * std::max(1.0, std::abs(bound)); }

  /// In bounds (closed, up to bound_slack) and every h_i(x) <= 0 (a NaN h_i counts as violated).
  /// x must have the dimension given at construction (not checked here).
  bool satisfied(const State& x) const {
    if (bounds_)
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        const double lo = bounds_->lower(i), hi = bounds_->upper(i);
        if (!(x(i) >= lo - bound_slack(lo) && x(i) <= hi + bound_slack(hi))) return false;
      }
    for (const Constraint& h : constraints_)
      if (!(h(x) <= 0.0)) return false;
    return true;
  }

private:
  std::optional<StateBounds> bounds_;
  std::vector<Constraint> constraints_;
};

template <class Collides, class Clearance>
std::optional<double> bisect_segment(double motion, double tolerance, double c_a, double c_b, std::optional<double> found,
                                     Collides&& collides, Clearance&& clearance, bool earliest);

/// Throws kinoplan::invalid_argument naming `where` when a segment's motion bound is not finite
/// or exceeds 2^60 tolerances (the bisection's fixed stack would not suffice).
inline void check_segment_motion(double motion, double tolerance, const char* where) {
  if (!(motion / tolerance <= 1.152921504606846976e18))  // 2^60, also false for NaN
    check::fail(where, "segment motion " + check::format_number(motion) + " exceeds 2^60 * tolerance");
}

/// Smallest bisection parameter s in (0, 1] at which a checked configuration collides
/// (earliest = true), or any such s (earliest = false); nullopt when every piece is certified or
/// accepted (see the file comment). `motion` is the segment's motion bound M over [0, 1]; the
/// robot at s = 0 must be collision-free already (callers check it). `collides(s)` and
/// `clearance(s)` evaluate the robot at parameter s (clearance 0 in contact, +inf in an empty
/// world). Throws kinoplan::invalid_argument naming `where` when M / tolerance > 2^60 (the
/// bisection's fixed stack would not suffice) or M is not finite.
///
/// The bisection is iterative (explicit stack, depth-first, earliest part first) and does not
/// allocate: depth at most log2(M / tolerance) + 2.
template <class Collides, class Clearance>
std::optional<double> first_collision(double motion, double tolerance, Collides&& collides, Clearance&& clearance,
                                      bool earliest, const char* where) {
  check_segment_motion(motion, tolerance, where);
  const double c_a = clearance(0.0);
  const double c_b = clearance(1.0);
  std::optional<double> found;
  if (collides(1.0)) found = 1.0;
  if (found && !earliest) return found;
  return bisect_segment(motion, tolerance, c_a, c_b, found, collides, clearance, earliest);
}

/// The bisection of first_collision over [0, 1] once the clearances c_a, c_b at both ends are
/// known (and a collision at `found`, if any, is known too): for callers that walk a chain of
/// segments and compute every state's clearance once (PlanarValidityChecker::valid_prefix). The
/// end at s = 0 must be collision-free; the same answers as first_collision.
template <class Collides, class Clearance>
std::optional<double> bisect_segment(double motion, double tolerance, double c_a, double c_b, std::optional<double> found,
                                     Collides&& collides, Clearance&& clearance, bool earliest) {
  struct Piece {
    double s0, s1, c0, c1;
  };
  // Depth-first, earlier half on top; each split pushes two pieces and pops one, so the stack
  // holds at most one piece per level plus one.
  std::array<Piece, 64> stack{};
  std::size_t top = 0;
  stack[top++] = {0.0, 1.0, c_a, c_b};
  while (top > 0) {
    const Piece piece = stack[--top];
    if (found && piece.s0 >= *found) continue;  // only the part before a known collision matters
    const double m = (piece.s1 - piece.s0) * motion;
    if (m < piece.c0 + piece.c1) continue;  // certified
    if (m <= tolerance) continue;           // accepted: both ends collision-free, motion <= tolerance
    const double mid = 0.5 * (piece.s0 + piece.s1);
    if (collides(mid)) {
      if (!earliest) return mid;
      found = mid;
      // Everything after mid is irrelevant now; the stack's pieces all lie after this one.
      top = 0;
      stack[top++] = {piece.s0, mid, piece.c0, 0.0};
      continue;
    }
    const double c_mid = clearance(mid);
    stack[top++] = {mid, piece.s1, c_mid, piece.c1};
    stack[top++] = {piece.s0, mid, piece.c0, c_mid};
  }
  return found;
}

/// The trajectory check every checker shares: every sample valid (`is_valid(State)`) and every
/// segment between consecutive samples free (`segment_collision(a, b)` returns the smallest
/// colliding bisection parameter, as first_collision with earliest = true). The first invalid
/// time is the earliest (in the order of the samples; times may decrease, as after reverse-time
/// simulation) sample time, or interpolated time of a colliding checked configuration, found:
/// an invalid sample at t_k; or t_k + s (t_{k+1} - t_k) for the smallest colliding parameter s.
/// Samples are checked for dimension `state_dim` and finiteness first (errors name `where`).
template <class State, int N, int M, class IsValid, class SegmentCollision>
TrajectoryValidity check_trajectory(const StateTrajectory<N, M>& trajectory, int state_dim, IsValid&& is_valid,
                                    SegmentCollision&& segment_collision, const char* where) {
  if (trajectory.empty()) check::fail(where, "trajectory is empty");
  const auto& times = trajectory.times();
  const auto& states = trajectory.states();
  for (std::size_t k = 0; k < states.size(); ++k) {
    // Dimension first: converting a dynamic-size sample of the wrong size to State is undefined.
    check::finite(times[k], where, "trajectory time " + std::to_string(k));
    check::dimension(states[k].size(), state_dim, where, "trajectory state " + std::to_string(k));
    check::finite(states[k], where, "trajectory state " + std::to_string(k));
  }
  if (!is_valid(State(states[0]))) return {false, times[0]};
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    const State a(states[k]), b(states[k + 1]);
    if (const std::optional<double> s = segment_collision(a, b))
      return {false, times[k] + *s * (times[k + 1] - times[k])};
    if (!is_valid(b)) return {false, times[k + 1]};
  }
  return {true, std::numeric_limits<double>::quiet_NaN()};
}

}  // namespace kinoplan::collision
