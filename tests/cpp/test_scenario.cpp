// Scenario files: every built-in loads with a valid start and a goal region holding a valid state;
// malformed files give one clear error each (file, field, reason); save/load round trips; seeded
// generators are deterministic.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <kinoplan/io/scenario.hpp>

using namespace kinoplan;
using io::Scenario;

namespace {

std::filesystem::path temp_dir() {
  auto dir = std::filesystem::temp_directory_path() / "kinoplan_scenario_tests";
  std::filesystem::create_directories(dir);
  return dir;
}

/// A small valid scenario (a unicycle between two boxes) as text, with `replace` applied: each
/// pair (from, to) substitutes the first occurrence of `from`.
std::string base_text(const std::vector<std::pair<std::string, std::string>>& replace = {}) {
  std::string text = R"({
  "format": "kinoplan-scenario", "version": 1, "name": "two_boxes",
  "system": {"type": "Unicycle", "parameters": {"max_speed": 1.0, "max_turn_rate": 1.0}},
  "robot": {"type": "rigid", "body": {"type": "circle", "radius": 0.5}},
  "world": {"dimension": 2, "obstacles": [
    {"type": "box", "center": [5, 2], "size": [1, 4]},
    {"type": "polygon", "vertices": [[8, 6], [10, 6], [10, 8], [9, 7.5], [8, 8]]}]},
  "start": [1, 1, 0],
  "goal": {"center": [9, 1, 0], "tolerance": [0.5, 0.5, "inf"]},
  "bounds": {"lower": [0, 0, -3.2], "upper": [10, 10, 3.2]},
  "time_limit": 2
})";
  for (const auto& [from, to] : replace) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  return text;
}

/// Parses and returns the ScenarioError (fails the test if none is thrown).
io::ScenarioError parse_error(const std::string& text, const std::string& source = "bad.json") {
  try {
    (void)io::parse_scenario(text, source);
  } catch (const io::ScenarioError& e) {
    return e;
  }
  FAIL("no ScenarioError for:\n" << text);
  throw;  // unreachable
}

}  // namespace

TEST_CASE("the base scenario parses into the objects it describes") {
  const Scenario s = io::parse_scenario(base_text(), "base.json");
  CHECK(s.name == "two_boxes");
  CHECK(io::system_type_name(s.system) == "Unicycle");
  REQUIRE(s.planar());
  const auto& world = *std::get<0>(s.world);
  REQUIRE(world.size() == 2);
  CHECK(std::holds_alternative<collision::OrientedBox>(world.obstacles()[0]));
  CHECK(std::holds_alternative<collision::Polygon>(world.obstacles()[1]));
  CHECK(s.start.isApprox(Eigen::Vector3d(1, 1, 0)));
  CHECK(s.time_limit.value() == 2.0);
  CHECK(s.collision_tolerance == 0.01);
  // The goal box leaves theta free ("inf") and compares the rest per coordinate.
  CHECK(s.goal.contains(Eigen::Vector3d(9.4, 0.6, 3.0)));
  CHECK_FALSE(s.goal.contains(Eigen::Vector3d(9.6, 1.0, 0.0)));
  CHECK(std::isinf(s.bounds.upper(0)) == false);
}

TEST_CASE("every built-in scenario loads, its start is valid and its goal centre is a valid state") {
  const auto names = io::builtin_scenario_names();
  // The library of issue 5: ten scenarios (the trailer variant of parallel parking counted).
  REQUIRE(names.size() >= 10);
  for (const std::string name : {"empty", "bug_trap", "narrow_corridor", "parallel_parking", "parallel_parking_trailer",
                                 "forest", "maze", "point_mass_polygons", "spacecraft_boxes", "two_link_arm"}) {
    INFO(name);
    CHECK(std::find(names.begin(), names.end(), name) != names.end());
  }
  for (const auto& name : names) {
    INFO(name);
    const Scenario s = io::builtin_scenario(name);
    CHECK(s.name == name);
    io::visit_checker(s, [&](const auto&, const auto& checker) {
      using State = typename std::decay_t<decltype(checker)>::State;
      CHECK(checker.is_valid(State(s.start)));
      const State goal_state(s.goal.center());
      CHECK(s.goal.contains(goal_state));
      CHECK(checker.is_valid(goal_state));
      return 0;
    });
  }
}

TEST_CASE("save then load gives the same scenario") {
  for (const auto& name : io::builtin_scenario_names()) {
    INFO(name);
    const Scenario a = io::builtin_scenario(name);
    const auto path = temp_dir() / (name + ".json");
    io::save_scenario(a, path);
    const Scenario b = io::load_scenario(path);
    CHECK(b.system.index() == a.system.index());
    CHECK(b.start == a.start);
    CHECK(b.goal.center() == a.goal.center());
    CHECK(b.bounds.lower == a.bounds.lower);
    CHECK(b.bounds.upper == a.bounds.upper);
    CHECK(b.time_limit == a.time_limit);
    // The written text is a fixed point: writing the reloaded scenario gives the same file.
    CHECK(io::scenario_to_json(b) == io::scenario_to_json(a));
    const std::size_t obstacles = a.planar() ? std::get<0>(a.world)->size() : std::get<1>(a.world)->size();
    CHECK(obstacles == (b.planar() ? std::get<0>(b.world)->size() : std::get<1>(b.world)->size()));
  }
}

TEST_CASE("random circles are seeded, stay clear of keep_clear discs and lie in their region") {
  const std::string generator =
      R"({"type": "random_circles", "count": 40, "radius": [0.2, 0.6], "region": {"lower": [0, 0], "upper": [10, 10]},
          "seed": SEED, "keep_clear": [{"center": [1, 1], "radius": 1.0}]})";
  auto make = [&](const std::string& seed) {
    std::string g = generator;
    g.replace(g.find("SEED"), 4, seed);
    return io::parse_scenario(base_text({{R"({"type": "box", "center": [5, 2], "size": [1, 4]},)", g + ","}}));
  };
  const Scenario a = make("7"), b = make("7"), c = make("8");
  const auto& wa = std::get<0>(a.world)->obstacles();
  const auto& wb = std::get<0>(b.world)->obstacles();
  const auto& wc = std::get<0>(c.world)->obstacles();
  REQUIRE(wa.size() == 41);  // 40 circles and the polygon
  bool all_same_as_b = true, all_same_as_c = true;
  for (std::size_t i = 0; i < 40; ++i) {
    const auto& ca = std::get<collision::Circle>(wa[i]);
    const auto& cb = std::get<collision::Circle>(wb[i]);
    const auto& cc = std::get<collision::Circle>(wc[i]);
    all_same_as_b = all_same_as_b && ca.center() == cb.center() && ca.radius() == cb.radius();
    all_same_as_c = all_same_as_c && ca.center() == cc.center();
    CHECK((ca.center() - Eigen::Vector2d(1, 1)).norm() > ca.radius() + 1.0);
    CHECK(ca.radius() >= 0.2);
    CHECK(ca.radius() <= 0.6);
    CHECK((ca.center().array() >= 0.0).all());
    CHECK((ca.center().array() <= 10.0).all());
  }
  CHECK(all_same_as_b);
  CHECK_FALSE(all_same_as_c);
}

TEST_CASE("malformed scenario files give one clear error each") {
  struct Case {
    const char* what;
    std::vector<std::pair<std::string, std::string>> replace;
    std::string field;
    std::string reason_part;
  };
  const std::vector<Case> cases = {
      {"missing field", {{R"("start": [1, 1, 0],)", ""}}, "start", "missing required field"},
      {"wrong type", {{R"("time_limit": 2)", R"("time_limit": "soon")"}}, "time_limit", "must be a number"},
      {"unknown system", {{R"("type": "Unicycle")", R"("type": "Hovercraft")"}}, "system.type", "unknown system 'Hovercraft'"},
      {"non-numeric coordinate", {{R"("center": [5, 2])", R"("center": [5, "two"])"}}, "world.obstacles[0].center[1]",
       "must be a number"},
      {"self-intersecting polygon", {{R"([[8, 6], [10, 6], [10, 8], [9, 7.5], [8, 8]])", R"([[8, 6], [10, 8], [10, 6], [8, 8]])"}},
       "world.obstacles[1].vertices", "Polygon"},
      {"start in collision", {{R"("start": [1, 1, 0])", R"("start": [5, 2, 0])"}}, "start", "in collision"},
      {"start outside the bounds", {{R"("start": [1, 1, 0])", R"("start": [11, 1, 0])"}}, "start", "outside the bounds"},
      {"goal outside the bounds", {{R"("center": [9, 1, 0])", R"("center": [9, 12, 0])"}}, "goal.center",
       "outside the bounds"},
      {"unknown field", {{R"("time_limit": 2)", R"("time_limit": 2, "colour": "red")"}}, "colour", "unknown field"},
      {"unknown parameter", {{R"("max_turn_rate": 1.0)", R"("max_turn_rate": 1.0, "wheelbase": 2)"}},
       "system.parameters.wheelbase", "unknown field"},
      {"bad parameter value", {{R"("max_speed": 1.0)", R"("max_speed": -1.0)"}}, "system.parameters", "max_speed"},
      {"negative radius", {{R"("radius": 0.5)", R"("radius": -0.5)"}}, "robot.body.radius", "radius must be positive"},
      {"wrong dimension", {{R"("start": [1, 1, 0])", R"("start": [1, 1])"}}, "start", "must have 3 entries"},
      {"goal with both forms", {{R"("tolerance": [0.5, 0.5, "inf"])", R"("radius": 1, "tolerance": [0.5, 0.5, "inf"])"}},
       "goal", "exactly one"},
      {"unsupported version", {{R"("version": 1)", R"("version": 2)"}}, "version", "not supported"},
      {"wrong format", {{R"("kinoplan-scenario")", R"("ompl-problem")"}}, "format", "must be"},
      {"bounds inverted", {{R"("lower": [0, 0, -3.2])", R"("lower": [0, 20, -3.2])"}}, "bounds", "lower must not exceed upper"},
      {"3-D robot in a 2-D world", {{R"({"type": "rigid", "body": {"type": "circle", "radius": 0.5}})",
                                     R"({"type": "rigid_3d", "parts": [{"type": "sphere", "radius": 0.5}]})"}},
       "robot", "planar robot"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const io::ScenarioError e = parse_error(base_text(c.replace));
    CHECK(e.file() == "bad.json");
    CHECK(e.field() == c.field);
    CHECK_THAT(e.reason(), Catch::Contains(c.reason_part));
    CHECK_THAT(std::string(e.what()), Catch::StartsWith("bad.json: " + c.field));
  }
  // Invalid JSON names the line and column; a missing file names the file.
  const io::ScenarioError syntax = parse_error("{\"format\": \"kinoplan-scenario\",\n  \"version\": 1,,}");
  CHECK_THAT(syntax.reason(), Catch::Contains("line 2"));
  CHECK_THROWS_WITH(io::load_scenario(temp_dir() / "does_not_exist.json"), Catch::Contains("does_not_exist.json: cannot open"));
  CHECK_THROWS_WITH(io::builtin_scenario("nowhere"), Catch::Contains("bug_trap"));
}

TEST_CASE("a 3-D scenario with a mesh file resolves the path against the scenario's folder") {
  const auto dir = temp_dir() / "mesh_case";
  std::filesystem::create_directories(dir);
  {
    // A tetrahedron far from the start.
    std::ofstream obj(dir / "rock.obj");
    obj << "v 10 10 10\nv 12 10 10\nv 10 12 10\nv 10 10 12\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  }
  const Scenario s0 = io::builtin_scenario("spacecraft_boxes");
  std::string text = io::scenario_to_json(s0);
  const std::string marker = "\"obstacles\": [";
  const auto at = text.find(marker);
  REQUIRE(at != std::string::npos);
  text.insert(at + marker.size(), R"({"type": "mesh", "file": "rock.obj"},)");
  {
    std::ofstream out(dir / "with_mesh.json");
    out << text;
  }
  const Scenario s = io::load_scenario(dir / "with_mesh.json");
  REQUIRE_FALSE(s.planar());
  CHECK(std::get<1>(s.world)->size() == std::get<1>(s0.world)->size() + 1);
  CHECK(std::holds_alternative<collision::TriangleMesh>(std::get<1>(s.world)->obstacles()[0]));
  // A missing mesh file is an error of that field.
  std::string missing = text;
  missing.replace(missing.find("rock.obj"), 8, "gone.obj");
  try {
    (void)io::parse_scenario(missing, "m.json", dir);
    FAIL("no error");
  } catch (const io::ScenarioError& e) {
    CHECK(e.field() == "world.obstacles[0].file");
    CHECK_THAT(e.reason(), Catch::Contains("gone.obj"));
  }
}
