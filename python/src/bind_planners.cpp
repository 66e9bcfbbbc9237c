// Python bindings of issue 6: planning a scenario's problem with a planner of
// kinoplan/planners/plan.hpp. The package's `kp.plan` (planning.py) validates the Python-level
// arguments and turns the arrays returned here into a PlanResult.
#include "bind_system.hpp"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <kinoplan/io/scenario.hpp>
#include <kinoplan/planners/plan.hpp>

namespace kinoplan::python {
namespace {

using namespace pybind11::literals;
using planners::PlannerOptions;

/// A planner result with the system type erased: NumPy-ready arrays.
struct PlanArrays {
  bool solved = false, exact = false;
  double cost = 0.0, time = 0.0, goal_distance = 0.0;
  std::string message;
  Eigen::MatrixXd control_actions;    // (k, m)
  Eigen::VectorXd control_durations;  // (k,)
  SimulationArrays trajectory;
  planners::PlannerStats stats;
  Eigen::MatrixXd solutions;  // (s, 2): time, cost
  Eigen::MatrixXd tree_states, tree_actions, tree_swath;
  Eigen::VectorXi tree_parents;
  Eigen::VectorXd tree_durations;
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> tree_swath_begin;
};

template <class S>
PlanArrays to_arrays(const S& sys, const planners::PlanResult<S>& r) {
  PlanArrays out;
  const int n = sys.state_dim(), m = sys.action_dim();
  out.solved = r.solved;
  out.exact = r.exact;
  out.cost = r.cost;
  out.time = r.time;
  out.goal_distance = r.goal_distance;
  out.message = r.message;
  control_arrays(r.controls, m, out.control_actions, out.control_durations);
  out.trajectory = trajectory_arrays(r.trajectory, n, m);
  out.stats = r.stats;
  out.solutions.resize(static_cast<Eigen::Index>(r.solutions.size()), 2);
  for (std::size_t k = 0; k < r.solutions.size(); ++k)
    out.solutions.row(static_cast<Eigen::Index>(k)) << r.solutions[k].time, r.solutions[k].cost;
  const auto& t = r.tree;
  out.tree_states = rows_of(t.states, n);
  out.tree_actions = rows_of(t.actions, m);
  out.tree_swath = rows_of(t.swath, n);
  out.tree_parents = Eigen::Map<const Eigen::VectorXi>(t.parents.data(), static_cast<Eigen::Index>(t.parents.size()));
  out.tree_durations = Eigen::Map<const Eigen::VectorXd>(t.durations.data(), static_cast<Eigen::Index>(t.durations.size()));
  out.tree_swath_begin.resize(static_cast<Eigen::Index>(t.swath_begin.size()));
  for (std::size_t k = 0; k < t.swath_begin.size(); ++k)
    out.tree_swath_begin(static_cast<Eigen::Index>(k)) = static_cast<std::int64_t>(t.swath_begin[k]);
  return out;
}

// ---- options -------------------------------------------------------------------------------------

[[noreturn]] void option_type_error(const std::string& name, const char* expected, py::handle value) {
  throw py::type_error("plan: option " + name + " must be " + expected + ", got " +
                       std::string(py::str(py::type::of(value).attr("__name__"))));
}

bool is_bool(py::handle v) { return PyBool_Check(v.ptr()); }
bool is_integer(py::handle v) {
  return !is_bool(v) && (PyLong_Check(v.ptr()) || py::isinstance(v, py::module_::import("numpy").attr("integer")));
}
bool is_real(py::handle v) {
  return !is_bool(v) && (is_integer(v) || PyFloat_Check(v.ptr()) ||
                         py::isinstance(v, py::module_::import("numpy").attr("floating")));
}

double real_option(const std::string& name, py::handle v) {
  if (!is_real(v)) option_type_error(name, "a number", v);
  return v.cast<double>();
}
long long integer_option(const std::string& name, py::handle v) {
  if (!is_integer(v)) option_type_error(name, "an integer", v);
  return v.cast<long long>();
}

/// The options kp.plan accepts besides seed and time_limit (planners::planner_option_fields).
std::vector<std::string> option_names() {
  std::vector<std::string> names;
  for (const auto& f : planners::planner_option_fields()) names.emplace_back(f.name);
  return names;
}

/// Sets option `name` from a Python value of the field's kind: a number, an integer, a bool
/// (TypeError otherwise). Ranges are the planner's business (PlannerOptions::validate), except
/// what the C++ type cannot hold.
void set_option(PlannerOptions& o, const std::string& name, py::handle v) {
  const planners::PlannerOptionField* field = planners::find_planner_option(name);
  if (!field) check::fail("plan", "unknown option '" + name + "' (known: " + planners::planner_option_list() + ")");
  std::visit(
      [&](auto member) {
        using T = std::remove_reference_t<decltype(o.*member)>;
        if constexpr (std::is_same_v<T, bool>) {
          if (!is_bool(v)) option_type_error(name, "a bool", v);
          o.*member = v.cast<bool>();
        } else if constexpr (std::is_same_v<T, double>) {
          o.*member = real_option(name, v);
        } else {
          const long long n = integer_option(name, v);
          if constexpr (std::is_same_v<T, std::uint64_t>) {
            if (n <= 0) check::fail("plan", name + " must be positive, got " + std::to_string(n));
          } else if (n < std::numeric_limits<int>::min() || n > std::numeric_limits<int>::max()) {
            check::fail("plan", name + " is out of range, got " + std::to_string(n));
          }
          o.*member = static_cast<T>(n);
        }
      },
      field->member);
}

py::dict stats_dict(const planners::PlannerStats& s) {
  return py::dict("iterations"_a = s.iterations, "nodes"_a = s.nodes, "swath_points"_a = s.swath_points,
                  "propagations"_a = s.propagations, "collision_checks"_a = s.collision_checks, "splits"_a = s.splits,
                  "rejected_solutions"_a = s.rejected_solutions, "goal_shots"_a = s.goal_shots, "time"_a = s.time);
}

py::dict progress_dict(const planners::PlannerProgress& p) {
  return py::dict("iterations"_a = p.iterations, "nodes"_a = p.nodes, "time"_a = p.time, "time_limit"_a = p.time_limit,
                  "best_cost"_a = p.best_cost, "goal_distance"_a = p.goal_distance, "finished"_a = p.finished);
}

/// A system defined in Python (kp.plan(..., system=obj)): obj.f(x, u) -> x' (NumPy in and out),
/// obj.state_dim, obj.action_dim, obj.action_lower, obj.action_upper, and optionally
/// obj.angle_mask (which state coordinates are angles), obj.state_names, obj.action_names and
/// obj.configuration(x) (default: the first coordinates the robot reads, x, y, theta). Every
/// evaluation of f takes the GIL and converts arrays: correct, but far slower than a bound system.
class PythonSystem {
public:
  using State = Eigen::VectorXd;
  using Action = Eigen::VectorXd;
  using Configuration = Eigen::VectorXd;

  PythonSystem(const py::object& obj, int configuration_dim) : configuration_dim_(configuration_dim) {
    constexpr const char* where = "plan";
    for (const char* name : {"f", "state_dim", "action_dim", "action_lower", "action_upper"})
      if (!py::hasattr(obj, name))
        throw py::type_error(std::string(where) + ": system must have " + name +
                             " (a Python system needs f(x, u), state_dim, action_dim, action_lower, action_upper)");
    // The Python objects live behind a shared_ptr so that copies of the system (planners and
    // checkers hold it by value, with the GIL released) never touch Python reference counts;
    // the last owner drops them with the GIL held.
    py_ = std::shared_ptr<Callbacks>(new Callbacks{obj.attr("f"), py::none()}, [](Callbacks* c) {
      py::gil_scoped_acquire gil;
      delete c;
    });
    if (!PyCallable_Check(py_->f.ptr())) throw py::type_error("plan: system.f must be callable f(x, u) -> x'");
    n_ = obj.attr("state_dim").cast<int>();
    m_ = obj.attr("action_dim").cast<int>();
    if (n_ < 1 || m_ < 1) check::fail(where, "system.state_dim and system.action_dim must be positive");
    if (n_ < configuration_dim_)
      check::fail(where, "system.state_dim is " + std::to_string(n_) + " but the robot reads " +
                             std::to_string(configuration_dim_) + " configuration coordinates");
    const auto lower = obj.attr("action_lower").cast<Eigen::VectorXd>();
    const auto upper = obj.attr("action_upper").cast<Eigen::VectorXd>();
    check::dimension(lower.size(), m_, where, "system.action_lower");
    check::dimension(upper.size(), m_, where, "system.action_upper");
    for (int i = 0; i < m_; ++i)
      if (std::isnan(lower(i)) || std::isnan(upper(i)) || !(lower(i) <= upper(i)))
        check::fail(where, "system.action_lower must not exceed system.action_upper (coordinate " + std::to_string(i) + ")");
    actions_ = ActionSet<Eigen::Dynamic>(lower, upper);
    topology_ = Topology(n_);
    if (py::hasattr(obj, "angle_mask")) {
      const auto mask = obj.attr("angle_mask").cast<std::vector<bool>>();
      check::dimension(static_cast<Eigen::Index>(mask.size()), n_, where, "system.angle_mask");
      for (int i = 0; i < n_; ++i)
        if (mask[static_cast<std::size_t>(i)]) topology_.set_angle(i);
    }
    for (int i = 0; i < n_; ++i) state_names_.push_back(std::string("x").append(std::to_string(i)));
    for (int i = 0; i < m_; ++i) action_names_.push_back(std::string("u").append(std::to_string(i)));
    if (py::hasattr(obj, "state_names")) state_names_ = obj.attr("state_names").cast<std::vector<std::string>>();
    if (py::hasattr(obj, "action_names")) action_names_ = obj.attr("action_names").cast<std::vector<std::string>>();
    if (py::hasattr(obj, "configuration")) py_->configuration = obj.attr("configuration");
  }

  State f(const State& x, const Action& u) const {
    py::gil_scoped_acquire gil;
    const py::object r = py_->f(x, u);
    State out;
    try {
      out = r.cast<Eigen::VectorXd>();
    } catch (const py::cast_error&) {
      throw py::type_error("plan: system.f must return a vector of " + std::to_string(n_) + " numbers");
    }
    if (out.size() != n_)
      check::fail("plan", "system.f returned " + std::to_string(out.size()) + " numbers, expected " + std::to_string(n_));
    return out;
  }
  Configuration configuration(const State& x) const {
    if (py_->configuration.is_none()) return x.head(configuration_dim_);
    py::gil_scoped_acquire gil;
    return py_->configuration(x).cast<Eigen::VectorXd>();
  }
  const Topology& topology() const { return topology_; }
  const ActionSet<Eigen::Dynamic>& action_set() const { return actions_; }
  int state_dim() const { return n_; }
  int action_dim() const { return m_; }
  std::vector<std::string> state_names() const { return state_names_; }
  std::vector<std::string> action_names() const { return action_names_; }

private:
  struct Callbacks {
    py::object f, configuration;
  };
  std::shared_ptr<Callbacks> py_;
  int configuration_dim_ = 3;
  int n_ = 0, m_ = 0;
  Topology topology_{1};
  ActionSet<Eigen::Dynamic> actions_;
  std::vector<std::string> state_names_, action_names_;
};

/// Plans with the GIL released. `progress` (None or a callable taking a dict) is called with the
/// GIL held; an exception from it, or a pending signal (Ctrl-C), cancels the planner and is raised
/// once it has returned.
py::dict plan_scenario(const io::Scenario& scenario, const std::string& planner, std::uint64_t seed, double time_limit,
                       const py::dict& options, const py::object& progress, const py::object& system) {
  PlannerOptions o;
  o.seed = seed;
  o.time_limit = time_limit;
  for (const auto& [key, value] : options) {
    if (!py::isinstance<py::str>(key)) throw py::type_error("plan: option names must be strings");
    set_option(o, key.cast<std::string>(), value);
  }
  std::atomic<bool> cancel{false};
  o.cancel = &cancel;
  std::optional<py::error_already_set> pending;  // from the progress callable, or a signal
  o.progress = [&](const planners::PlannerProgress& p) {
    if (cancel.load()) return;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      // The signal handler raised (KeyboardInterrupt): keep it for after the planner returns.
      pending.emplace();
      cancel.store(true);
      return;
    }
    if (progress.is_none()) return;
    try {
      progress(progress_dict(p));
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
      cancel.store(true);
    }
  };
  PlanArrays arrays;
  if (system.is_none()) {
    py::gil_scoped_release release;
    arrays = planners::plan_scenario(scenario, planner, o, [](const auto& sys, const auto&, auto&& result) {
      return to_arrays(sys, result);
    });
  } else {
    // The scenario's world, robot, start, goal and bounds with a system defined in Python.
    if (!scenario.planar()) check::fail("plan", "a Python system can be planned in a 2-D world only");
    const auto& robot = std::get<collision::Robot2D>(scenario.robot);
    PythonSystem sys(system, robot.configuration_dim());
    const int n = sys.state_dim();
    check::dimension(scenario.start.size(), n, "plan", "the scenario's start (for system.state_dim)");
    check::dimension(scenario.goal.dim(), n, "plan", "the scenario's goal (for system.state_dim)");
    const collision::PlanarValidityChecker<PythonSystem> checker(*std::get<0>(scenario.world), robot, sys,
                                                                 scenario.collision_tolerance, scenario.bounds);
    // The goal compares angles as the system's topology says.
    const Goal goal = scenario.goal.kind() == Goal::Kind::ball
                          ? Goal::ball(scenario.goal.center(), *scenario.goal.radius(), sys.topology())
                          : Goal::box(scenario.goal.center(), *scenario.goal.tolerance(), sys.topology());
    const Eigen::VectorXd x0 = scenario.start;
    {
      py::gil_scoped_release release;
      auto result = planners::plan(planner, sys, checker, x0, goal, scenario.bounds, o);
      arrays = to_arrays(sys, result);
    }
  }
  if (pending) throw std::move(*pending);
  const auto& tr = arrays.trajectory;
  return py::dict(
      "solved"_a = arrays.solved, "exact"_a = arrays.exact, "cost"_a = arrays.cost, "time"_a = arrays.time,
      "goal_distance"_a = arrays.goal_distance, "message"_a = arrays.message,
      "control_actions"_a = arrays.control_actions, "control_durations"_a = arrays.control_durations,
      "t"_a = tr.t, "x"_a = tr.x, "u"_a = tr.u, "stats"_a = stats_dict(arrays.stats), "solutions"_a = arrays.solutions,
      "tree_states"_a = arrays.tree_states, "tree_parents"_a = arrays.tree_parents,
      "tree_actions"_a = arrays.tree_actions, "tree_durations"_a = arrays.tree_durations,
      "tree_swath"_a = arrays.tree_swath, "tree_swath_begin"_a = arrays.tree_swath_begin);
}

}  // namespace

void bind_planners(py::module_& m) {
  m.def("_plan", &plan_scenario, "scenario"_a, "planner"_a, "seed"_a, "time_limit"_a, "options"_a, "progress"_a,
        "system"_a = py::none(),
        "Plans a Scenario's problem (use kinoplan.plan).");
  m.def("planner_names", &planners::planner_names, "The planner names kinoplan.plan accepts.");
  m.def("_planner_option_names", &option_names, "The options kinoplan.plan accepts besides seed and time_limit.");
}

}  // namespace kinoplan::python
