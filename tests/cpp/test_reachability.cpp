// The reachability tree and graph of Section 14.2.2 (planners/reachability.hpp), checked against
// Example 14.4 and against exact arithmetic: with quarter turns of radius 1 and straight moves of
// length pi / 2, every reachable state is (a pi / 2 + b, heading h pi / 2) with integer vectors
// a, b and h in {0, 1, 2, 3}; pi being irrational, two states coincide exactly when their integer
// tuples do, so the reachability graph's vertex count is a count of distinct integer tuples.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "kinoplan/planners/reachability.hpp"
#include "kinoplan/systems/wheeled.hpp"

using kinoplan::planners::reachability_graph;
using kinoplan::systems::CarSpeeds;
using kinoplan::systems::SimpleCar;
using kinoplan::systems::SimpleCarParameters;
using Catch::Matchers::Contains;

namespace {

constexpr double quarter = std::numbers::pi / 2.0;

// The Dubins car of Example 14.4: unit speed, turning radius L / tan(phi_max) = 1, so holding a
// hard turn for Delta t = pi / 2 rotates it by a quarter turn.
SimpleCar dubins_car() {
  SimpleCarParameters p;
  p.wheelbase = 1.0;
  p.max_steer = std::numbers::pi / 4.0;
  p.max_speed = 1.0;
  p.speeds = CarSpeeds::dubins;
  return SimpleCar(p);
}

// U_d of Example 14.4: straight, right turn, left turn (theta' = (s / L) tan(phi)).
std::vector<SimpleCar::Action> dubins_actions() {
  return {SimpleCar::Action(1.0, 0.0), SimpleCar::Action(1.0, -std::numbers::pi / 4.0),
          SimpleCar::Action(1.0, std::numbers::pi / 4.0)};
}

// A state in exact form: position a pi / 2 + b, heading h pi / 2.
struct ExactState {
  std::array<int, 2> a{0, 0}, b{0, 0};
  int h = 0;
  auto operator<=>(const ExactState&) const = default;
};

const std::array<std::array<int, 2>, 4> unit = {{{1, 0}, {0, 1}, {-1, 0}, {0, -1}}};

// Action 0 moves pi / 2 along the heading; a quarter turn of radius 1 to the right (1) or left
// (2) moves by e_h + e_(h -+ 1) and turns by -+ pi / 2.
ExactState apply(ExactState s, int action) {
  const auto& e = unit[static_cast<std::size_t>(s.h)];
  if (action == 0) {
    s.a[0] += e[0];
    s.a[1] += e[1];
    return s;
  }
  const int turned = action == 1 ? (s.h + 3) % 4 : (s.h + 1) % 4;
  const auto& f = unit[static_cast<std::size_t>(turned)];
  s.b[0] += e[0] + f[0];
  s.b[1] += e[1] + f[1];
  s.h = turned;
  return s;
}

Eigen::Vector3d to_state(const ExactState& s) {
  return {s.a[0] * quarter + s.b[0], s.a[1] * quarter + s.b[1], std::remainder(s.h * quarter, 2.0 * std::numbers::pi)};
}

double heading_gap(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * std::numbers::pi)); }

}  // namespace

TEST_CASE("Example 14.4: the Dubins car's reachability tree has 3^k new vertices per stage and 121 after four",
          "[reachability]") {
  const SimpleCar car = dubins_car();
  const auto tree = reachability_graph(car, Eigen::Vector3d::Zero(), dubins_actions(), quarter, 4, quarter / 200.0);
  REQUIRE(tree.stages() == 4);
  int power = 1;
  for (int k = 0; k <= 4; ++k, power *= 3) CHECK(tree.new_vertices(k) == power);
  CHECK(tree.vertices.size() == 121u);  // 81 + 27 + 9 + 3 + 1

  // Every vertex is where its action sequence leads in exact arithmetic.
  std::vector<ExactState> exact(tree.vertices.size());
  for (std::size_t v = 1; v < tree.vertices.size(); ++v) {
    const auto& vertex = tree.vertices[v];
    REQUIRE(vertex.parent >= 0);
    REQUIRE(vertex.stage == tree.vertices[static_cast<std::size_t>(vertex.parent)].stage + 1);
    exact[v] = apply(exact[static_cast<std::size_t>(vertex.parent)], vertex.action);
    const Eigen::Vector3d want = to_state(exact[v]);
    INFO("vertex " << v << " at stage " << vertex.stage);
    CHECK((vertex.state.head<2>() - want.head<2>()).norm() < 1e-8);
    CHECK(heading_gap(vertex.state(2), want(2)) < 1e-9);
  }
}

TEST_CASE("the reachability graph keeps one vertex per state: the distinct exact states, stage by stage",
          "[reachability]") {
  const SimpleCar car = dubins_car();
  const int stages = 6;
  const auto graph = reachability_graph(car, Eigen::Vector3d::Zero(), dubins_actions(), quarter, stages,
                                        quarter / 200.0, 1e-6);
  // Breadth-first over exact states, a state counted at the first stage it is reached.
  std::set<ExactState> seen{ExactState{}};
  std::vector<ExactState> frontier{ExactState{}};
  std::vector<int> fresh{1};
  for (int k = 1; k <= stages; ++k) {
    std::vector<ExactState> next;
    for (const ExactState& s : frontier)
      for (int action = 0; action < 3; ++action) {
        const ExactState t = apply(s, action);
        if (seen.insert(t).second) next.push_back(t);
      }
    fresh.push_back(static_cast<int>(next.size()));
    frontier = std::move(next);
  }
  REQUIRE(graph.stages() == stages);
  for (int k = 0; k <= stages; ++k) {
    INFO("stage " << k);
    CHECK(graph.new_vertices(k) == fresh[static_cast<std::size_t>(k)]);
  }
  CHECK(graph.vertices.size() == seen.size());
  // Different action sequences meet from stage 3 on (25 new states there, not 27).
  CHECK(fresh[3] < 27);
  // The vertices are exactly the distinct exact states.
  for (const ExactState& s : seen) {
    const Eigen::Vector3d want = to_state(s);
    int matches = 0;
    for (const auto& v : graph.vertices)
      if ((v.state.head<2>() - want.head<2>()).norm() < 1e-6 && heading_gap(v.state(2), want(2)) < 1e-6) ++matches;
    CHECK(matches == 1);
  }
}

TEST_CASE("reachability_graph rejects bad input", "[reachability][errors]") {
  const SimpleCar car = dubins_car();
  const auto actions = dubins_actions();
  const Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  CHECK_THROWS_WITH(reachability_graph(car, x0, {}, 1.0, 2, 0.1), Contains("U_d is empty"));
  CHECK_THROWS_WITH(reachability_graph(car, x0, actions, 0.0, 2, 0.1), Contains("dt must be positive"));
  CHECK_THROWS_WITH(reachability_graph(car, x0, actions, -1.0, 2, 0.1), Contains("dt must be positive"));
  CHECK_THROWS_WITH(reachability_graph(car, x0, actions, 1.0, 2, std::nan("")), Contains("step must be positive"));
  CHECK_THROWS_WITH(reachability_graph(car, x0, actions, 1.0, -1, 0.1), Contains("stages must be >= 0"));
  CHECK_THROWS_WITH(reachability_graph(car, x0, actions, 1.0, 2, 0.1, -1.0), Contains("merge_radius"));
  CHECK_THROWS_WITH(reachability_graph(car, Eigen::Vector3d(0.0, std::nan(""), 0.0), actions, 1.0, 2, 0.1),
                    Contains("x_initial must be finite"));
  CHECK_THROWS_WITH(reachability_graph(car, x0, actions, 1.0, 20, 0.1), Contains("max_vertices"));
}
