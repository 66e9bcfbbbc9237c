#pragma once
/// \file phase_space.hpp
/// Phase-space models of Section 13.2: linear systems x' = A x + B u (13.37), the nonholonomic
/// integrator (13.43), the combinator of Section 13.2.4 that places integrators in front of
/// chosen action variables of any system, and the models the book builds with it: the better
/// unicycle (13.45), the second-order unicycle (13.46), the continuous-steering car (13.47), the
/// car with C^1 steering (13.48) and the smooth differential drive (13.49).
///
/// The named models carry their own f (they do not need wheeled.hpp); the tests check each
/// against AddIntegrators applied to its base system.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trig.hpp"
#include "kinoplan/systems/jacobian.hpp"

namespace kinoplan::systems {

namespace detail {
/// a + b for Eigen compile-time sizes (Dynamic absorbs).
constexpr int add_sizes(int a, int b) { return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b; }

/// Validates a symmetric bound: positive, possibly infinite, not NaN.
inline void positive_or_infinite(double value, std::string_view where, std::string_view name) {
  if (std::isnan(value) || !(value > 0.0))
    check::fail(where, std::string(name) + " must be positive, got " + check::format_number(value));
}
}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Linear systems (13.37)
// ---------------------------------------------------------------------------------------------

/// A linear system x' = A x + B u (13.37) with X = R^n, U a box in R^m.
///
/// N and M are the compile-time dimensions (Eigen::Dynamic: given by the matrices at run time).
/// MaxN bounds the storage of a run-time-sized state: with a finite bound the states live on the
/// stack and f never allocates; the default (unbounded) uses heap vectors. (Actions keep the
/// plain Eigen::Matrix<double, M, 1> type, which is what ActionTrajectory<M> stores; f only reads
/// them.)
/// Satisfies `LinearSystem`, so the "exact" integrator (sim/exact_linear.hpp) applies, and
/// `AnalyticJacobians` (df/dx = A, df/du = B).
template <int N = Eigen::Dynamic, int M = Eigen::Dynamic, int MaxN = N>
class LinearModel {
public:
  using State = Eigen::Matrix<double, N, 1, Eigen::ColMajor, MaxN, 1>;
  using Action = Eigen::Matrix<double, M, 1>;
  using Configuration = State;
  using MatrixA = Eigen::Matrix<double, N, N, Eigen::ColMajor, MaxN, MaxN>;
  using MatrixB = Eigen::Matrix<double, N, M, Eigen::ColMajor, MaxN, M>;

  /// x' = A x + B u with |u_i| <= u_max (u_max may be infinite: U = R^m as in the book).
  LinearModel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
              double u_max = std::numeric_limits<double>::infinity())
      : LinearModel(a, b, -Eigen::VectorXd::Constant(b.cols(), validated_bound(u_max)),
                    Eigen::VectorXd::Constant(b.cols(), u_max)) {}

  /// x' = A x + B u with the box U = [u_lower, u_upper].
  LinearModel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::VectorXd& u_lower,
              const Eigen::VectorXd& u_upper) {
    constexpr const char* where = "LinearSystem";
    const Eigen::Index n = a.rows(), m = b.cols();
    if (n < 1) check::fail(where, "A must have at least one row, got 0");
    if (a.cols() != n)
      check::fail(where, "A must be square (n x n), got " + std::to_string(n) + " x " + std::to_string(a.cols()));
    if (b.rows() != n)
      check::fail(where, "B must have n = " + std::to_string(n) + " rows like A, got " + std::to_string(b.rows()) +
                             " x " + std::to_string(m));
    if (m < 1) check::fail(where, "B must have at least one column (m >= 1), got " + std::to_string(n) + " x 0");
    if (N != Eigen::Dynamic && n != N)
      check::fail(where, "A is " + std::to_string(n) + " x " + std::to_string(n) + ", expected the compile-time n = " +
                             std::to_string(N));
    if (M != Eigen::Dynamic && m != M)
      check::fail(where, "B has " + std::to_string(m) + " columns, expected the compile-time m = " + std::to_string(M));
    if (MaxN != Eigen::Dynamic && n > MaxN)
      check::fail(where, "A is " + std::to_string(n) + " x " + std::to_string(n) + ", larger than the storage bound " +
                             std::to_string(MaxN));
    check::finite(a, where, "A");
    check::finite(b, where, "B");
    check::dimension(u_lower.size(), m, where, "u_lower");
    check::dimension(u_upper.size(), m, where, "u_upper");
    a_ = a;
    b_ = b;
    topology_ = Topology(static_cast<int>(n));
    using Bound = typename ActionSet<M>::Action;
    actions_ = ActionSet<M>(Bound(u_lower), Bound(u_upper));
  }

  int state_dim() const { return static_cast<int>(a_.rows()); }
  int action_dim() const { return static_cast<int>(b_.cols()); }
  const Topology& topology() const { return topology_; }
  const ActionSet<M>& action_set() const { return actions_; }
  const MatrixA& A() const { return a_; }
  const MatrixB& B() const { return b_; }

  /// (13.37).
  State f(const State& x, const Action& u) const {
    State xdot = zero_vector<State>(a_.rows());
    xdot.noalias() += a_ * x;
    xdot.noalias() += b_ * u;
    return xdot;
  }

  MatrixA jacobian_x(const State&, const Action&) const { return a_; }
  MatrixB jacobian_u(const State&, const Action&) const { return b_; }

  Configuration configuration(const State& x) const { return x; }

  /// x1, ..., xn and u1, ..., um as in Example 13.5. (Appended rather than "x" + to_string(i):
  /// GCC 12 reports a false -Wrestrict for the latter when inlined at -O3, GCC PR 105329.)
  std::vector<std::string> state_names() const {
    std::vector<std::string> names;
    for (int i = 1; i <= state_dim(); ++i) names.push_back(std::string("x").append(std::to_string(i)));
    return names;
  }
  std::vector<std::string> action_names() const {
    std::vector<std::string> names;
    for (int i = 1; i <= action_dim(); ++i) names.push_back(std::string("u").append(std::to_string(i)));
    return names;
  }

private:
  static double validated_bound(double u_max) {
    detail::positive_or_infinite(u_max, "LinearSystem", "u_max");
    return u_max;
  }

  MatrixA a_;
  MatrixB b_;
  Topology topology_;
  ActionSet<M> actions_;
};

// ---------------------------------------------------------------------------------------------
// The nonholonomic integrator (13.43)
// ---------------------------------------------------------------------------------------------

struct NonholonomicIntegratorParameters {
  double max_rate = 1.0;  ///< |u_1|, |u_2| <= max_rate (the book's U = R^2; may be infinite)
};

/// Brockett's nonholonomic integrator (Example 13.6), a driftless control-affine system (13.42):
///
///     x1' = u1,   x2' = u2,   x3' = x1 u2 - x2 u1.                                   (13.43)
class NonholonomicIntegrator {
public:
  using State = Eigen::Vector3d;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;
  using StateJacobian = Eigen::Matrix3d;
  using ActionJacobian = Eigen::Matrix<double, 3, 2>;

  explicit NonholonomicIntegrator(const NonholonomicIntegratorParameters& p = {}) : p_(p) {
    detail::positive_or_infinite(p.max_rate, "NonholonomicIntegrator", "max_rate");
    topology_ = Topology(3);
    actions_ = ActionSet<2>(Action(-p.max_rate, -p.max_rate), Action(p.max_rate, p.max_rate));
  }

  const NonholonomicIntegratorParameters& parameters() const { return p_; }
  int state_dim() const { return 3; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.43).
  State f(const State& x, const Action& u) const { return {u(0), u(1), x(0) * u(1) - x(1) * u(0)}; }

  StateJacobian jacobian_x(const State&, const Action& u) const {
    StateJacobian j = StateJacobian::Zero();
    j(2, 0) = u(1);
    j(2, 1) = -u(0);
    return j;
  }
  ActionJacobian jacobian_u(const State& x, const Action&) const {
    ActionJacobian j;
    j << 1.0, 0.0, 0.0, 1.0, -x(1), x(0);
    return j;
  }

  Configuration configuration(const State& x) const { return x; }
  std::vector<std::string> state_names() const { return {"x1", "x2", "x3"}; }
  std::vector<std::string> action_names() const { return {"u1", "u2"}; }

private:
  NonholonomicIntegratorParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

// ---------------------------------------------------------------------------------------------
// Placing integrators in front of action variables (Section 13.2.4)
// ---------------------------------------------------------------------------------------------

/// One integrator placed in front of an action variable u_i of an inner system.
struct IntegratedAction {
  int action = 0;           ///< index i of the inner action u_i that becomes a state
  double max_rate = 1.0;    ///< bound |u'_i| <= max_rate on the new action (may be infinite)
  std::string state_name{};   ///< name of the new state (empty: default_integrator_names)
  std::string action_name{};  ///< name of the new action (empty: default_integrator_names)
};

/// Default names (state, new action) for an integrator in front of the action `name`, following
/// the book: u_s -> (s, u_a) (13.45), u_omega -> (omega, u_alpha) (13.46), u_phi -> (phi, u_omega)
/// (13.47), the wheel speeds u_l, u_r -> (omega_l, u_l), (omega_r, u_r) (13.49). Otherwise the
/// state is the name without its "u_" prefix and the action is the name with "_dot" appended,
/// e.g. u_f -> (f, u_f_dot).
inline std::pair<std::string, std::string> default_integrator_names(const std::string& name) {
  if (name == "u_s") return {"s", "u_a"};
  if (name == "u_omega") return {"omega", "u_alpha"};
  if (name == "u_phi") return {"phi", "u_omega"};
  if (name == "u_l") return {"omega_l", "u_l"};
  if (name == "u_r") return {"omega_r", "u_r"};
  if (name.size() > 2 && name.compare(0, 2, "u_") == 0) return {name.substr(2), name + "_dot"};
  return {name, name + "_dot"};
}

/// The system S with integrators in front of K of its action variables (Section 13.2.4, steps
/// 1-4): each chosen u_i becomes a state x_{n+k} = u_i, and a new action u'_i takes its place in
/// the action vector, with x_{n+k}' = u'_i. For inner state x in R^n and the new state
/// z = (x, w) in R^{n+K}:
///
///     x' = f(x, v),  w_k' = u_{i_k},  where v = u with v_{i_k} = w_k.
///
/// Applying it to its own result chains integrators (e.g. (13.48) from (13.15)).
///
/// - The state is (inner state, integrated actions in the order given); the action has the inner
///   dimension and order. K may be Eigen::Dynamic (the count is then a run-time value; storage
///   stays bounded by the inner action dimension when that is bounded).
/// - Topology: the inner topology followed by real coordinates whose bounds are the inner
///   action's bounds. Those bounds are a validity question (as for every real coordinate,
///   Topology::within_bounds); f does not enforce them. A finite set of allowed values of an
///   integrated action (e.g. the Reeds-Shepp speeds) becomes the interval it spans.
/// - Action set: the inner box with each integrated coordinate replaced by
///   [-max_rate, max_rate]; value restrictions of the other coordinates are kept. A finite U_d of
///   the inner system does not carry over (its actions mix integrated and plain coordinates).
/// - kappa is the inner kappa of the first n coordinates.
/// - Closed-form Jacobians when the inner system has them.
template <System S, int K = Eigen::Dynamic>
class AddIntegrators {
public:
  using Inner = S;
  using InnerState = typename S::State;
  using Action = typename S::Action;
  static constexpr int InnerN = InnerState::RowsAtCompileTime;
  static constexpr int InnerMaxN = InnerState::MaxRowsAtCompileTime;
  static constexpr int InnerMaxM = Action::MaxRowsAtCompileTime;
  static constexpr int N = detail::add_sizes(InnerN, K);
  static constexpr int MaxN = detail::add_sizes(InnerMaxN, K == Eigen::Dynamic ? InnerMaxM : K);
  using State = Eigen::Matrix<double, N, 1, Eigen::ColMajor, MaxN, 1>;
  using StateJacobian = Eigen::Matrix<double, N, N, Eigen::ColMajor, MaxN, MaxN>;
  using ActionJacobian = Eigen::Matrix<double, N, Action::RowsAtCompileTime, Eigen::ColMajor, MaxN, InnerMaxM>;
  using ActionSetType = std::remove_cvref_t<decltype(std::declval<const S&>().action_set())>;

  AddIntegrators(S inner, const std::vector<IntegratedAction>& integrators) : inner_(std::move(inner)) {
    constexpr const char* where = "AddIntegrators";
    const int n = inner_.state_dim(), m = inner_.action_dim();
    const int k = static_cast<int>(integrators.size());
    if (k < 1) check::fail(where, "integrators must name at least one action");
    if (K != Eigen::Dynamic && k != K)
      check::fail(where, "integrators has " + std::to_string(k) + " entries, expected the compile-time K = " +
                             std::to_string(K));
    const std::vector<std::string> inner_actions = inner_.action_names();
    const auto& inner_set = inner_.action_set();
    Action lower = inner_set.lower(), upper = inner_set.upper();
    for (int j = 0; j < k; ++j) {
      const IntegratedAction& spec = integrators[static_cast<std::size_t>(j)];
      const std::string name = "integrators[" + std::to_string(j) + "]";
      if (spec.action < 0 || spec.action >= m)
        check::fail(where, name + ".action must lie in [0, " + std::to_string(m) + "), got " +
                               std::to_string(spec.action));
      if (std::find(index_.begin(), index_.end(), spec.action) != index_.end())
        check::fail(where, name + ".action " + std::to_string(spec.action) + " is integrated twice");
      detail::positive_or_infinite(spec.max_rate, where, name + ".max_rate");
      index_.push_back(spec.action);
      const auto defaults = default_integrator_names(inner_actions[static_cast<std::size_t>(spec.action)]);
      new_state_names_.push_back(spec.state_name.empty() ? defaults.first : spec.state_name);
      new_action_names_.push_back(spec.action_name.empty() ? defaults.second : spec.action_name);
      lower(spec.action) = -spec.max_rate;
      upper(spec.action) = spec.max_rate;
    }
    // Topology: inner coordinates as they are, then the integrated actions as real coordinates.
    const Topology& t = inner_.topology();
    topology_ = Topology(n + k);
    for (int i = 0; i < n; ++i) {
      if (t.kind(i) == CoordinateKind::quaternion) {
        // A block is four consecutive coordinates starting here; copy it whole.
        topology_.set_quaternion(i);
        for (int q = i; q < i + 4; ++q) topology_.set_weight(q, t.weight(q));
        i += 3;
        continue;
      }
      if (t.kind(i) == CoordinateKind::angle) {
        topology_.set_angle(i);
      } else {
        topology_.set_real(i, t.lower(i), t.upper(i));
      }
      topology_.set_weight(i, t.weight(i));
    }
    for (int j = 0; j < k; ++j) {
      const int i = index_[static_cast<std::size_t>(j)];
      topology_.set_real(n + j, inner_set.lower()(i), inner_set.upper()(i));
    }
    actions_ = ActionSetType(lower, upper);
    for (int i = 0; i < m; ++i)
      if (std::find(index_.begin(), index_.end(), i) == index_.end() && !inner_set.values(i).empty())
        actions_.restrict_values(i, inner_set.values(i));
  }

  const S& inner() const { return inner_; }
  /// Indices of the integrated inner actions, in the order of the new state coordinates.
  const std::vector<int>& integrated_actions() const { return index_; }
  int state_dim() const { return inner_.state_dim() + static_cast<int>(index_.size()); }
  int action_dim() const { return inner_.action_dim(); }
  const Topology& topology() const { return topology_; }
  const ActionSetType& action_set() const { return actions_; }

  /// Section 13.2.4: x' = f(x, v) with the integrated actions read from the state, w' = u_i.
  State f(const State& z, const Action& u) const {
    const int n = inner_.state_dim();
    const InnerState x = inner_state(z);
    const Action v = inner_action(z, u);
    const InnerState xdot = inner_.f(x, v);
    State zdot = zero_vector<State>(state_dim());
    for (int i = 0; i < n; ++i) zdot(i) = xdot(i);
    for (std::size_t j = 0; j < index_.size(); ++j) zdot(n + static_cast<int>(j)) = u(index_[j]);
    return zdot;
  }

  /// [[df/dx, df/dv restricted to the integrated columns], [0, 0]].
  StateJacobian jacobian_x(const State& z, const Action& u) const
    requires AnalyticJacobians<S>
  {
    const int n = inner_.state_dim(), dim = state_dim();
    const InnerState x = inner_state(z);
    const Action v = inner_action(z, u);
    const auto jx = inner_.jacobian_x(x, v);
    const auto ju = inner_.jacobian_u(x, v);
    StateJacobian j = StateJacobian::Zero(dim, dim);
    j.topLeftCorner(n, n) = jx;
    for (std::size_t k = 0; k < index_.size(); ++k) j.col(n + static_cast<int>(k)).head(n) = ju.col(index_[k]);
    return j;
  }

  /// [[df/dv with the integrated columns zeroed], [e_{i_k}^T]].
  ActionJacobian jacobian_u(const State& z, const Action& u) const
    requires AnalyticJacobians<S>
  {
    const int n = inner_.state_dim(), dim = state_dim(), m = action_dim();
    const InnerState x = inner_state(z);
    const Action v = inner_action(z, u);
    const auto ju = inner_.jacobian_u(x, v);
    ActionJacobian j = ActionJacobian::Zero(dim, m);
    j.topRows(n) = ju;
    for (std::size_t k = 0; k < index_.size(); ++k) {
      j.col(index_[k]).head(n).setZero();
      j(n + static_cast<int>(k), index_[k]) = 1.0;
    }
    return j;
  }

  auto configuration(const State& z) const { return inner_.configuration(inner_state(z)); }

  std::vector<std::string> state_names() const {
    std::vector<std::string> names = inner_.state_names();
    names.insert(names.end(), new_state_names_.begin(), new_state_names_.end());
    return names;
  }
  std::vector<std::string> action_names() const {
    std::vector<std::string> names = inner_.action_names();
    for (std::size_t k = 0; k < index_.size(); ++k)
      names[static_cast<std::size_t>(index_[k])] = new_action_names_[k];
    return names;
  }

private:
  InnerState inner_state(const State& z) const {
    InnerState x = zero_vector<InnerState>(inner_.state_dim());
    for (int i = 0; i < inner_.state_dim(); ++i) x(i) = z(i);
    return x;
  }
  Action inner_action(const State& z, const Action& u) const {
    Action v = u;
    const int n = inner_.state_dim();
    for (std::size_t k = 0; k < index_.size(); ++k) v(index_[k]) = z(n + static_cast<int>(k));
    return v;
  }

  S inner_;
  std::vector<int> index_;
  std::vector<std::string> new_state_names_, new_action_names_;
  Topology topology_;
  ActionSetType actions_;
};

// ---------------------------------------------------------------------------------------------
// The models of Section 13.2.4, each with its own f
// ---------------------------------------------------------------------------------------------

namespace detail {
inline Topology heading_topology(int dim, std::initializer_list<std::pair<int, double>> bounded) {
  Topology topology(dim);
  topology.set_angle(2);
  for (const auto& [i, bound] : bounded) topology.set_real(i, -bound, bound);
  return topology;
}
}  // namespace detail

struct BetterUnicycleParameters {
  double max_speed = 1.0;         ///< |s| <= max_speed: bound of the state s (validity)
  double max_acceleration = 1.0;  ///< |u_a| <= max_acceleration
  double max_turn_rate = 1.0;     ///< |u_omega| <= max_turn_rate
};

/// The unicycle (13.18) with an integrator in front of u_s (13.45): x = (x, y, theta, s),
/// u = (u_a, u_omega) (the action keeps the unicycle's order, u_a in place of u_s):
///
///     x' = s cos theta,  y' = s sin theta,  theta' = u_omega,  s' = u_a.
class BetterUnicycle {
public:
  using State = Eigen::Vector4d;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;

  explicit BetterUnicycle(const BetterUnicycleParameters& p = {}) : p_(p) {
    check::positive(p.max_speed, "BetterUnicycle", "max_speed");
    check::positive(p.max_acceleration, "BetterUnicycle", "max_acceleration");
    check::positive(p.max_turn_rate, "BetterUnicycle", "max_turn_rate");
    topology_ = detail::heading_topology(4, {{3, p.max_speed}});
    actions_ = ActionSet<2>(Action(-p.max_acceleration, -p.max_turn_rate), Action(p.max_acceleration, p.max_turn_rate));
  }

  const BetterUnicycleParameters& parameters() const { return p_; }
  int state_dim() const { return 4; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.45).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta;
    math::sincos(x(2), sin_theta, cos_theta);
    return {x(3) * cos_theta, x(3) * sin_theta, u(1), u(0)};
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }
  std::vector<std::string> state_names() const { return {"x", "y", "theta", "s"}; }
  std::vector<std::string> action_names() const { return {"u_a", "u_omega"}; }

private:
  BetterUnicycleParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

struct SecondOrderUnicycleParameters {
  double max_speed = 1.0;                 ///< |s| <= max_speed (state bound, validity)
  double max_turn_rate = 1.0;             ///< |omega| <= max_turn_rate (state bound, validity)
  double max_acceleration = 1.0;          ///< |u_a| <= max_acceleration
  double max_angular_acceleration = 1.0;  ///< |u_alpha| <= max_angular_acceleration
};

/// The second-order unicycle (13.46): integrators in front of both actions of (13.18),
/// x = (x, y, theta, s, omega), u = (u_a, u_alpha):
///
///     x' = s cos theta,  y' = s sin theta,  theta' = omega,  s' = u_a,  omega' = u_alpha.
class SecondOrderUnicycle {
public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;

  explicit SecondOrderUnicycle(const SecondOrderUnicycleParameters& p = {}) : p_(p) {
    constexpr const char* where = "SecondOrderUnicycle";
    check::positive(p.max_speed, where, "max_speed");
    check::positive(p.max_turn_rate, where, "max_turn_rate");
    check::positive(p.max_acceleration, where, "max_acceleration");
    check::positive(p.max_angular_acceleration, where, "max_angular_acceleration");
    topology_ = detail::heading_topology(5, {{3, p.max_speed}, {4, p.max_turn_rate}});
    actions_ = ActionSet<2>(Action(-p.max_acceleration, -p.max_angular_acceleration),
                            Action(p.max_acceleration, p.max_angular_acceleration));
  }

  const SecondOrderUnicycleParameters& parameters() const { return p_; }
  int state_dim() const { return 5; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.46).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta;
    math::sincos(x(2), sin_theta, cos_theta);
    State xdot;
    xdot << x(3) * cos_theta, x(3) * sin_theta, x(4), u(0), u(1);
    return xdot;
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }
  std::vector<std::string> state_names() const { return {"x", "y", "theta", "s", "omega"}; }
  std::vector<std::string> action_names() const { return {"u_a", "u_alpha"}; }

private:
  SecondOrderUnicycleParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

struct ContinuousSteeringCarParameters {
  double wheelbase = 1.0;       ///< L > 0
  double max_steer = 0.6;       ///< |phi| <= max_steer < pi/2 (state bound, validity)
  double max_steer_rate = 1.0;  ///< |u_omega| <= max_steer_rate
};

/// The continuous-steering car (13.47): the simple car (13.15) at the fixed speed s = 1 with an
/// integrator in front of the steering angle, x = (x, y, theta, phi), u = (u_omega):
///
///     x' = cos theta,  y' = sin theta,  theta' = tan(phi) / L,  phi' = u_omega.
///
/// (13.47), corrected: the text says "two action variables, u_s and u_omega", but with s = 1
/// fixed u_omega is the only one.
class ContinuousSteeringCar {
public:
  using State = Eigen::Vector4d;
  using Action = Eigen::Matrix<double, 1, 1>;
  using Configuration = Eigen::Vector3d;

  explicit ContinuousSteeringCar(const ContinuousSteeringCarParameters& p = {}) : p_(p) {
    constexpr const char* where = "ContinuousSteeringCar";
    check::positive(p.wheelbase, where, "wheelbase");
    if (!(p.max_steer > 0.0 && p.max_steer < pi / 2))
      check::fail(where, "max_steer must lie in (0, pi/2), got " + check::format_number(p.max_steer));
    check::positive(p.max_steer_rate, where, "max_steer_rate");
    topology_ = detail::heading_topology(4, {{3, p.max_steer}});
    actions_ = ActionSet<1>(Action(-p.max_steer_rate), Action(p.max_steer_rate));
  }

  const ContinuousSteeringCarParameters& parameters() const { return p_; }
  int state_dim() const { return 4; }
  int action_dim() const { return 1; }
  const Topology& topology() const { return topology_; }
  const ActionSet<1>& action_set() const { return actions_; }

  /// (13.47), corrected (s = 1, one action).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta, sin_phi, cos_phi;
    math::sincos(x(2), sin_theta, cos_theta);
    math::sincos(x(3), sin_phi, cos_phi);
    return {cos_theta, sin_theta, sin_phi / (cos_phi * p_.wheelbase), u(0)};
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }
  std::vector<std::string> state_names() const { return {"x", "y", "theta", "phi"}; }
  std::vector<std::string> action_names() const { return {"u_omega"}; }

private:
  ContinuousSteeringCarParameters p_;
  Topology topology_;
  ActionSet<1> actions_;
};

struct SmoothSteeringCarParameters {
  double wheelbase = 1.0;               ///< L > 0
  double max_steer = 0.6;               ///< |phi| <= max_steer < pi/2 (state bound, validity)
  double max_steer_rate = 1.0;          ///< |omega| <= max_steer_rate (state bound, validity)
  double max_steer_acceleration = 1.0;  ///< |u_alpha| <= max_steer_acceleration
};

/// The car with C^1 steering (13.48): a second integrator in front of the steering rate of
/// (13.47), x = (x, y, theta, phi, omega), u = (u_alpha), s = 1:
///
///     x' = cos theta,  y' = sin theta,  theta' = tan(phi) / L,  phi' = omega,  omega' = u_alpha.
class SmoothSteeringCar {
public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Action = Eigen::Matrix<double, 1, 1>;
  using Configuration = Eigen::Vector3d;

  explicit SmoothSteeringCar(const SmoothSteeringCarParameters& p = {}) : p_(p) {
    constexpr const char* where = "SmoothSteeringCar";
    check::positive(p.wheelbase, where, "wheelbase");
    if (!(p.max_steer > 0.0 && p.max_steer < pi / 2))
      check::fail(where, "max_steer must lie in (0, pi/2), got " + check::format_number(p.max_steer));
    check::positive(p.max_steer_rate, where, "max_steer_rate");
    check::positive(p.max_steer_acceleration, where, "max_steer_acceleration");
    topology_ = detail::heading_topology(5, {{3, p.max_steer}, {4, p.max_steer_rate}});
    actions_ = ActionSet<1>(Action(-p.max_steer_acceleration), Action(p.max_steer_acceleration));
  }

  const SmoothSteeringCarParameters& parameters() const { return p_; }
  int state_dim() const { return 5; }
  int action_dim() const { return 1; }
  const Topology& topology() const { return topology_; }
  const ActionSet<1>& action_set() const { return actions_; }

  /// (13.48).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta, sin_phi, cos_phi;
    math::sincos(x(2), sin_theta, cos_theta);
    math::sincos(x(3), sin_phi, cos_phi);
    State xdot;
    xdot << cos_theta, sin_theta, sin_phi / (cos_phi * p_.wheelbase), x(4), u(0);
    return xdot;
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }
  std::vector<std::string> state_names() const { return {"x", "y", "theta", "phi", "omega"}; }
  std::vector<std::string> action_names() const { return {"u_alpha"}; }

private:
  SmoothSteeringCarParameters p_;
  Topology topology_;
  ActionSet<1> actions_;
};

struct SecondOrderCarParameters {
  double wheelbase = 1.0;         ///< L > 0
  double max_steer = 0.6;         ///< |phi| <= max_steer < pi/2 (state bound, validity)
  double max_speed = 1.0;         ///< |s| <= max_speed (state bound, validity)
  double max_acceleration = 1.0;  ///< |u_a| <= max_acceleration
  double max_steer_rate = 1.0;    ///< |u_omega| <= max_steer_rate
};

/// The second-order car: the simple car (13.15) with an integrator in front of each of its two
/// actions (Section 13.2.4: speed u_s -> state s with s' = u_a as in (13.45), steering u_phi ->
/// state phi with phi' = u_omega as in (13.47)), x = (x, y, theta, s, phi), u = (u_a, u_omega):
///
///     x' = s cos theta,  y' = s sin theta,  theta' = (s / L) tan phi,  s' = u_a,  phi' = u_omega.
///
/// The same system as AddIntegrators<SimpleCar, 2> with both actions integrated, as a concrete
/// type (the "dynamic car" of OMPL.app's benchmarks). |s| <= max_speed and |phi| <= max_steer are
/// bounds of the state (Topology), a validity question; f does not enforce them.
class SecondOrderCar {
public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;

  explicit SecondOrderCar(const SecondOrderCarParameters& p = {}) : p_(p) {
    constexpr const char* where = "SecondOrderCar";
    check::positive(p.wheelbase, where, "wheelbase");
    if (!(p.max_steer > 0.0 && p.max_steer < pi / 2))
      check::fail(where, "max_steer must lie in (0, pi/2), got " + check::format_number(p.max_steer));
    check::positive(p.max_speed, where, "max_speed");
    check::positive(p.max_acceleration, where, "max_acceleration");
    check::positive(p.max_steer_rate, where, "max_steer_rate");
    topology_ = detail::heading_topology(5, {{3, p.max_speed}, {4, p.max_steer}});
    actions_ = ActionSet<2>(Action(-p.max_acceleration, -p.max_steer_rate), Action(p.max_acceleration, p.max_steer_rate));
  }

  const SecondOrderCarParameters& parameters() const { return p_; }
  int state_dim() const { return 5; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.15) with s and phi as states.
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta, sin_phi, cos_phi;
    math::sincos(x(2), sin_theta, cos_theta);
    math::sincos(x(4), sin_phi, cos_phi);
    State xdot;
    xdot << x(3) * cos_theta, x(3) * sin_theta, x(3) * sin_phi / (cos_phi * p_.wheelbase), u(0), u(1);
    return xdot;
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }
  std::vector<std::string> state_names() const { return {"x", "y", "theta", "s", "phi"}; }
  std::vector<std::string> action_names() const { return {"u_a", "u_omega"}; }

private:
  SecondOrderCarParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

struct SmoothDifferentialDriveParameters {
  double wheel_radius = 1.0;            ///< r > 0
  double axle_length = 1.0;             ///< L > 0
  double max_wheel_speed = 1.0;         ///< |omega_l|, |omega_r| <= max_wheel_speed (validity)
  double max_wheel_acceleration = 1.0;  ///< |u_l|, |u_r| <= max_wheel_acceleration
};

/// The second-order differential drive (13.49): integrators in front of both wheel speeds of
/// (13.16), x = (x, y, theta, omega_l, omega_r), u = (u_l, u_r) the motor accelerations:
///
///     x' = (r/2)(omega_l + omega_r) cos theta,  y' = (r/2)(omega_l + omega_r) sin theta,
///     theta' = (r/L)(omega_r - omega_l),  omega_l' = u_l,  omega_r' = u_r.
class SmoothDifferentialDrive {
public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;

  explicit SmoothDifferentialDrive(const SmoothDifferentialDriveParameters& p = {}) : p_(p) {
    constexpr const char* where = "SmoothDifferentialDrive";
    check::positive(p.wheel_radius, where, "wheel_radius");
    check::positive(p.axle_length, where, "axle_length");
    check::positive(p.max_wheel_speed, where, "max_wheel_speed");
    check::positive(p.max_wheel_acceleration, where, "max_wheel_acceleration");
    topology_ = detail::heading_topology(5, {{3, p.max_wheel_speed}, {4, p.max_wheel_speed}});
    const double a = p.max_wheel_acceleration;
    actions_ = ActionSet<2>(Action(-a, -a), Action(a, a));
  }

  const SmoothDifferentialDriveParameters& parameters() const { return p_; }
  int state_dim() const { return 5; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.49).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta;
    math::sincos(x(2), sin_theta, cos_theta);
    const double speed = 0.5 * p_.wheel_radius * (x(3) + x(4));
    State xdot;
    xdot << speed * cos_theta, speed * sin_theta, p_.wheel_radius / p_.axle_length * (x(4) - x(3)), u(0), u(1);
    return xdot;
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }
  std::vector<std::string> state_names() const { return {"x", "y", "theta", "omega_l", "omega_r"}; }
  std::vector<std::string> action_names() const { return {"u_l", "u_r"}; }

private:
  SmoothDifferentialDriveParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

}  // namespace kinoplan::systems
