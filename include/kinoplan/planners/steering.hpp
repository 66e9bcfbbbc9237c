#pragma once
/// \file steering.hpp
/// Steering functions: exact solvers of the two-point boundary value problem (BVP) that the
/// sampling-based roadmaps and RRTs of Section 14.4.4 need ("it is generally difficult to
/// construct sampling-based roadmaps unless the BVP can be efficiently solved. The steering
/// methods of Section 15.5 can serve this purpose").
///
/// A steering function of a system S maps two states (x0, x1) to a `Maneuver`, an action
/// trajectory of at most a few segments whose actions lie in U and whose integration from x0
/// ends at x1 (exactly for the flow; to the integrator's error for RK4), and to its cost, the
/// duration. The ones here come from the optimal curves of Section 15.3 (curves/):
///
/// - SimpleCar (13.15) with Dubins speeds u_s in {0, v}: the shortest Dubins path (Section
///   15.3.1) of radius rho = L / tan(phi_max); its segments L, S, R are held with
///   u = (v, +phi_max), (v, 0), (v, -phi_max) for (length / v). Directed: cost(a, b) != cost(b, a).
/// - SimpleCar with Reeds-Shepp speeds {-v, 0, v} or continuous speeds [-v, v]: the shortest
///   Reeds-Shepp path (Section 15.3.2), gears as the sign of u_s. Reeds and Shepp's paths are
///   the shortest for |u_s| <= v as well, so both action sets have the same optimum.
/// - DifferentialDrive (13.16) in wheel form, |u_l|, |u_r| <= w: the time-optimal Balkcom-Mason
///   path (Section 15.3.3) of the drive's geometry (r, L); F, B, l, r are held with wheel speeds
///   (w, w), (-w, -w), (-w, w), (w, -w) for the time at unit speed divided by w.
/// - IntegratorChain of order 2 (the double integrator, Example 13.4), |u_i| <= a per axis: the
///   time-optimal maneuver with every axis finishing at the same time (DoubleIntegratorSteering).
///
/// The tricycle (front-wheel drive), the translate-rotate form (13.17) of the drive (its box of
/// actions is larger than the image of the wheel-speed square, so Balkcom-Mason paths are not
/// its optima), chains of integrators of other orders and every other system have none here:
/// `has_steering_v<S>` is false for other types (compile time), and make_steering throws
/// kinoplan::invalid_argument for the runtime cases, so that the steering planners can be
/// instantiated for every system.
///
/// The symmetric families (Reeds-Shepp, Balkcom-Mason) also reverse a maneuver: the path from
/// x1 back to x0 driven in reverse (segments in reverse order, velocities negated) sweeps the
/// same states, so a roadmap checks an undirected edge once.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/curves/balkcom_mason.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/curves/path.hpp"
#include "kinoplan/curves/reeds_shepp.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/systems/integrator_chain.hpp"
#include "kinoplan/systems/wheeled.hpp"

namespace kinoplan::planners {

/// An action trajectory of at most Capacity segments held in place (no allocation): segment k
/// holds actions[k] for durations[k] > 0.
template <class Action, int Capacity>
struct Maneuver {
  static constexpr int capacity = Capacity;
  std::array<Action, Capacity> actions{};
  std::array<double, Capacity> durations{};
  int size = 0;

  /// Appends a segment; a segment of no duration is skipped (ActionTrajectory refuses those).
  void push(const Action& u, double duration) {
    if (!(duration > 0.0)) return;
    if (size >= Capacity) check::fail("Maneuver", "more than " + std::to_string(Capacity) + " segments");
    actions[static_cast<std::size_t>(size)] = u;
    durations[static_cast<std::size_t>(size++)] = duration;
  }
  double duration() const {
    double total = 0.0;
    for (int k = 0; k < size; ++k) total += durations[static_cast<std::size_t>(k)];
    return total;
  }
  /// The first `t` seconds (t >= duration(): the whole maneuver).
  Maneuver prefix(double t) const {
    Maneuver out;
    for (int k = 0; k < size && t > 0.0; ++k) {
      const double d = durations[static_cast<std::size_t>(k)];
      out.push(actions[static_cast<std::size_t>(k)], d <= t ? d : t);
      t -= d;
    }
    return out;
  }
  /// Appends the segments to an action trajectory (none merged, so that kinoplan::simulate
  /// divides each into the same substeps as the planners did).
  template <class Trajectory>
  void append_to(Trajectory& out) const {
    for (std::size_t k = 0; k < static_cast<std::size_t>(size); ++k) out.append(actions[k], durations[k]);
  }
};

namespace detail {

/// Integrates maneuver m from x0 as kinoplan::simulate does (segment by segment, ceil(d / h)
/// equal substeps each, RK4) and calls visit(previous, next, t_next) per substep; visit returns
/// false to stop (the integration of the current segment then finishes unobserved). Returns the
/// final state (of the whole maneuver), and adds the substeps to `propagations`.
template <System S, class Path, class Visit>
typename S::State integrate_maneuver(const S& sys, const typename S::State& x0, const Path& m, double h,
                                     std::uint64_t& propagations, Visit&& visit) {
  using State = typename S::State;
  RK4 integrator;
  State x = x0;
  State previous = x0;
  double elapsed = 0.0;
  bool going = true;
  for (int k = 0; k < m.size; ++k) {
    const double d = m.durations[static_cast<std::size_t>(k)];
    const int n = substeps_for(d, h);
    const double sub = d / n;
    const double begin = elapsed;
    x = integrator.integrate(sys, x, m.actions[static_cast<std::size_t>(k)], d, n, [&](int j, const State& xj) {
      if (going) going = visit(static_cast<const State&>(previous), xj, begin + j * sub);
      previous = xj;
    });
    propagations += static_cast<std::uint64_t>(n);
    elapsed = begin + d;
  }
  return x;
}

}  // namespace detail

/// The steering function of the simple car (13.15) with Dubins, Reeds-Shepp or continuous speeds.
class CarSteering {
public:
  using State = Eigen::Vector3d;
  using Action = Eigen::Vector2d;
  using Path = Maneuver<Action, curves::CurvePath::max_segments>;

  CarSteering(const systems::SimpleCar& car, std::string_view where) {
    const systems::SimpleCarParameters& p = car.parameters();
    switch (p.speeds) {
      case systems::CarSpeeds::dubins: family_ = curves::Family::dubins; break;
      case systems::CarSpeeds::reeds_shepp:
      case systems::CarSpeeds::continuous: family_ = curves::Family::reeds_shepp; break;
      case systems::CarSpeeds::tricycle:
        check::fail(where, "SimpleCar with tricycle speeds has no exact steering function (the Dubins and "
                           "Reeds-Shepp curves of Section 15.3 are for the rear-wheel car (13.15))");
    }
    speed_ = p.max_speed;
    steer_ = p.max_steer;
    radius_ = car.minimum_turning_radius();  // rho = L / tan(phi_max)
  }

  /// The optimal duration from a to b: the Dubins or Reeds-Shepp length over the speed v.
  double cost(const State& a, const State& b) const {
    return (family_ == curves::Family::dubins ? curves::dubins_distance(a, b, radius_)
                                              : curves::reeds_shepp_distance(a, b, radius_)) /
           speed_;
  }
  /// The optimal curve from a to b.
  curves::CurvePath curve(const State& a, const State& b) const {
    return family_ == curves::Family::dubins ? curves::dubins(a, b, radius_) : curves::reeds_shepp(a, b, radius_);
  }
  /// The maneuver of the optimal curve from a to b: u = (gear v, +-phi_max or 0) for length / v.
  Path steer(const State& a, const State& b) const { return maneuver(curve(a, b)); }
  Path maneuver(const curves::CurvePath& path) const {
    Path out;
    for (int i = 0; i < path.size(); ++i) {
      const curves::Segment& seg = path.segment(i);
      const double steer = seg.letter == 'L' ? steer_ : seg.letter == 'R' ? -steer_ : 0.0;
      out.push(Action(seg.gear * speed_, steer), path.segment_length(i) / speed_);
    }
    return out;
  }
  /// Constants (a, b) with cost(x0, x1) >= a |p1 - p0| and >= b |wrap(theta1 - theta0)|: the car
  /// covers at most v per second and turns at most v / rho (a = 1 / v, b = rho / v).
  std::array<double, 2> lower_bound_rates() const { return {1.0 / speed_, radius_ / speed_}; }
  bool symmetric() const { return family_ != curves::Family::dubins; }
  /// The maneuver retracing `m` backwards (symmetric families only): it ends where `m` starts.
  Path reversed(const Path& m) const {
    Path out;
    for (int k = m.size - 1; k >= 0; --k) {
      const Action& u = m.actions[static_cast<std::size_t>(k)];
      out.push(Action(-u(0), u(1)), m.durations[static_cast<std::size_t>(k)]);
    }
    return out;
  }
  curves::Family family() const { return family_; }
  double radius() const { return radius_; }
  const char* name() const { return family_ == curves::Family::dubins ? "Dubins" : "Reeds-Shepp"; }

private:
  curves::Family family_ = curves::Family::dubins;
  double speed_ = 1.0, steer_ = 0.6, radius_ = 1.0;
};

/// The steering function of the differential drive (13.16) in wheel form: Balkcom-Mason paths.
class DriveSteering {
public:
  using State = Eigen::Vector3d;
  using Action = Eigen::Vector2d;
  using Path = Maneuver<Action, curves::CurvePath::max_segments>;

  DriveSteering(const systems::DifferentialDrive& drive, std::string_view where) {
    const systems::DifferentialDriveParameters& p = drive.parameters();
    if (p.form != systems::DriveForm::wheels)
      check::fail(where, "DifferentialDrive in translate_rotate form has no exact steering function (the "
                         "Balkcom-Mason paths of Section 15.3.3 are time-optimal for the wheel form (13.16) only)");
    geometry_ = {p.wheel_radius, p.axle_length};
    speed_ = p.max_wheel_speed;
  }

  /// The minimum time from a to b (Balkcom-Mason), at wheel speeds w.
  double cost(const State& a, const State& b) const { return curves::balkcom_mason_time(a, b, geometry_) / speed_; }
  curves::CurvePath curve(const State& a, const State& b) const { return curves::balkcom_mason(a, b, geometry_); }
  Path steer(const State& a, const State& b) const { return maneuver(curve(a, b)); }
  Path maneuver(const curves::CurvePath& path) const {
    Path out;
    const double w = speed_;
    for (int i = 0; i < path.size(); ++i) {
      const curves::Segment& seg = path.segment(i);
      Action u;
      switch (seg.letter) {
        case 'F': u = {w, w}; break;
        case 'B': u = {-w, -w}; break;
        case 'l': u = {-w, w}; break;  // theta' = (r/L)(u_r - u_l) > 0
        case 'r': u = {w, -w}; break;
        default: check::fail("DriveSteering", std::string("unexpected segment letter '") + seg.letter + "'");
      }
      out.push(u, path.segment_duration(i) / w);
    }
    return out;
  }
  /// Constants (a, b) with cost(x0, x1) >= a |p1 - p0| and >= b |wrap(theta1 - theta0)|: by
  /// (13.16) the speed is at most r w and the turning rate at most 2 r w / L.
  std::array<double, 2> lower_bound_rates() const {
    const double v = geometry_.wheel_radius * speed_;
    return {1.0 / v, geometry_.axle_length / (2.0 * v)};
  }
  bool symmetric() const { return true; }
  Path reversed(const Path& m) const {
    Path out;
    for (int k = m.size - 1; k >= 0; --k)
      out.push(Action(-m.actions[static_cast<std::size_t>(k)]), m.durations[static_cast<std::size_t>(k)]);
    return out;
  }
  const char* name() const { return "Balkcom-Mason"; }

private:
  curves::DriveGeometry geometry_{};
  double speed_ = 1.0;
};

/// The steering function of the double integrator (IntegratorChain of order 2, Example 13.4),
/// x = (q, q'), |u_i| <= a per axis: the time-optimal maneuver, all axes finishing together.
///
/// One axis, from (p0, v0) to (p1, v1) in time T: with dv = v1 - v0, m = |dv| / a (the least
/// time to change the speed), s = sign(dv) and D = p1 - p0 - v0 T, a control holding values in
/// {-a, 0, a} reaches the target iff T >= m and, with delta = s D / a,
///     L(T) = m^2/2 - (T - m)^2/4  <=  delta  <=  U(T) = T m - m^2/2 + (T - m)^2/4,
/// the extremes being the one-switch bang-bang controls. Between them (three segments each):
/// - coast tau, bang s a for m, coast: delta = m (T - tau - m/2) from T m - m^2/2 down to m^2/2;
/// - bang s a for t1, coast c, bang -s a for t3 = t1 - m: delta above T m - m^2/2;
/// - bang -s a for t1, coast, bang s a for t1 + m: delta below m^2/2.
/// U - delta and delta - L are convex quadratics in T (delta is linear in T), so the feasible
/// times of an axis are [m, inf) minus at most two open intervals between their roots; the
/// minimum time of the whole system is the least T >= max_i m_i in every axis's feasible set,
/// found by jumping over the intervals. The axes' segments are merged at the union of their
/// switching times (at most 2 d + 1 segments). With piecewise-constant u the flow is a
/// polynomial of degree 2, which RK4 integrates exactly: the maneuver ends at x1 to rounding.
template <class Chain>
class DoubleIntegratorSteering {
public:
  using State = typename Chain::State;
  using Action = typename Chain::Action;
  static constexpr int max_dim = 8;
  using Path = Maneuver<Action, 2 * max_dim + 1>;

  DoubleIntegratorSteering(const Chain& chain, std::string_view where) : dim_(chain.dim()) {
    if (chain.order() != 2)
      check::fail(where, "Integrators of order " + std::to_string(chain.order()) +
                             " has no exact steering function (implemented for the double integrator, order 2)");
    if (chain.dim() > max_dim)
      check::fail(where, "Integrators of dim " + std::to_string(chain.dim()) +
                             " has no steering function here (dim <= " + std::to_string(max_dim) + ")");
    a_ = chain.action_set().upper()(0);
    for (int i = 0; i < dim_; ++i)
      if (chain.action_set().upper()(i) != a_ || chain.action_set().lower()(i) != -a_)
        check::fail(where, "Integrators needs the same bound on every axis for its steering function");
    if (!std::isfinite(a_))
      check::fail(where, "Integrators with unbounded u has no time-optimal steering function (u_max is infinite)");
  }

  /// The minimum time from a to b.
  double cost(const State& a, const State& b) const { return common_time(a, b); }

  Path steer(const State& a, const State& b) const {
    const double T = common_time(a, b);
    Path out;
    if (!(T > 0.0)) return out;
    // Per axis: three (duration, value) pieces.
    std::array<std::array<double, 3>, max_dim> length{}, value{};
    for (int i = 0; i < dim_; ++i) axis_profile(a(i), a(dim_ + i), b(i), b(dim_ + i), T, length[i], value[i]);
    // Merge at the union of the switching times.
    std::array<double, 2 * max_dim + 2> cuts{};
    int count = 0;
    for (int i = 0; i < dim_; ++i) {
      cuts[static_cast<std::size_t>(count++)] = length[i][0];
      cuts[static_cast<std::size_t>(count++)] = length[i][0] + length[i][1];
    }
    std::sort(cuts.begin(), cuts.begin() + count);
    double begin = 0.0;
    for (int k = 0; k <= count; ++k) {
      const double end = k < count ? std::min(cuts[static_cast<std::size_t>(k)], T) : T;
      if (!(end > begin)) continue;
      const double middle = 0.5 * (begin + end);
      Action u = zero_vector<Action>(dim_);
      for (int i = 0; i < dim_; ++i) {
        const double t1 = length[i][0], t2 = length[i][0] + length[i][1];
        u(i) = middle < t1 ? value[i][0] : middle < t2 ? value[i][1] : value[i][2];
      }
      out.push(u, end - begin);
      begin = end;
    }
    return out;
  }

  bool symmetric() const { return false; }
  Path reversed(const Path& m) const { return m; }  // not used: not symmetric
  const char* name() const { return "double integrator"; }

private:
  struct Gap {
    double lo, hi;
  };

  // The open intervals of infeasible times of one axis (beyond T >= m).
  void axis_gaps(double p0, double v0, double p1, double v1, double& m, Gap (&gaps)[2], int& count) const {
    const double dv = v1 - v0, s = dv >= 0.0 ? 1.0 : -1.0, dp = p1 - p0;
    m = std::fabs(dv) / a_;
    const double b = 0.5 * m + s * v0 / a_;
    count = 0;
    // U - delta = T^2/4 + b T - m^2/4 - s dp / a < 0 between its roots.
    const double du = b * b + 0.25 * m * m + s * dp / a_;
    if (du > 0.0) gaps[count++] = {2.0 * (-b - std::sqrt(du)), 2.0 * (-b + std::sqrt(du))};
    // delta - L = T^2/4 - b T - m^2/4 + s dp / a < 0 between its roots.
    const double dl = b * b + 0.25 * m * m - s * dp / a_;
    if (dl > 0.0) gaps[count++] = {2.0 * (b - std::sqrt(dl)), 2.0 * (b + std::sqrt(dl))};
  }

  double common_time(const State& a, const State& b) const {
    std::array<Gap[2], max_dim> gaps;
    std::array<int, max_dim> counts{};
    double T = 0.0;
    for (int i = 0; i < dim_; ++i) {
      double m = 0.0;
      const auto k = static_cast<std::size_t>(i);
      axis_gaps(a(i), a(dim_ + i), b(i), b(dim_ + i), m, gaps[k], counts[k]);
      T = std::max(T, m);
    }
    // Jump over every gap that contains T (each jump passes a gap's upper end: at most 2 d).
    for (bool moved = true; moved;) {
      moved = false;
      for (int i = 0; i < dim_; ++i)
        for (int g = 0; g < counts[static_cast<std::size_t>(i)]; ++g) {
          const Gap& gap = gaps[static_cast<std::size_t>(i)][g];
          if (gap.lo < T && T < gap.hi) {
            T = gap.hi;
            moved = true;
          }
        }
    }
    return T;
  }

  // The three pieces of one axis for the (feasible) time T.
  void axis_profile(double p0, double v0, double p1, double v1, double T, std::array<double, 3>& length,
                    std::array<double, 3>& value) const {
    const double dv = v1 - v0, s = dv >= 0.0 ? 1.0 : -1.0;
    const double m = std::min(std::fabs(dv) / a_, T);
    const double delta = s * (p1 - p0 - v0 * T) / a_;
    const double early = T * m - 0.5 * m * m, late = 0.5 * m * m;
    const double free = T - m;
    if (delta > early) {  // bang s a, coast, bang -s a
      const double e = delta - early;
      const double t3 = 0.5 * (free - std::sqrt(std::max(0.0, free * free - 4.0 * e)));
      length = {t3 + m, std::max(0.0, free - 2.0 * t3), t3};
      value = {s * a_, 0.0, -s * a_};
    } else if (delta < late) {  // bang -s a, coast, bang s a
      const double f = late - delta;
      const double t1 = 0.5 * (free - std::sqrt(std::max(0.0, free * free - 4.0 * f)));
      length = {t1, std::max(0.0, free - 2.0 * t1), t1 + m};
      value = {-s * a_, 0.0, s * a_};
    } else {  // coast tau, bang s a for m, coast
      const double tau = m > 0.0 ? std::clamp(T - 0.5 * m - delta / m, 0.0, free) : 0.0;
      length = {tau, m, free - tau};
      value = {0.0, s * a_, 0.0};
    }
  }

  int dim_;
  double a_ = 1.0;
};

/// Which steering function a system type has (`available` false: none).
template <class S>
struct SteeringFor {
  static constexpr bool available = false;
};
template <>
struct SteeringFor<systems::SimpleCar> {
  static constexpr bool available = true;
  using type = CarSteering;
};
template <>
struct SteeringFor<systems::DifferentialDrive> {
  static constexpr bool available = true;
  using type = DriveSteering;
};

template <int Order, int Dim>
struct SteeringFor<systems::IntegratorChain<Order, Dim>> {
  static constexpr bool available = true;
  using type = DoubleIntegratorSteering<systems::IntegratorChain<Order, Dim>>;
};

/// True when S has a steering function here (for some of its parameters: make_steering may still
/// refuse, e.g. the tricycle).
template <class S>
inline constexpr bool has_steering_v = SteeringFor<S>::available;

/// The steering function of `sys`; throws kinoplan::invalid_argument naming `where` when its
/// parameters have none.
template <class S>
  requires has_steering_v<S>
typename SteeringFor<S>::type make_steering(const S& sys, std::string_view where) {
  return typename SteeringFor<S>::type(sys, where);
}

/// A name of S for messages.
template <class S>
std::string steering_system_name() {
  if constexpr (std::is_same_v<S, systems::SimpleCar>) return "SimpleCar";
  else if constexpr (std::is_same_v<S, systems::DifferentialDrive>) return "DifferentialDrive";
  else if constexpr (std::is_same_v<S, systems::Unicycle>) return "Unicycle";
  else if constexpr (std::is_same_v<S, systems::TrailerCar>) return "TrailerCar";
  else if constexpr (std::is_same_v<S, systems::IntegratorChain<>>) return "Integrators";
  else return "this system";
}

/// Throws "<where>: <system> has no exact steering function (...)".
template <class S>
[[noreturn]] void no_steering(std::string_view where) {
  check::fail(where, steering_system_name<S>() +
                         " has no exact steering function (exact BVP solvers exist for SimpleCar with Dubins, "
                         "Reeds-Shepp or continuous speeds, DifferentialDrive in wheel form and the double "
                         "integrator, Integrators of order 2)");
}

}  // namespace kinoplan::planners
