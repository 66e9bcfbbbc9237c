#pragma once
/// \file trajectory.hpp
/// Action trajectories (piecewise-constant, Formulation 14.1 and the discrete-time model of
/// Section 14.2.2) and the state trajectories that the system simulator makes of them (14.1).

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"

namespace kinoplan {

/// A piecewise-constant action trajectory u~ : [0, t_F) -> U followed by the termination action
/// u_T (f(x, u_T) = 0, Formulation 14.1 item 6): segment k applies `action` for `duration`.
template <int M>
class ActionTrajectory {
public:
  using Action = Eigen::Matrix<double, M, 1>;
  struct Segment {
    Action action;
    double duration;
  };

  ActionTrajectory() = default;

  /// Appends a segment; the duration must be positive and the action finite.
  void append(const Action& action, double duration) {
    check::positive(duration, "ActionTrajectory::append", "duration");
    check::finite(action, "ActionTrajectory::append", "action");
    if (!segments_.empty())
      check::dimension(action.size(), segments_.front().action.size(), "ActionTrajectory::append",
                       "action");
    segments_.push_back({action, duration});
    total_duration_ += duration;
  }

  /// Appends all segments of another trajectory (concatenation u~1 then u~2, Section 14.3.4).
  void append(const ActionTrajectory& other) {
    for (const Segment& s : other.segments()) append(s.action, s.duration);
  }

  const std::vector<Segment>& segments() const { return segments_; }
  std::size_t size() const { return segments_.size(); }
  bool empty() const { return segments_.empty(); }

  /// t_F: the time at which the termination action takes over.
  double duration() const { return total_duration_; }

  /// True for t >= t_F: the termination action u_T is applied.
  bool terminated_at(double t) const { return t >= total_duration_; }

  /// The action applied at time t in [0, t_F); segments are half-open [t_k, t_k + d_k).
  const Action& action_at(double t) const {
    if (segments_.empty()) check::fail("ActionTrajectory::action_at", "trajectory is empty");
    if (!(t >= 0.0) || t >= total_duration_)
      check::fail("ActionTrajectory::action_at",
                  "t must lie in [0, " + check::format_number(total_duration_) + "), got " +
                      check::format_number(t));
    double start = 0.0;
    for (const Segment& s : segments_) {
      if (t < start + s.duration) return s.action;
      start += s.duration;
    }
    return segments_.back().action;  // rounding at the very end
  }

  /// The same segments in the opposite order: the action trajectory that reverse-time simulation
  /// (14.20) must apply to retrace a forward one.
  ActionTrajectory reversed() const {
    ActionTrajectory out;
    for (auto it = segments_.rbegin(); it != segments_.rend(); ++it) out.append(it->action, it->duration);
    return out;
  }

private:
  std::vector<Segment> segments_;
  double total_duration_ = 0.0;
};

/// Samples of a state trajectory x~ with the action in force at each sample.
///
/// Times are monotone: increasing for forward simulation, decreasing (0, -dt, ...) for
/// reverse-time simulation (14.20). `at(t)` interpolates along the geodesic of the topology.
template <int N, int M>
class StateTrajectory {
public:
  using State = Eigen::Matrix<double, N, 1>;
  using Action = Eigen::Matrix<double, M, 1>;

  StateTrajectory() = default;
  explicit StateTrajectory(Topology topology) : topology_(std::move(topology)) {}

  void reserve(std::size_t n) {
    times_.reserve(n);
    states_.reserve(n);
    actions_.reserve(n);
  }
  void push_back(double t, const State& x, const Action& u) {
    times_.push_back(t);
    states_.push_back(x);
    actions_.push_back(u);
  }

  std::size_t size() const { return times_.size(); }
  bool empty() const { return times_.empty(); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<State>& states() const { return states_; }
  /// The action applied from each sample onward (the last sample repeats the last action).
  const std::vector<Action>& actions() const { return actions_; }
  const State& final_state() const { return states_.back(); }
  const Topology& topology() const { return topology_; }

  /// State at time t, interpolated between the neighbouring samples along the geodesic.
  State at(double t) const {
    if (times_.empty()) check::fail("StateTrajectory::at", "trajectory is empty");
    const bool forward = times_.size() < 2 || times_.back() >= times_.front();
    const double first = times_.front(), last = times_.back();
    const double lo = forward ? first : last, hi = forward ? last : first;
    if (!(t >= lo && t <= hi))
      check::fail("StateTrajectory::at", "t must lie in [" + check::format_number(lo) + ", " +
                                             check::format_number(hi) + "], got " +
                                             check::format_number(t));
    if (times_.size() == 1) return states_.front();
    // Index of the first sample at or past t in the direction of travel.
    auto it = forward ? std::lower_bound(times_.begin(), times_.end(), t)
                      : std::lower_bound(times_.begin(), times_.end(), t, std::greater<double>());
    std::size_t k = static_cast<std::size_t>(it - times_.begin());
    if (k == 0) return states_.front();
    const double t0 = times_[k - 1], t1 = times_[k];
    const double s = t1 == t0 ? 1.0 : (t - t0) / (t1 - t0);
    State out = states_[k];
    topology_.interpolate(states_[k - 1], states_[k], s, out);
    return out;
  }

private:
  Topology topology_;
  std::vector<double> times_;
  std::vector<State> states_;
  std::vector<Action> actions_;
};

}  // namespace kinoplan
