#pragma once
/// \file maneuver_automaton.hpp
/// Motion primitives with modes: the maneuver automaton of Section 14.2.3 (Figure 14.8,
/// Frazzoli's trim trajectories and maneuvers), searched as a hybrid system over X x M.
///
/// A mode m in M is a trim trajectory: a steady motion, given by the values of the "trim
/// coordinates" of the state (for a car: its speed and steering angle) and the action that holds
/// them (for the second-order car, u = 0). A maneuver is a motion primitive (14.13), an action
/// trajectory u~^p on [0, t_F], that takes the trim coordinates from the values of one mode to
/// those of another: transitions from one trim to another are only permitted through a
/// maneuver. The automaton is the graph with the modes as vertices and the maneuvers as edges;
/// from a state in mode m the primitives U^p(x) are m's trim held for Delta t (when m moves at
/// all) and the maneuvers leaving m. The transition equation (14.13) then acts on the augmented
/// state (x, m): x_{k+1} = f_p(x_k, u~^p_k), m_{k+1} = the primitive's target mode.
///
/// `car_with_gears` builds the automaton of a car with gears for the second-order car (the
/// simple car with integrators on its speed and steering, x = (x, y, theta, s, phi)): modes
/// (gear, steering) for gear speeds s_0 < ... (one of them 0, the stopped car) and steering
/// angles phi_0 < ...; maneuvers between adjacent gears at fixed steering (u_a = +-a_max for
/// |s' - s| / a_max: so a car reverses only by stopping first) and between adjacent steering
/// angles at fixed gear (u_omega = +-omega_max for |phi' - phi| / omega_max).
///
/// The search (`maneuver_search`, planner "maneuver-automaton"): the cell-based search of Figure
/// 14.17 over X x M. Each cell of the cubical partition of X (cell.hpp's CellPartition, the same
/// `cells_per_axis` and refinement) holds at most one vertex per mode, the cheapest arrival so
/// far (a cheaper one replaces it, and the one replaced is not expanded); Q is ordered by f = g + h
/// with g the time from x_I and h = the distance (in the plane) to X_G's box over the largest
/// gear speed, a lower bound on the remaining time; a primitive is simulated by RK4 at step h,
/// kept when violation-free, and cut at its first state in X_G, which ends the search when the
/// re-simulated plan passes the re-check (Section 14.3.4). When Q empties the cells are halved
/// (up to max_refinements times). Deterministic.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/planners/cell.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/extend.hpp"
#include "kinoplan/planners/flat_index_map.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/systems/phase_space.hpp"

namespace kinoplan::planners {

/// A maneuver automaton for the system S (see the file comment).
template <System S>
class ManeuverAutomaton {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  using Controls = ActionTrajectoryOf<S>;

  /// A trim trajectory: the values of the trim coordinates, and the action that holds them
  /// (`moves`: whether holding it moves the system at all; a stopped car's trim does not, and is
  /// never applied).
  struct Mode {
    std::string name;
    Eigen::VectorXd trim;
    Action hold;
    bool moves = true;
  };
  /// A maneuver from mode `from` to mode `to`.
  struct Maneuver {
    std::string name;
    int from = 0, to = 0;
    Controls controls;
  };

  /// Checks the structure: trim coordinates within the state, one value per trim coordinate in
  /// each mode, modes pairwise distinct, maneuvers between existing modes, non-empty, with
  /// actions in U; and the dynamics: every maneuver, simulated (RK4, step h) from a state with
  /// its source mode's trim values, ends at its target mode's (to 1e-9, relatively), and every
  /// mode's hold keeps its trim values. Throws kinoplan::invalid_argument naming the first
  /// offender.
  ///
  /// `speed_bound`: a bound on the speed of the first two state coordinates (the position in the
  /// plane) along every primitive, for the search's lower bound on the time to X_G; 0: none.
  ManeuverAutomaton(const S& sys, std::vector<int> trim_coordinates, std::vector<Mode> modes,
                    std::vector<Maneuver> maneuvers, double h, double speed_bound = 0.0)
      : trim_coordinates_(std::move(trim_coordinates)), modes_(std::move(modes)), maneuvers_(std::move(maneuvers)),
        speed_bound_(speed_bound) {
    constexpr const char* where = "ManeuverAutomaton";
    check::positive(h, where, "h");
    check::non_negative(speed_bound, where, "speed_bound");
    if (modes_.empty()) check::fail(where, "needs at least one mode");
    for (const int c : trim_coordinates_)
      if (c < 0 || c >= sys.state_dim())
        check::fail(where, "trim coordinate " + std::to_string(c) + " is not a coordinate of the state (0 to " +
                               std::to_string(sys.state_dim() - 1) + ")");
    for (std::size_t m = 0; m < modes_.size(); ++m) {
      const Mode& mode = modes_[m];
      check::dimension(mode.trim.size(), static_cast<Eigen::Index>(trim_coordinates_.size()), where,
                       "mode " + mode.name + " trim values");
      check::finite(mode.trim, where, "mode " + mode.name + " trim values");
      if (!sys.action_set().contains(mode.hold)) check::fail(where, "mode " + mode.name + ": its hold action is not in U");
      for (std::size_t k = 0; k < m; ++k)
        if (modes_[k].trim == mode.trim) check::fail(where, "modes " + modes_[k].name + " and " + mode.name + " have the same trim values");
    }
    out_.assign(modes_.size(), {});
    for (std::size_t e = 0; e < maneuvers_.size(); ++e) {
      const Maneuver& maneuver = maneuvers_[e];
      if (maneuver.from < 0 || maneuver.from >= mode_count() || maneuver.to < 0 || maneuver.to >= mode_count())
        check::fail(where, "maneuver " + maneuver.name + " joins modes " + std::to_string(maneuver.from) + " -> " +
                               std::to_string(maneuver.to) + ", not modes of the automaton");
      if (maneuver.controls.empty()) check::fail(where, "maneuver " + maneuver.name + " has no controls");
      for (const auto& segment : maneuver.controls.segments())
        if (!sys.action_set().contains(segment.action))
          check::fail(where, "maneuver " + maneuver.name + ": an action is not in U");
      const State end = simulate_from_trim(sys, maneuver.from, maneuver.controls, h);
      if (mode_distance(end, maneuver.to) > 1e-9)
        check::fail(where, "maneuver " + maneuver.name + " does not end in mode " + modes_[maneuver.to].name +
                               ": simulated from " + modes_[maneuver.from].name + " it ends " +
                               check::format_number(mode_distance(end, maneuver.to)) + " from its trim values");
      out_[static_cast<std::size_t>(maneuver.from)].push_back(static_cast<int>(e));
    }
    for (int m = 0; m < mode_count(); ++m) {
      Controls hold;
      hold.append(modes_[static_cast<std::size_t>(m)].hold, 1.0);
      if (mode_distance(simulate_from_trim(sys, m, hold, h), m) > 1e-9)
        check::fail(where, "mode " + modes_[static_cast<std::size_t>(m)].name + ": its hold action does not keep its trim values");
    }
  }

  int mode_count() const { return static_cast<int>(modes_.size()); }
  double speed_bound() const { return speed_bound_; }
  const std::vector<int>& trim_coordinates() const { return trim_coordinates_; }
  const std::vector<Mode>& modes() const { return modes_; }
  const std::vector<Maneuver>& maneuvers() const { return maneuvers_; }
  /// The maneuvers leaving mode m (indices into maneuvers()).
  const std::vector<int>& maneuvers_from(int m) const { return out_[static_cast<std::size_t>(m)]; }

  /// The mode whose trim values x has (within `tolerance` on each trim coordinate), or -1.
  int mode_of(const State& x, double tolerance = 1e-9) const {
    for (int m = 0; m < mode_count(); ++m)
      if (mode_distance(x, m) <= tolerance) return m;
    return -1;
  }

  /// The largest |trim coordinate - value of mode m| at x, relative to max(1, |value|).
  double mode_distance(const State& x, int m) const {
    double d = 0.0;
    const Mode& mode = modes_[static_cast<std::size_t>(m)];
    for (std::size_t k = 0; k < trim_coordinates_.size(); ++k) {
      const double value = mode.trim(static_cast<Eigen::Index>(k));
      d = std::max(d, std::abs(x(trim_coordinates_[k]) - value) / std::max(1.0, std::abs(value)));
    }
    return d;
  }

private:
  State simulate_from_trim(const S& sys, int m, const Controls& controls, double h) const {
    State x = zero_vector<State>(sys.state_dim());
    for (std::size_t k = 0; k < trim_coordinates_.size(); ++k)
      x(trim_coordinates_[k]) = modes_[static_cast<std::size_t>(m)].trim(static_cast<Eigen::Index>(k));
    RK4 integrator;
    for (const auto& segment : controls.segments())
      x = advance(integrator, sys, x, segment.action, segment.duration, h);
    return x;
  }

  std::vector<int> trim_coordinates_;
  std::vector<Mode> modes_;
  std::vector<Maneuver> maneuvers_;
  std::vector<std::vector<int>> out_;
  double speed_bound_ = 0.0;
};

/// The automaton of a car with gears for the second-order car (see the file comment): gear
/// speeds (sorted, one of them 0, within |s| <= max_speed) times steering angles (sorted, within
/// |phi| <= max_steer), modes named "gear s / steer phi"; maneuvers between adjacent gears at
/// full acceleration and between adjacent steering angles at the full steering rate.
inline ManeuverAutomaton<systems::SecondOrderCar> car_with_gears(const systems::SecondOrderCar& car,
                                                                  const std::vector<double>& gear_speeds,
                                                                  const std::vector<double>& steering_angles,
                                                                  double h) {
  using Automaton = ManeuverAutomaton<systems::SecondOrderCar>;
  constexpr const char* where = "car_with_gears";
  const auto& p = car.parameters();
  const auto check_list = [&](const std::vector<double>& values, double bound, const char* name) {
    if (values.empty()) check::fail(where, std::string(name) + " must not be empty");
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!std::isfinite(values[k]) || std::abs(values[k]) > bound)
        check::fail(where, std::string(name) + " must lie within +-" + check::format_number(bound) + ", got " +
                               check::format_number(values[k]));
      if (k > 0 && !(values[k] > values[k - 1])) check::fail(where, std::string(name) + " must be increasing");
    }
  };
  check_list(gear_speeds, p.max_speed, "gear_speeds");
  check_list(steering_angles, p.max_steer, "steering_angles");
  if (std::find(gear_speeds.begin(), gear_speeds.end(), 0.0) == gear_speeds.end())
    check::fail(where, "gear_speeds must include 0 (the stopped car, through which the gears change direction)");
  const int steers = static_cast<int>(steering_angles.size());
  const auto mode_index = [&](int gear, int steer) { return gear * steers + steer; };
  std::vector<Automaton::Mode> modes;
  for (const double s : gear_speeds)
    for (const double phi : steering_angles)
      modes.push_back({"gear " + check::format_number(s) + " / steer " + check::format_number(phi),
                       Eigen::Vector2d(s, phi), Eigen::Vector2d::Zero(), s != 0.0});
  std::vector<Automaton::Maneuver> maneuvers;
  const auto add = [&](int from, int to, double change, double rate, int action) {
    Automaton::Maneuver maneuver;
    maneuver.name = modes[static_cast<std::size_t>(from)].name + " -> " + modes[static_cast<std::size_t>(to)].name;
    maneuver.from = from;
    maneuver.to = to;
    Eigen::Vector2d u = Eigen::Vector2d::Zero();
    u(action) = change > 0.0 ? rate : -rate;
    maneuver.controls.append(u, std::abs(change) / rate);
    maneuvers.push_back(std::move(maneuver));
  };
  const int gears = static_cast<int>(gear_speeds.size());
  for (int g = 0; g < gears; ++g)
    for (int k = 0; k < steers; ++k) {
      const int m = mode_index(g, k);
      for (const int g2 : {g - 1, g + 1})
        if (g2 >= 0 && g2 < gears)
          add(m, mode_index(g2, k), gear_speeds[static_cast<std::size_t>(g2)] - gear_speeds[static_cast<std::size_t>(g)],
              p.max_acceleration, 0);
      for (const int k2 : {k - 1, k + 1})
        if (k2 >= 0 && k2 < steers)
          add(m, mode_index(g, k2),
              steering_angles[static_cast<std::size_t>(k2)] - steering_angles[static_cast<std::size_t>(k)],
              p.max_steer_rate, 1);
    }
  // |(x', y')| = |s| <= the largest gear speed along every primitive (s moves between gears).
  const double top = std::max(std::abs(gear_speeds.front()), std::abs(gear_speeds.back()));
  return Automaton(car, {3, 4}, std::move(modes), std::move(maneuvers), h, top);
}

/// The default automaton of the planner "maneuver-automaton": gears -max_speed / 2 (reverse), 0,
/// max_speed / 2 and max_speed (1 - 1e-9); steering -max_steer, 0, max_steer (1 - 1e-9). (The
/// extreme trims sit just inside the state bounds: integrated, a maneuver onto the bound itself
/// could end a rounding error beyond it, and its state would not be valid.)
inline ManeuverAutomaton<systems::SecondOrderCar> default_car_with_gears(const systems::SecondOrderCar& car, double h) {
  const auto& p = car.parameters();
  const double inside = 1.0 - 1e-9;
  return car_with_gears(car, {-0.5 * p.max_speed, 0.0, 0.5 * p.max_speed, inside * p.max_speed},
                        {-inside * p.max_steer, 0.0, inside * p.max_steer}, h);
}

namespace detail {

/// One run of the search over X x M (see the file comment).
template <System S, class Checker>
class ManeuverSearchRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  using Automaton = ManeuverAutomaton<S>;
  static constexpr const char* where = "maneuver-automaton";

  ManeuverSearchRun(const S& sys, const Checker& checker, const Automaton& automaton, const State& start,
                    const Goal& goal, const collision::StateBounds& bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), automaton_(automaton), goal_(goal), options_(options), clock_(options_),
        x0_(start), partition_(sys.topology(), bounds, where), top_speed_(automaton.speed_bound()) {
    start_mode_ = automaton.mode_of(start);
    if (start_mode_ < 0) {
      std::string values;
      for (const int c : automaton.trim_coordinates())
        values += (values.empty() ? "" : ", ") + sys.state_names()[static_cast<std::size_t>(c)] + " = " +
                  check::format_number(start(c));
      check::fail(where, "x_I is in no mode of the automaton (" + values + ")");
    }
    for (const auto& mode : automaton.modes()) {
      trims_.emplace_back();
      trims_.back().append(mode.hold, options.primitive_duration);
    }
    for (int i = 0; i < 2; ++i) {
      double half = std::numeric_limits<double>::infinity();
      if (goal.tolerance()) half = (*goal.tolerance())(i);
      else if (goal.radius() && goal.topology().weight(i) > 0.0) half = *goal.radius() / goal.topology().weight(i);
      goal_lo_[static_cast<std::size_t>(i)] = goal.center()(i) - half;
      goal_hi_[static_cast<std::size_t>(i)] = goal.center()(i) + half;
    }
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    std::string why;
    for (int level = 0; level <= options_.max_refinements; ++level) {
      why = search(level, result);
      if (result.exact || why != "cells exhausted") break;
    }
    if (!result.exact && best_vertex_ > 0) {
      auto controls = plan_controls(best_vertex_);
      approximate_controls(sys_, checker_, goal_, x0_, std::move(controls), options_.step, result, why);
    }
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(vertices_.size());
    result.tree = export_tree();
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

  /// The primitives of the plan to the last goal vertex found (or the vertex nearest X_G), in
  /// order: (mode before, primitive: -1 for the trim, else the maneuver's index).
  std::vector<std::pair<int, int>> plan_primitives() const {
    std::vector<std::pair<int, int>> out;
    for (int v = plan_vertex_; v > 0; v = vertices_[static_cast<std::size_t>(v)].parent)
      out.emplace_back(vertices_[static_cast<std::size_t>(vertices_[static_cast<std::size_t>(v)].parent)].mode,
                       vertices_[static_cast<std::size_t>(v)].primitive);
    std::reverse(out.begin(), out.end());
    return out;
  }

private:
  struct Vertex {
    State state;
    int mode = 0;
    int parent = -1;
    int primitive = -1;     // into the parent: -1 its mode's trim, else a maneuver
    double duration = 0.0;  // of the primitive as kept (cut at X_G)
    double g = 0.0;
  };
  struct Entry {
    double f;
    int id;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const { return a.f != b.f ? a.f > b.f : a.id > b.id; }
  };

  // The primitive's controls: the trim of `mode` for Delta t, or the maneuver.
  const ActionTrajectoryOf<S>& primitive_controls(int mode, int primitive) const {
    if (primitive >= 0) return automaton_.maneuvers()[static_cast<std::size_t>(primitive)].controls;
    return trims_[static_cast<std::size_t>(mode)];
  }

  std::string search(int level, PlanResult<S>& result) {
    vertices_.clear();
    visited_.clear();
    open_ = {};
    partition_.set_cells(options_.cells_per_axis << level);
    Vertex root;
    root.state = x0_;
    root.mode = start_mode_;
    vertices_.push_back(root);
    best_vertex_ = 0;
    best_distance_ = std::min(best_distance_, goal_.distance(x0_));
    visited_.insert(key(x0_, start_mode_), 0);
    open_.push({heuristic(x0_), 0});
    if (goal_.contains(x0_) &&
        accept_controls(sys_, checker_, goal_, x0_, ActionTrajectoryOf<S>(), options_.step, result, clock_.start(),
                        options_, stats_))
      return "goal reached";
    while (true) {
      const std::string why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(vertices_.size()), best_distance_);
      if (!why.empty()) return why;
      if (open_.empty()) return "cells exhausted";
      const int current = open_.top().id;
      open_.pop();
      // Superseded by a cheaper arrival in its (cell, mode): not expanded.
      const Vertex& top = vertices_[static_cast<std::size_t>(current)];
      if (visited_.find(key(top.state, top.mode)) != current) continue;
      ++stats_.iterations;
      if (expand(current, result)) return "goal reached";
    }
  }

  // U^p(x) from the vertex: its mode's trim (if it moves) and the maneuvers leaving its mode.
  bool expand(int current, PlanResult<S>& result) {
    const Vertex from = vertices_[static_cast<std::size_t>(current)];
    const auto& mode = automaton_.modes()[static_cast<std::size_t>(from.mode)];
    if (mode.moves && try_primitive(current, from, -1, from.mode, result)) return true;
    for (const int e : automaton_.maneuvers_from(from.mode))
      if (try_primitive(current, from, e, automaton_.maneuvers()[static_cast<std::size_t>(e)].to, result)) return true;
    return false;
  }

  // (14.13) on X x M: the primitive simulated from the vertex (RK4, step h), cut at its first
  // state in X_G; kept when violation-free and its (cell, mode) is new.
  bool try_primitive(int current, const Vertex& from, int primitive, int to, PlanResult<S>& result) {
    const ActionTrajectoryOf<S>& controls = primitive_controls(from.mode, primitive);
    path_.assign(1, from.state);
    times_.assign(1, 0.0);
    RK4 integrator;
    double begin = 0.0;
    for (const auto& segment : controls.segments()) {
      const int substeps = substeps_for(segment.duration, options_.step);
      const State x = path_.back();
      integrator.integrate(sys_, x, segment.action, segment.duration, substeps, [&](int k, const State& xk) {
        State y = xk;
        sys_.topology().normalize(y);
        path_.push_back(y);
        times_.push_back(k == substeps ? begin + segment.duration : begin + segment.duration * k / substeps);
      });
      begin += segment.duration;
      stats_.propagations += static_cast<std::uint64_t>(substeps);
    }
    int kept = static_cast<int>(path_.size()) - 1;
    bool in_goal = false;
    for (int k = 1; k <= kept; ++k)
      if (goal_.contains(path_[static_cast<std::size_t>(k)])) {
        kept = k;
        in_goal = true;
        break;
      }
    const State& x = path_[static_cast<std::size_t>(kept)];
    const std::uint64_t k = key(x, to);
    const double g = from.g + times_[static_cast<std::size_t>(kept)];
    if (!in_goal) {
      if (!partition_.in_bounds(x)) return false;
      const int holder = visited_.find(k);
      if (holder >= 0 && !(g < vertices_[static_cast<std::size_t>(holder)].g - 1e-9)) return false;
    }
    const int valid = valid_prefix(checker_, path_.data(), kept);
    stats_.collision_checks += static_cast<std::uint64_t>(std::min(std::max(valid, 0) + 1, kept));
    if (valid < kept) return false;
    Vertex vertex;
    vertex.state = x;
    vertex.mode = to;
    vertex.parent = current;
    vertex.primitive = primitive;
    vertex.duration = times_[static_cast<std::size_t>(kept)];
    vertex.g = g;
    vertices_.push_back(vertex);
    const int id = static_cast<int>(vertices_.size()) - 1;
    const double d = goal_.distance(x);
    if (d < best_distance_) {
      best_distance_ = d;
      best_vertex_ = id;
    }
    if (in_goal) {
      plan_vertex_ = id;
      return accept_controls(sys_, checker_, goal_, x0_, plan_controls(id), options_.step, result, clock_.start(),
                             options_, stats_);
      // (a failed re-check: rounding put the re-simulated end just outside X_G; the search goes on)
    }
    visited_.assign(k, id);  // the cell's vertex in this mode: the cheapest arrival so far
    open_.push({vertex.g + heuristic(x), id});
    return false;
  }

  // The controls x_I -> v: each primitive as kept (the last one possibly cut at X_G).
  ActionTrajectoryOf<S> plan_controls(int v) {
    plan_vertex_ = v;
    std::vector<int> chain;
    for (int u = v; u > 0; u = vertices_[static_cast<std::size_t>(u)].parent) chain.push_back(u);
    std::reverse(chain.begin(), chain.end());
    ActionTrajectoryOf<S> controls;
    for (const int u : chain) {
      const Vertex& vertex = vertices_[static_cast<std::size_t>(u)];
      double left = vertex.duration;
      const auto& primitive = primitive_controls(vertices_[static_cast<std::size_t>(vertex.parent)].mode, vertex.primitive);
      for (const auto& segment : primitive.segments()) {
        const double d = std::min(left, segment.duration);
        if (d > 0.0) controls.append(segment.action, d);
        left -= d;
      }
    }
    return controls;
  }

  // A lower bound on the time to X_G: the planar distance to X_G's box over the top gear speed.
  double heuristic(const State& x) const {
    if (!(top_speed_ > 0.0)) return 0.0;
    double sum = 0.0;
    for (int i = 0; i < 2; ++i) {
      const double gap = std::max({goal_lo_[static_cast<std::size_t>(i)] - x(i), x(i) - goal_hi_[static_cast<std::size_t>(i)], 0.0});
      sum += gap * gap;
    }
    return std::sqrt(sum) / top_speed_;
  }

  std::uint64_t key(const State& x, int mode) const {
    return partition_.key(x) * static_cast<std::uint64_t>(automaton_.mode_count()) + static_cast<std::uint64_t>(mode);
  }

  // The search graph of the last resolution: each vertex with its primitive from the parent
  // (its first action, its duration as kept) and the primitive's states at the steps of h.
  PlanTree<State, Action> export_tree() const {
    PlanTree<State, Action> t;
    RK4 integrator;
    for (const Vertex& v : vertices_) {
      t.states.push_back(v.state);
      t.parents.push_back(v.parent);
      t.durations.push_back(v.duration);
      t.swath_begin.push_back(t.swath.size());
      if (v.parent < 0) {
        t.actions.push_back(zero_vector<Action>(sys_.action_dim()));
        continue;
      }
      const Vertex& parent = vertices_[static_cast<std::size_t>(v.parent)];
      const auto& controls = primitive_controls(parent.mode, v.primitive);
      t.actions.push_back(controls.segments().front().action);
      State x = parent.state;
      double begin = 0.0;
      for (const auto& segment : controls.segments()) {
        const int substeps = substeps_for(segment.duration, options_.step);
        const double step = segment.duration / substeps;
        for (int k = 1; k <= substeps && begin + k * step < v.duration - 1e-12; ++k) {
          x = integrator.integrate(sys_, x, segment.action, step, 1, DiscardOutput{});
          sys_.topology().normalize(x);
          t.swath.push_back(x);
        }
        begin += segment.duration;
        if (begin >= v.duration - 1e-12) break;
      }
    }
    t.swath_begin.push_back(t.swath.size());
    return t;
  }

  const S& sys_;
  const Checker& checker_;
  const Automaton& automaton_;
  const Goal& goal_;
  const PlannerOptions& options_;
  RunClock<S> clock_;
  State x0_;
  CellPartition partition_;
  PlannerStats stats_;
  int start_mode_ = 0;
  double top_speed_ = 0.0;
  std::array<double, 2> goal_lo_{}, goal_hi_{};
  std::vector<Vertex> vertices_;
  FlatIndexMap visited_;
  std::priority_queue<Entry, std::vector<Entry>, Later> open_;
  std::vector<ActionTrajectoryOf<S>> trims_;  // each mode's trim held for Delta t
  std::vector<State> path_;
  std::vector<double> times_;
  int best_vertex_ = -1, plan_vertex_ = -1;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

}  // namespace detail

/// The search over X x M of a maneuver automaton (see the file comment) from `start` (which must
/// be in a mode of the automaton) to `goal`, cells over `bounds`. Throws kinoplan::invalid_argument
/// for bad options, a start that is not valid or in no mode.
template <System S, class Checker>
PlanResult<S> maneuver_search(const S& sys, const Checker& checker, const ManeuverAutomaton<S>& automaton,
                              const typename S::State& start, const Goal& goal, const collision::StateBounds& bounds,
                              const PlannerOptions& options) {
  const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, "maneuver-automaton");
  detail::ManeuverSearchRun<S, Checker> run(sys, checker, automaton, x0, goal, bounds, options);
  return run.run();
}

}  // namespace kinoplan::planners
