#pragma once
/// \file scenario.hpp
/// Planning problems as data: a `Scenario` is the tuple of Formulation 14.1 made concrete — the
/// system x' = f(x, u) (item 1-2 and 5 by its action set), the world and the robot that give X_obs
/// through kappa (items 3-4, (14.2)), x_I, X_G and the state bounds that make X bounded — plus an
/// optional time limit and the tolerance of segment checking (collision/segment.hpp).
///
/// Scenario files are JSON (format "kinoplan-scenario", version 1; the schema is
/// data/scenarios/schema.json and docs/scenarios.md describes every field). Loading validates
/// everything and throws `ScenarioError` (a kinoplan::invalid_argument) whose message names the
/// file, the field and the reason:
///
///     "bug_trap.json: world.obstacles[3].radius: must be positive and finite, got -1"
///
/// Unknown fields are errors, not ignored. Loading also refuses a start state outside the bounds or
/// in collision, and a goal centre of the wrong dimension.
///
/// JSON is parsed in src/io/scenario.cpp; no JSON type appears in this header.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "kinoplan/collision/robot2d.hpp"
#include "kinoplan/collision/validity.hpp"
#include "kinoplan/collision/validity3d.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/collision/world3d.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/systems/integrator_chain.hpp"
#include "kinoplan/systems/lagrangian.hpp"
#include "kinoplan/systems/newton_euler.hpp"
#include "kinoplan/systems/phase_space.hpp"
#include "kinoplan/systems/unicycle.hpp"
#include "kinoplan/systems/wheeled.hpp"

namespace kinoplan::io {

/// The current version of the scenario file format.
inline constexpr int scenario_format_version = 1;

/// A malformed scenario: the message is "<file>: <field>: <reason>"; the parts are kept apart
/// too. `field` is a JSON path such as "world.obstacles[3].radius" ("" for the whole file).
class ScenarioError : public invalid_argument {
public:
  ScenarioError(std::string file, std::string field, std::string reason)
      : invalid_argument(compose(file, field, reason)), file_(std::move(file)), field_(std::move(field)),
        reason_(std::move(reason)) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }

private:
  static std::string compose(const std::string& file, const std::string& field, const std::string& reason) {
    return file + ": " + (field.empty() ? std::string() : field + ": ") + reason;
  }
  std::string file_, field_, reason_;
};

/// The systems a scenario can name, by their Python class names in the file ("type"):
/// "Unicycle", "SimpleCar", "DifferentialDrive", "TrailerCar", "Integrators" (any order and
/// dimension, e.g. the point mass of Implementation 11 = order 2, dim 2), "RigidBody3D",
/// "TwoLinkArm", "PlanarArm". Parameters are those of the Python constructors.
using ScenarioSystem =
    std::variant<systems::Unicycle, systems::SimpleCar, systems::DifferentialDrive, systems::TrailerCar,
                 systems::IntegratorChain<>, systems::RigidBody3D, systems::TwoLinkArm, systems::PlanarArm,
                 systems::SecondOrderCar>;

/// The type name of a scenario system ("SimpleCar", ...).
std::string system_type_name(const ScenarioSystem& system);
/// The type names accepted in scenario files, in the order of ScenarioSystem.
const std::vector<std::string>& system_type_names();

/// The world: planar (W = R^2) or spatial (W = R^3). Shared, because validity checkers and the
/// Python objects refer to it.
using ScenarioWorld = std::variant<std::shared_ptr<collision::World2D>, std::shared_ptr<collision::World3D>>;
/// The robot: bodies placed in the plane from the configuration, or a rigid body in space.
using ScenarioRobot = std::variant<collision::Robot2D, collision::Body3D>;

/// The robot as used with `system`: a rigid planar robot on a system whose configuration has only
/// 2 coordinates (Integrators of dim 2: a point mass) becomes a translating one, since there is no
/// heading to turn it by; every other robot is returned as given.
inline ScenarioRobot fit_robot(const ScenarioSystem& system, ScenarioRobot robot) {
  auto* planar = std::get_if<collision::Robot2D>(&robot);
  if (!planar || planar->linkage() != collision::Linkage::rigid) return robot;
  const auto config_dim = std::visit(
      [](const auto& s) {
        using State = typename std::decay_t<decltype(s)>::State;
        return s.configuration(zero_vector<State>(s.state_dim())).size();
      },
      system);
  if (config_dim == 2) return collision::Robot2D::translating(planar->body(0));
  return robot;
}

/// A planning problem (Formulation 14.1).
struct Scenario {
  std::string name;         ///< short identifier ("bug_trap")
  std::string description;  ///< one paragraph for people
  ScenarioSystem system;
  ScenarioWorld world;
  ScenarioRobot robot;
  Eigen::VectorXd start;  ///< x_I
  Goal goal;              ///< X_G
  collision::StateBounds bounds;
  std::optional<double> time_limit;   ///< seconds of planning time suggested for the problem
  double collision_tolerance = 0.01;  ///< segment checking tolerance (collision/segment.hpp), a length in W

  /// Checks the cross-field rules: dimensions of start, goal and bounds equal the system's state
  /// dimension; start finite, inside the bounds, and collision-free; the robot kind matches the
  /// world (planar robot in a 2-D world, Body3D in a 3-D world with a RigidBody3D); the robot
  /// reads no more configuration coordinates than the system has. Throws ScenarioError with
  /// `file` as the file part. Called by load and save.
  void validate(const std::string& file = "<scenario>") const;

  /// The number of state coordinates.
  int state_dim() const {
    return std::visit([](const auto& s) { return s.state_dim(); }, system);
  }
  /// True for a world of dimension 2.
  bool planar() const { return world.index() == 0; }
};

/// Reads and validates a scenario file. Relative mesh paths in it are resolved against the
/// file's directory.
Scenario load_scenario(const std::filesystem::path& path);
/// Parses scenario JSON text; `source` names it in errors, `base_directory` resolves mesh paths.
Scenario parse_scenario(std::string_view text, const std::string& source = "<string>",
                        const std::filesystem::path& base_directory = {});
/// The scenario as JSON text (format version 1, indented). Generated obstacles (random_circles)
/// are written out as the circles they produced; meshes as inline vertices and triangles.
std::string scenario_to_json(const Scenario& scenario);
/// Writes scenario_to_json to `path` (validating first; errors name the path).
void save_scenario(const Scenario& scenario, const std::filesystem::path& path);

/// The folder of the built-in scenarios: $KINOPLAN_DATA/scenarios when that variable is set,
/// else the source tree's data/scenarios when it exists, else the installed share/kinoplan/scenarios.
std::filesystem::path builtin_scenario_directory();
/// Names of the built-in scenarios (file names without ".json"), sorted.
std::vector<std::string> builtin_scenario_names();
/// Loads a built-in scenario by name; throws kinoplan::invalid_argument listing the names if unknown.
Scenario builtin_scenario(const std::string& name);

/// Calls f(system, checker) with the concrete system type held by `system` and the validity
/// checker that fits it: PlanarValidityChecker<S> over a 2-D world and a Robot2D,
/// SpatialValidityChecker<S> over a 3-D world and a Body3D (RigidBody3D only). Integrators of
/// order 2 in dimension 2 (the point mass in the plane) are passed as the fixed-size
/// IntegratorChain<2, 2>. A rigid Robot2D on a
/// system whose configuration has only 2 coordinates (Integrators of dim 2: a point mass) is used as
/// a translating one. The checker refers to the world, which must outlive it; f may copy it.
/// Throws kinoplan::invalid_argument (naming `where`) for a combination that does not fit.
/// Planners are instantiated once per system type this way.
template <class F>
decltype(auto) visit_checker(const ScenarioSystem& system, const ScenarioWorld& world, const ScenarioRobot& robot,
                             double tolerance, std::optional<collision::StateBounds> bounds,
                             std::vector<std::function<double(const Eigen::VectorXd&)>> phase_constraints, F&& f,
                             const char* where = "visit_checker") {
  return std::visit(
      [&](const auto& sys) -> decltype(auto) {
        using S = std::decay_t<decltype(sys)>;
        using State = typename S::State;
        std::vector<std::function<double(const State&)>> constraints;
        for (auto& h : phase_constraints)
          constraints.emplace_back([h](const State& x) { return h(Eigen::VectorXd(x)); });
        if constexpr (std::is_same_v<S, systems::RigidBody3D>) {
          if (world.index() != 1 || robot.index() != 1)
            check::fail(where, "RigidBody3D needs a 3-D world and a 3-D robot body");
          const collision::SpatialValidityChecker<S> checker(*std::get<1>(world), std::get<collision::Body3D>(robot),
                                                             sys, tolerance, std::move(bounds), std::move(constraints));
          return f(sys, checker);
        } else {
          if (world.index() != 0 || robot.index() != 0)
            check::fail(where, "system " + system_type_name(system) + " needs a 2-D world and a planar robot");
          collision::Robot2D planar = std::get<collision::Robot2D>(fit_robot(system, robot));
          const auto config_dim = sys.configuration(zero_vector<State>(sys.state_dim())).size();
          if (config_dim < planar.configuration_dim())
            check::fail(where, "the robot reads " + std::to_string(planar.configuration_dim()) +
                                   " configuration coordinates, but " + system_type_name(system) + " has " +
                                   std::to_string(config_dim));
          if constexpr (std::is_same_v<S, systems::IntegratorChain<>>) {
            // The point mass in the plane (order 2, dimension 2) is common enough to get its
            // fixed-size type: no heap vectors in the planners' integration loops.
            if (sys.order() == 2 && sys.dim() == 2) {
              using PointMass = systems::IntegratorChain<2, 2>;
              const PointMass point_mass(2, 2, sys.action_set().upper()(0));
              std::vector<std::function<double(const PointMass::State&)>> fixed_constraints;
              for (auto& h : constraints)
                fixed_constraints.emplace_back([h](const PointMass::State& x) { return h(State(x)); });
              const collision::PlanarValidityChecker<PointMass> checker(*std::get<0>(world), std::move(planar),
                                                                        point_mass, tolerance, std::move(bounds),
                                                                        std::move(fixed_constraints));
              return f(point_mass, checker);
            }
          }
          const collision::PlanarValidityChecker<S> checker(*std::get<0>(world), std::move(planar), sys, tolerance,
                                                            std::move(bounds), std::move(constraints));
          return f(sys, checker);
        }
      },
      system);
}

/// visit_checker for a scenario: its system, world, robot, collision tolerance and bounds.
template <class F>
decltype(auto) visit_checker(const Scenario& scenario, F&& f,
                             std::vector<std::function<double(const Eigen::VectorXd&)>> phase_constraints = {}) {
  return visit_checker(scenario.system, scenario.world, scenario.robot, scenario.collision_tolerance, scenario.bounds,
                       std::move(phase_constraints), std::forward<F>(f), "visit_checker");
}

}  // namespace kinoplan::io
