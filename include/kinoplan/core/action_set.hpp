#pragma once
/// \file action_set.hpp
/// The action space U of a system: box bounds plus an optional finite subset U_d (the discrete-time
/// model of Section 14.2.2, item 2). When U is itself finite (e.g. binary thrusters), U_d = U and
/// `is_finite()` is true.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "kinoplan/core/errors.hpp"

namespace kinoplan {

template <int M>
class ActionSet {
public:
  using Action = Eigen::Matrix<double, M, 1>;

  ActionSet() = default;

  /// Box U = [lower, upper] (componentwise).
  ActionSet(const Action& lower, const Action& upper) : lower_(lower), upper_(upper) {
    check::dimension(upper.size(), lower.size(), "ActionSet", "upper");
    for (Eigen::Index i = 0; i < lower.size(); ++i) {
      if (std::isnan(lower(i)) || std::isnan(upper(i)) || !(lower(i) <= upper(i)))
        check::fail("ActionSet", "bounds must satisfy lower <= upper, entry " + std::to_string(i) +
                                     " is [" + check::format_number(lower(i)) + ", " +
                                     check::format_number(upper(i)) + "]");
    }
  }

  const Action& lower() const { return lower_; }
  const Action& upper() const { return upper_; }
  int dim() const { return static_cast<int>(lower_.size()); }

  /// The finite subset U_d (empty when none was chosen).
  const std::vector<Action>& discrete() const { return discrete_; }
  /// True when U itself is finite, so that U_d = U is the whole action set.
  bool is_finite() const { return finite_; }

  /// Sets U_d; every element must lie in the box. `whole_set` marks U as finite (U_d = U).
  void set_discrete(std::vector<Action> actions, bool whole_set = false) {
    for (const Action& u : actions) {
      check::dimension(u.size(), lower_.size(), "ActionSet::set_discrete", "action");
      if (!contains(u))
        check::fail("ActionSet::set_discrete", "an action of U_d lies outside the bounds");
    }
    discrete_ = std::move(actions);
    finite_ = whole_set;
  }

  /// Restricts coordinate i to finitely many values inside its bounds, e.g. the Reeds-Shepp
  /// car's speeds u_s in {-1, 0, 1} while its steering stays an interval (Section 13.1.2).
  void restrict_values(int i, std::vector<double> values) {
    if (i < 0 || i >= dim())
      check::fail("ActionSet::restrict_values", "coordinate " + std::to_string(i) + " out of range [0, " +
                                                    std::to_string(dim()) + ")");
    if (values.empty()) check::fail("ActionSet::restrict_values", "values must not be empty");
    for (const double v : values)
      if (!(v >= lower_(i) && v <= upper_(i)))
        check::fail("ActionSet::restrict_values", "value " + check::format_number(v) +
                                                      " lies outside the bounds of coordinate " +
                                                      std::to_string(i));
    if (values_.size() != static_cast<std::size_t>(dim())) values_.resize(static_cast<std::size_t>(dim()));
    values_[static_cast<std::size_t>(i)] = std::move(values);
  }

  /// The values coordinate i is restricted to (empty: the whole interval).
  const std::vector<double>& values(int i) const {
    static const std::vector<double> none;
    if (i < 0 || static_cast<std::size_t>(i) >= values_.size()) return none;
    return values_[static_cast<std::size_t>(i)];
  }

  /// u in U: inside the box, on the allowed values of restricted coordinates, and a member of U
  /// when U is finite.
  template <class Derived>
  bool contains(const Eigen::MatrixBase<Derived>& u, double tolerance = 1e-12) const {
    if (u.size() != lower_.size()) return false;
    for (Eigen::Index i = 0; i < u.size(); ++i)
      if (!(u(i) >= lower_(i) - tolerance && u(i) <= upper_(i) + tolerance)) return false;
    for (std::size_t i = 0; i < values_.size(); ++i) {
      if (values_[i].empty()) continue;
      bool allowed = false;
      for (const double v : values_[i])
        allowed = allowed || std::fabs(u(static_cast<Eigen::Index>(i)) - v) <= tolerance;
      if (!allowed) return false;
    }
    if (!finite_) return true;
    for (const Action& d : discrete_)
      if ((d - u).cwiseAbs().maxCoeff() <= tolerance) return true;
    return false;
  }

  /// Componentwise projection onto the box.
  template <class Derived>
  Action clamp(const Eigen::MatrixBase<Derived>& u) const {
    return u.cwiseMax(lower_).cwiseMin(upper_);
  }

private:
  Action lower_;
  Action upper_;
  std::vector<Action> discrete_;
  std::vector<std::vector<double>> values_;  // per coordinate; empty vector = unrestricted
  bool finite_ = false;
};

}  // namespace kinoplan
