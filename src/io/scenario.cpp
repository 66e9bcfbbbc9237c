// Scenario files (format "kinoplan-scenario", version 1): JSON parsing with a field path for every
// error, writing, and the built-in scenario folder. scenario.hpp documents the contract; the schema
// is data/scenarios/schema.json.
#include "kinoplan/io/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinoplan/core/topology.hpp"

#ifndef KINOPLAN_SOURCE_DATA_DIR
#define KINOPLAN_SOURCE_DATA_DIR ""
#endif
#ifndef KINOPLAN_INSTALL_DATA_DIR
#define KINOPLAN_INSTALL_DATA_DIR ""
#endif

namespace kinoplan::io {

namespace {

using json = nlohmann::ordered_json;
using collision::Body3D;
using collision::Box3;
using collision::Circle;
using collision::Cylinder;
using collision::Footprint;
using collision::OrientedBox;
using collision::Polygon;
using collision::Robot2D;
using collision::Shape2D;
using collision::Shape3D;
using collision::Sphere;
using collision::TriangleMesh;

constexpr const char* kFormat = "kinoplan-scenario";
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string describe_type(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

// ---------------------------------------------------------------------------------------------
// Reading: a JSON value with the path that leads to it, so that every error can name its field.
// ---------------------------------------------------------------------------------------------

class Field {
public:
  Field(const json& value, std::string path, const std::string& file) : value_(&value), path_(std::move(path)), file_(&file) {}

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  const json& raw() const { return *value_; }

  [[noreturn]] void fail(const std::string& reason) const { throw ScenarioError(*file_, path_, reason); }

  /// Runs `make` and re-throws a kinoplan::invalid_argument it raises as an error of this field.
  template <class Make>
  auto rethrow(Make&& make) const -> decltype(make()) {
    try {
      return make();
    } catch (const ScenarioError&) {
      throw;
    } catch (const invalid_argument& e) {
      fail(e.what());
    }
  }

  bool is_object() const { return value_->is_object(); }
  bool is_array() const { return value_->is_array(); }
  bool is_string() const { return value_->is_string(); }

  /// An object whose keys are all among `allowed` (unknown fields are errors).
  const Field& object(std::initializer_list<const char*> allowed) const {
    if (!value_->is_object()) fail("must be an object, got " + describe_type(*value_));
    for (const auto& item : value_->items()) {
      bool known = false;
      for (const char* key : allowed) known = known || item.key() == key;
      if (!known) {
        std::string list;
        for (const char* key : allowed) list += (list.empty() ? "" : ", ") + std::string(key);
        Field(item.value(), child_path(item.key()), *file_).fail("unknown field (expected one of: " + list + ")");
      }
    }
    return *this;
  }

  bool has(const char* key) const { return value_->is_object() && value_->contains(key); }

  Field at(const char* key) const {
    if (!has(key)) Field(*value_, child_path(key), *file_).fail("missing required field");
    return Field((*value_)[key], child_path(key), *file_);
  }

  std::optional<Field> find(const char* key) const {
    if (!has(key)) return std::nullopt;
    return Field((*value_)[key], child_path(key), *file_);
  }

  std::vector<Field> array(std::size_t min_size = 0) const {
    if (!value_->is_array()) fail("must be an array, got " + describe_type(*value_));
    if (value_->size() < min_size)
      fail("must have at least " + std::to_string(min_size) + " entries, got " + std::to_string(value_->size()));
    std::vector<Field> out;
    for (std::size_t i = 0; i < value_->size(); ++i)
      out.emplace_back((*value_)[i], path_ + "[" + std::to_string(i) + "]", *file_);
    return out;
  }

  /// A finite number; with allow_infinite, also the strings "inf", "+inf", "-inf".
  double number(bool allow_infinite = false) const {
    if (value_->is_number()) {
      const double v = value_->get<double>();
      if (!std::isfinite(v)) fail("must be finite");
      return v;
    }
    if (allow_infinite && value_->is_string()) {
      const auto& s = value_->get_ref<const std::string&>();
      if (s == "inf" || s == "+inf") return kInf;
      if (s == "-inf") return -kInf;
      fail("must be a number or \"inf\" / \"-inf\", got the string \"" + s + "\"");
    }
    fail(std::string("must be a number") + (allow_infinite ? " (or \"inf\")" : "") + ", got " + describe_type(*value_));
  }

  double positive() const {
    const double v = number();
    if (!(v > 0.0)) fail("must be positive, got " + check::format_number(v));
    return v;
  }

  long long integer(long long lo, long long hi) const {
    if (!value_->is_number_integer() && !value_->is_number_unsigned()) {
      if (value_->is_number_float()) {
        const double v = value_->get<double>();
        if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15) return check_range(static_cast<long long>(v), lo, hi);
      }
      fail("must be an integer, got " + describe_type(*value_));
    }
    if (value_->is_number_unsigned() && value_->get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail("must be at most " + std::to_string(hi));
    return check_range(value_->get<long long>(), lo, hi);
  }

  std::string string() const {
    if (!value_->is_string()) fail("must be a string, got " + describe_type(*value_));
    return value_->get<std::string>();
  }

  bool boolean() const {
    if (!value_->is_boolean()) fail("must be true or false, got " + describe_type(*value_));
    return value_->get<bool>();
  }

  /// A list of numbers of the given size (any size when size < 0).
  Eigen::VectorXd vector(int size = -1, bool allow_infinite = false) const {
    if (!value_->is_array()) fail("must be an array of numbers, got " + describe_type(*value_));
    if (size >= 0 && value_->size() != static_cast<std::size_t>(size))
      fail("must have " + std::to_string(size) + " entries, got " + std::to_string(value_->size()));
    const auto entries = array();
    Eigen::VectorXd out(static_cast<Eigen::Index>(entries.size()));
    for (std::size_t i = 0; i < entries.size(); ++i) out(static_cast<Eigen::Index>(i)) = entries[i].number(allow_infinite);
    return out;
  }

  std::vector<double> numbers() const {
    const Eigen::VectorXd v = vector();
    return {v.data(), v.data() + v.size()};
  }

  Eigen::Vector2d vec2() const { return vector(2); }
  Eigen::Vector3d vec3() const { return vector(3); }

  /// A 3 x 3 matrix as three rows of three numbers.
  Eigen::Matrix3d matrix3() const {
    const auto rows = array();
    if (rows.size() != 3) fail("must be 3 rows of 3 numbers, got " + std::to_string(rows.size()) + " rows");
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) m.row(r) = rows[static_cast<std::size_t>(r)].vec3().transpose();
    return m;
  }

private:
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  long long check_range(long long v, long long lo, long long hi) const {
    if (v < lo || v > hi) fail("must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    return v;
  }

  const json* value_;
  std::string path_;
  const std::string* file_;
};

// ---------------------------------------------------------------------------------------------
// Writing helpers
// ---------------------------------------------------------------------------------------------

json number_json(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) throw invalid_argument("save_scenario: NaN cannot be written");
  return v > 0 ? "inf" : "-inf";
}

template <class Vector>
json vector_json(const Vector& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(number_json(v(i)));
  return out;
}

json numbers_json(const std::vector<double>& v) {
  json out = json::array();
  for (double d : v) out.push_back(number_json(d));
  return out;
}

json matrix3_json(const Eigen::Matrix3d& m) {
  json out = json::array();
  for (int r = 0; r < 3; ++r) out.push_back(vector_json(Eigen::Vector3d(m.row(r).transpose())));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Systems
// ---------------------------------------------------------------------------------------------

const std::vector<std::string> kSystemTypes = {"Unicycle",  "SimpleCar",   "DifferentialDrive", "TrailerCar",
                                               "Integrators", "RigidBody3D", "TwoLinkArm",        "PlanarArm",
                                               "SecondOrderCar"};

double get_or(const std::optional<Field>& f, double fallback, bool allow_infinite = false) {
  return f ? f->number(allow_infinite) : fallback;
}

/// The parameters of a system's parameter struct P, named as in the Python constructors: one
/// table per system serves reading (defaults from P{}) and writing. `HasLists` says whether P has
/// list parameters (std::vector<double> members): without them the list code is not instantiated
/// (GCC 12 warns falsely, -Warray-bounds, about a vector assigned through a member pointer into a
/// struct that has no vector).
template <class P, bool HasLists = false>
struct ParameterTable {
  struct Number {
    const char* name;
    double P::*member;
    bool infinite_allowed = false;
  };
  struct List {
    const char* name;
    std::vector<double> P::*member;
    bool required = false;
  };
  std::vector<Number> numbers;
  std::vector<List> lists;
  std::vector<const char*> others;  // read and written by the caller (strings, matrices, ...)

  /// The object's keys must be among the table's (unknown parameters are errors).
  void check_keys(const Field& p) const {
    if (!p.is_object()) p.fail("must be an object, got " + describe_type(p.raw()));
    for (const auto& item : p.raw().items()) {
      bool known = false;
      for (const auto& n : numbers) known = known || item.key() == n.name;
      for (const auto& l : lists) known = known || item.key() == l.name;
      for (const char* o : others) known = known || item.key() == o;
      if (!known) {
        std::string list;
        for (const auto& n : numbers) list += (list.empty() ? "" : ", ") + std::string(n.name);
        for (const auto& l : lists) list += (list.empty() ? "" : ", ") + std::string(l.name);
        for (const char* o : others) list += (list.empty() ? "" : ", ") + std::string(o);
        p.find(item.key().c_str())->fail("unknown field (expected one of: " + list + ")");
      }
    }
  }

  P read(const Field& p) const {
    check_keys(p);
    P q;
    for (const auto& n : numbers) q.*n.member = get_or(p.find(n.name), q.*n.member, n.infinite_allowed);
    if constexpr (HasLists)
      for (const auto& l : lists)
        if (l.required || p.has(l.name)) q.*l.member = p.at(l.name).numbers();
    return q;
  }

  void write(json& out, const P& q) const {
    for (const auto& n : numbers) out[n.name] = number_json(q.*n.member);
    if constexpr (HasLists)
      for (const auto& l : lists) out[l.name] = numbers_json(q.*l.member);
  }
};

const ParameterTable<systems::UnicycleParameters> kUnicycleTable{
    {{"max_speed", &systems::UnicycleParameters::max_speed}, {"max_turn_rate", &systems::UnicycleParameters::max_turn_rate}},
    {},
    {}};
const ParameterTable<systems::SimpleCarParameters> kSimpleCarTable{
    {{"wheelbase", &systems::SimpleCarParameters::wheelbase},
     {"max_steer", &systems::SimpleCarParameters::max_steer},
     {"max_speed", &systems::SimpleCarParameters::max_speed}},
    {},
    {"speeds"}};
const ParameterTable<systems::DifferentialDriveParameters> kDriveTable{
    {{"wheel_radius", &systems::DifferentialDriveParameters::wheel_radius},
     {"axle_length", &systems::DifferentialDriveParameters::axle_length},
     {"max_wheel_speed", &systems::DifferentialDriveParameters::max_wheel_speed}},
    {},
    {"form"}};
const ParameterTable<systems::TrailerCarParameters, true> kTrailerTable{
    {{"wheelbase", &systems::TrailerCarParameters::wheelbase},
     {"max_steer", &systems::TrailerCarParameters::max_steer},
     {"max_speed", &systems::TrailerCarParameters::max_speed}},
    {{"hitch_lengths", &systems::TrailerCarParameters::hitch_lengths}},
    {}};
const ParameterTable<systems::RigidBody3DParameters> kRigidBodyTable{
    {{"mass", &systems::RigidBody3DParameters::mass}}, {}, {"inertia", "thrusters", "bidirectional"}};
const ParameterTable<systems::TwoLinkArmParameters> kTwoLinkTable{
    {{"d1", &systems::TwoLinkArmParameters::d1},
     {"l1", &systems::TwoLinkArmParameters::l1},
     {"l2", &systems::TwoLinkArmParameters::l2},
     {"m1", &systems::TwoLinkArmParameters::m1},
     {"m2", &systems::TwoLinkArmParameters::m2},
     {"I1", &systems::TwoLinkArmParameters::I1},
     {"I2", &systems::TwoLinkArmParameters::I2},
     {"gravity", &systems::TwoLinkArmParameters::gravity},
     {"max_torque", &systems::TwoLinkArmParameters::max_torque, true}},
    {},
    {}};
const ParameterTable<systems::PlanarArmParameters, true> kPlanarArmTable{
    {{"gravity", &systems::PlanarArmParameters::gravity}, {"max_torque", &systems::PlanarArmParameters::max_torque, true}},
    {{"link_lengths", &systems::PlanarArmParameters::link_lengths, true},
     {"com_distances", &systems::PlanarArmParameters::com_distances, true},
     {"masses", &systems::PlanarArmParameters::masses, true},
     {"inertias", &systems::PlanarArmParameters::inertias, true}},
    {}};

const ParameterTable<systems::SecondOrderCarParameters> kSecondOrderCarTable{
    {{"wheelbase", &systems::SecondOrderCarParameters::wheelbase},
     {"max_steer", &systems::SecondOrderCarParameters::max_steer},
     {"max_speed", &systems::SecondOrderCarParameters::max_speed},
     {"max_acceleration", &systems::SecondOrderCarParameters::max_acceleration},
     {"max_steer_rate", &systems::SecondOrderCarParameters::max_steer_rate}},
    {},
    {}};

systems::Thruster parse_thruster(const Field& f) {
  f.object({"position", "direction", "max_force"});
  systems::Thruster t;
  t.position = f.at("position").vec3();
  t.direction = f.at("direction").vec3();
  if (const auto m = f.find("max_force")) t.max_force = m->number();
  return t;
}

ScenarioSystem parse_system(const Field& f) {
  f.object({"type", "parameters"});
  const Field type_field = f.at("type");
  const std::string type = type_field.string();
  static const json empty = json::object();
  const Field p = f.find("parameters").value_or(Field(empty, f.path() + ".parameters", f.file()));
  auto make = [&](auto&& build) { return p.rethrow([&]() -> ScenarioSystem { return build(); }); };
  if (type == "Unicycle") {
    const auto q = kUnicycleTable.read(p);
    return make([&] { return systems::Unicycle(q); });
  }
  if (type == "SimpleCar") {
    auto q = kSimpleCarTable.read(p);
    if (const auto s = p.find("speeds")) {
      const std::string name = s->string();
      q.speeds = s->rethrow([&] { return systems::car_speeds(name); });
    }
    return make([&] { return systems::SimpleCar(q); });
  }
  if (type == "DifferentialDrive") {
    auto q = kDriveTable.read(p);
    if (const auto s = p.find("form")) {
      const std::string name = s->string();
      q.form = s->rethrow([&] { return systems::drive_form(name); });
    }
    return make([&] { return systems::DifferentialDrive(q); });
  }
  if (type == "TrailerCar") {
    const auto q = kTrailerTable.read(p);
    return make([&] { return systems::TrailerCar(q); });
  }
  if (type == "Integrators") {
    p.object({"order", "dim", "u_max"});
    const int order = static_cast<int>(p.at("order").integer(1, 8));
    const int dim = p.has("dim") ? static_cast<int>(p.at("dim").integer(1, 16)) : 1;
    const double u_max = get_or(p.find("u_max"), 1.0, true);
    return make([&] { return systems::IntegratorChain<>(order, dim, u_max); });
  }
  if (type == "RigidBody3D") {
    auto q = kRigidBodyTable.read(p);
    if (const auto i = p.find("inertia")) {
      if (i->is_array() && i->raw().size() == 3 && !i->raw()[0].is_array())
        q.inertia = i->vec3().asDiagonal();
      else
        q.inertia = i->matrix3();
    }
    if (const auto t = p.find("thrusters"))
      for (const Field& item : t->array()) q.thrusters.push_back(parse_thruster(item));
    if (const auto b = p.find("bidirectional")) q.bidirectional = b->boolean();
    return make([&] { return systems::RigidBody3D(q); });
  }
  if (type == "TwoLinkArm") {
    const auto q = kTwoLinkTable.read(p);
    return make([&] { return systems::TwoLinkArm(q); });
  }
  if (type == "PlanarArm") {
    const auto q = kPlanarArmTable.read(p);
    return make([&] { return systems::PlanarArm(q); });
  }
  if (type == "SecondOrderCar") {
    const auto q = kSecondOrderCarTable.read(p);
    return make([&] { return systems::SecondOrderCar(q); });
  }
  std::string list;
  for (const auto& name : kSystemTypes) list += (list.empty() ? "" : ", ") + name;
  type_field.fail("unknown system '" + type + "' (known: " + list + ")");
}

json system_json(const ScenarioSystem& system) {
  json p = json::object();
  std::visit(
      [&](const auto& s) {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, systems::Unicycle>) {
          kUnicycleTable.write(p, s.parameters());
        } else if constexpr (std::is_same_v<S, systems::SimpleCar>) {
          kSimpleCarTable.write(p, s.parameters());
          p["speeds"] = systems::to_string(s.parameters().speeds);
        } else if constexpr (std::is_same_v<S, systems::DifferentialDrive>) {
          kDriveTable.write(p, s.parameters());
          p["form"] = s.parameters().form == systems::DriveForm::wheels ? "wheels" : "translate_rotate";
        } else if constexpr (std::is_same_v<S, systems::TrailerCar>) {
          kTrailerTable.write(p, s.parameters());
        } else if constexpr (std::is_same_v<S, systems::IntegratorChain<>>) {
          p["order"] = s.order();
          p["dim"] = s.dim();
          p["u_max"] = number_json(s.action_set().upper()(0));
        } else if constexpr (std::is_same_v<S, systems::RigidBody3D>) {
          const auto& q = s.parameters();
          kRigidBodyTable.write(p, q);
          p["inertia"] = matrix3_json(q.inertia);
          json thrusters = json::array();
          for (const auto& t : q.thrusters)
            thrusters.push_back({{"position", vector_json(t.position)},
                                 {"direction", vector_json(t.direction)},
                                 {"max_force", number_json(t.max_force)}});
          p["thrusters"] = thrusters;
          p["bidirectional"] = q.bidirectional;
        } else if constexpr (std::is_same_v<S, systems::TwoLinkArm>) {
          kTwoLinkTable.write(p, s.parameters());
        } else if constexpr (std::is_same_v<S, systems::SecondOrderCar>) {
          kSecondOrderCarTable.write(p, s.parameters());
        } else {
          static_assert(std::is_same_v<S, systems::PlanarArm>);
          kPlanarArmTable.write(p, s.parameters());
        }
      },
      system);
  return {{"type", system_type_name(system)}, {"parameters", p}};
}

// ---------------------------------------------------------------------------------------------
// Planar shapes
// ---------------------------------------------------------------------------------------------

std::vector<Eigen::Vector2d> parse_points2(const Field& f) {
  std::vector<Eigen::Vector2d> out;
  for (const Field& p : f.array()) out.push_back(p.vec2());
  return out;
}

Shape2D parse_shape2(const Field& f) {
  if (!f.is_object()) f.fail("must be an object, got " + describe_type(f.raw()));
  const std::string type = f.at("type").string();
  if (type == "circle") {
    f.object({"type", "center", "radius"});
    const Eigen::Vector2d c = f.has("center") ? f.at("center").vec2() : Eigen::Vector2d::Zero();
    const double r = f.at("radius").number();
    return f.at("radius").rethrow([&] { return Shape2D(Circle(c, r)); });
  }
  if (type == "box") {
    f.object({"type", "center", "size", "angle"});
    const Eigen::Vector2d c = f.has("center") ? f.at("center").vec2() : Eigen::Vector2d::Zero();
    const Eigen::Vector2d size = f.at("size").vec2();
    const double angle = f.has("angle") ? f.at("angle").number() : 0.0;
    return f.at("size").rethrow([&] { return Shape2D(OrientedBox(c, size, angle)); });
  }
  if (type == "polygon") {
    f.object({"type", "vertices"});
    auto vertices = parse_points2(f.at("vertices"));
    return f.at("vertices").rethrow([&] { return Shape2D(Polygon(std::move(vertices))); });
  }
  f.at("type").fail("unknown shape '" + type + "' (expected circle, box or polygon)");
}

json shape2_json(const Shape2D& shape) {
  return std::visit(
      [](const auto& s) -> json {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Circle>) {
          return {{"type", "circle"}, {"center", vector_json(s.center())}, {"radius", s.radius()}};
        } else if constexpr (std::is_same_v<T, OrientedBox>) {
          return {{"type", "box"}, {"center", vector_json(s.center())}, {"size", vector_json(s.size())}, {"angle", s.angle()}};
        } else {
          json vertices = json::array();
          for (const auto& v : s.vertices()) vertices.push_back(vector_json(v));
          return {{"type", "polygon"}, {"vertices", vertices}};
        }
      },
      shape);
}

Footprint footprint_of(const Shape2D& shape) {
  return std::visit([](const auto& s) { return Footprint(s); }, shape);
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny generator whose output is the same on every
/// platform, unlike the standard distributions, so a seeded forest is the same everywhere.
class SplitMix64 {
public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

private:
  std::uint64_t state_;
};

/// "random_circles": `count` discs with radii uniform in radius = [min, max] and centres uniform
/// in region, none overlapping a keep_clear disc (rejected and redrawn; at most 1000 draws per disc).
std::vector<Circle> random_circles(const Field& f) {
  f.object({"type", "count", "radius", "region", "seed", "keep_clear"});
  const auto count = static_cast<int>(f.at("count").integer(0, 100000));
  const Field radius_field = f.at("radius");
  const Eigen::Vector2d radius = radius_field.vec2();
  if (!(radius(0) > 0.0 && radius(0) <= radius(1))) radius_field.fail("must be [min, max] with 0 < min <= max");
  const Field region = f.at("region");
  region.object({"lower", "upper"});
  const Eigen::Vector2d lo = region.at("lower").vec2(), hi = region.at("upper").vec2();
  if (!(lo.array() < hi.array()).all()) region.fail("lower must be below upper in both coordinates");
  const auto seed = static_cast<std::uint64_t>(f.at("seed").integer(0, std::numeric_limits<long long>::max()));
  std::vector<Circle> clear;
  if (const auto k = f.find("keep_clear"))
    for (const Field& item : k->array()) {
      item.object({"center", "radius"});
      const Eigen::Vector2d c = item.at("center").vec2();
      const double r = item.at("radius").positive();
      clear.emplace_back(c, r);
    }
  SplitMix64 rng(seed);
  std::vector<Circle> out;
  long long draws = 0;
  while (static_cast<int>(out.size()) < count) {
    if (++draws > 1000LL * (count + 1))
      f.fail("could not place " + std::to_string(count) + " circles clear of keep_clear in 1000 draws each");
    const Eigen::Vector2d c(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()));
    const double r = rng.uniform(radius(0), radius(1));
    bool ok = true;
    for (const Circle& k : clear) ok = ok && (c - k.center()).norm() > r + k.radius();
    if (ok) out.emplace_back(c, r);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Spatial shapes
// ---------------------------------------------------------------------------------------------

Eigen::Matrix3d parse_rotation(const Field& f) {
  if (f.has("rotation") && f.has("quaternion")) f.fail("give either rotation or quaternion, not both");
  if (const auto r = f.find("rotation")) return r->matrix3();
  if (const auto q = f.find("quaternion")) {
    const Eigen::Vector4d h = q->vector(4);
    if (!(h.norm() > 1e-12)) q->fail("must be a non-zero quaternion (a, b, c, d), scalar first");
    return systems::RigidBody3D::rotation(h(0), h(1), h(2), h(3));
  }
  return Eigen::Matrix3d::Identity();
}

Shape3D parse_shape3(const Field& f, const std::filesystem::path& base) {
  if (!f.is_object()) f.fail("must be an object, got " + describe_type(f.raw()));
  const std::string type = f.at("type").string();
  if (type == "box") {
    f.object({"type", "center", "size", "rotation", "quaternion"});
    const Eigen::Vector3d c = f.has("center") ? f.at("center").vec3() : Eigen::Vector3d::Zero();
    const Eigen::Vector3d size = f.at("size").vec3();
    const Eigen::Matrix3d rot = parse_rotation(f);
    return f.rethrow([&] { return Shape3D(Box3(c, size, rot)); });
  }
  if (type == "sphere") {
    f.object({"type", "center", "radius"});
    const Eigen::Vector3d c = f.has("center") ? f.at("center").vec3() : Eigen::Vector3d::Zero();
    const double r = f.at("radius").number();
    return f.at("radius").rethrow([&] { return Shape3D(Sphere(c, r)); });
  }
  if (type == "cylinder") {
    f.object({"type", "center", "radius", "length", "rotation", "quaternion"});
    const Eigen::Vector3d c = f.has("center") ? f.at("center").vec3() : Eigen::Vector3d::Zero();
    const double r = f.at("radius").number(), length = f.at("length").number();
    const Eigen::Matrix3d rot = parse_rotation(f);
    return f.rethrow([&] { return Shape3D(Cylinder(c, r, length, rot)); });
  }
  if (type == "mesh") {
    f.object({"type", "file", "vertices", "triangles"});
    if (const auto file = f.find("file")) {
      if (f.has("vertices") || f.has("triangles")) f.fail("give either file or vertices and triangles, not both");
      std::filesystem::path path = file->string();
      if (path.is_relative() && !base.empty()) path = base / path;
      return file->rethrow([&] { return Shape3D(TriangleMesh::load(path.string())); });
    }
    std::vector<Eigen::Vector3d> vertices;
    for (const Field& v : f.at("vertices").array()) vertices.push_back(v.vec3());
    std::vector<std::array<int, 3>> triangles;
    for (const Field& t : f.at("triangles").array()) {
      const auto idx = t.array();
      if (idx.size() != 3) t.fail("must have 3 vertex indices, got " + std::to_string(idx.size()));
      triangles.push_back({static_cast<int>(idx[0].integer(0, 1LL << 30)), static_cast<int>(idx[1].integer(0, 1LL << 30)),
                           static_cast<int>(idx[2].integer(0, 1LL << 30))});
    }
    return f.rethrow([&] { return Shape3D(TriangleMesh(std::move(vertices), std::move(triangles))); });
  }
  f.at("type").fail("unknown shape '" + type + "' (expected box, sphere, cylinder or mesh)");
}

json shape3_json(const Shape3D& shape) {
  return std::visit(
      [](const auto& s) -> json {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box3>) {
          return {{"type", "box"}, {"center", vector_json(s.center())}, {"size", vector_json(s.size())},
                  {"rotation", matrix3_json(s.rotation())}};
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return {{"type", "sphere"}, {"center", vector_json(s.center())}, {"radius", s.radius()}};
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          return {{"type", "cylinder"}, {"center", vector_json(s.center())}, {"radius", s.radius()},
                  {"length", s.length()}, {"rotation", matrix3_json(s.rotation())}};
        } else {
          json vertices = json::array(), triangles = json::array();
          for (const auto& v : s.vertices()) vertices.push_back(vector_json(v));
          for (const auto& t : s.triangles()) triangles.push_back({t[0], t[1], t[2]});
          return {{"type", "mesh"}, {"vertices", vertices}, {"triangles", triangles}};
        }
      },
      shape);
}

// ---------------------------------------------------------------------------------------------
// World, robot, goal, bounds
// ---------------------------------------------------------------------------------------------

ScenarioWorld parse_world(const Field& f, const std::filesystem::path& base) {
  f.object({"dimension", "obstacles"});
  const int dimension = static_cast<int>(f.at("dimension").integer(2, 3));
  std::vector<Field> obstacles;
  if (const auto o = f.find("obstacles")) obstacles = o->array();
  if (dimension == 2) {
    auto world = std::make_shared<collision::World2D>();
    for (const Field& o : obstacles) {
      if (o.is_object() && o.has("type") && o.at("type").is_string() && o.at("type").string() == "random_circles") {
        for (const Circle& c : random_circles(o)) world->add_circle(c);
      } else {
        world->add(parse_shape2(o));
      }
    }
    return world;
  }
  auto world = std::make_shared<collision::World3D>();
  for (const Field& o : obstacles) world->add(parse_shape3(o, base));
  return world;
}

json world_json(const ScenarioWorld& world) {
  json obstacles = json::array();
  int dimension = 2;
  if (const auto* w2 = std::get_if<0>(&world)) {
    for (const auto& s : (*w2)->obstacles()) obstacles.push_back(shape2_json(s));
  } else {
    dimension = 3;
    for (const auto& s : std::get<1>(world)->obstacles()) obstacles.push_back(shape3_json(s));
  }
  return {{"dimension", dimension}, {"obstacles", obstacles}};
}

std::vector<Footprint> parse_bodies(const Field& f) {
  std::vector<Footprint> out;
  for (const Field& b : f.array(1)) {
    const Shape2D shape = parse_shape2(b);
    out.push_back(b.rethrow([&] { return footprint_of(shape); }));
  }
  return out;
}

/// The robot. "default" is the natural shape of the system (collision/robot2d.hpp's
/// default_robot, validity3d.hpp's default_body); the others give the shapes, and the kinematic
/// lengths (hitches, links) come from the system.
ScenarioRobot parse_robot(const Field& f, const ScenarioSystem& system, const std::filesystem::path& base) {
  if (!f.is_object()) f.fail("must be an object, got " + describe_type(f.raw()));
  const Field type_field = f.at("type");
  const std::string type = type_field.string();
  if (type == "default") {
    f.object({"type"});
    return f.rethrow([&]() -> ScenarioRobot {
      return std::visit(
          [&](const auto& s) -> ScenarioRobot {
            using S = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<S, systems::RigidBody3D>) {
              return collision::default_body(s);
            } else if constexpr (std::is_same_v<S, systems::IntegratorChain<>>) {
              f.fail("Integrators has no natural shape: give a \"translating\" robot with a body");
            } else {
              return collision::default_robot(s);
            }
          },
          system);
    });
  }
  if (type == "rigid") {
    f.object({"type", "body"});
    const Shape2D shape = parse_shape2(f.at("body"));
    return f.rethrow([&]() -> ScenarioRobot { return fit_robot(system, Robot2D::rigid(footprint_of(shape))); });
  }
  if (type == "translating") {
    f.object({"type", "body"});
    const Shape2D shape = parse_shape2(f.at("body"));
    return f.rethrow([&]() -> ScenarioRobot { return Robot2D::translating(footprint_of(shape)); });
  }
  if (type == "trailer_chain") {
    f.object({"type", "car", "trailers"});
    const auto* trailer_car = std::get_if<systems::TrailerCar>(&system);
    if (!trailer_car) type_field.fail("trailer_chain needs the system TrailerCar, got " + system_type_name(system));
    const Shape2D car = parse_shape2(f.at("car"));
    auto trailers = parse_bodies(f.at("trailers"));
    return f.rethrow([&]() -> ScenarioRobot {
      return Robot2D::trailer_chain(footprint_of(car), std::move(trailers), trailer_car->parameters().hitch_lengths);
    });
  }
  if (type == "planar_arm") {
    f.object({"type", "links", "base", "base_angle"});
    std::vector<double> lengths;
    if (const auto* two = std::get_if<systems::TwoLinkArm>(&system)) {
      // As default_robot(TwoLinkArm): link 2 is 2 l2 long (its centre of mass in the middle), d1 if l2 = 0.
      const auto& p = two->parameters();
      lengths = {p.d1, p.l2 > 0.0 ? 2.0 * p.l2 : p.d1};
    } else if (const auto* arm = std::get_if<systems::PlanarArm>(&system)) {
      lengths = arm->parameters().link_lengths;
    } else {
      type_field.fail("planar_arm needs the system TwoLinkArm or PlanarArm, got " + system_type_name(system));
    }
    auto links = parse_bodies(f.at("links"));
    const Eigen::Vector2d base_point = f.has("base") ? f.at("base").vec2() : Eigen::Vector2d::Zero();
    const double base_angle = f.has("base_angle") ? f.at("base_angle").number() : 0.0;
    return f.rethrow([&]() -> ScenarioRobot {
      return Robot2D::planar_arm(std::move(links), std::move(lengths), base_point, base_angle);
    });
  }
  if (type == "rigid_3d") {
    f.object({"type", "parts"});
    std::vector<Shape3D> parts;
    for (const Field& p : f.at("parts").array(1)) parts.push_back(parse_shape3(p, base));
    return f.rethrow([&]() -> ScenarioRobot { return Body3D(std::move(parts)); });
  }
  type_field.fail("unknown robot '" + type +
                  "' (expected default, rigid, translating, trailer_chain, planar_arm or rigid_3d)");
}

json bodies_json(const Robot2D& robot, std::size_t first, std::size_t end) {
  json out = json::array();
  for (std::size_t i = first; i < end; ++i) out.push_back(shape2_json(robot.body(i).shape()));
  return out;
}

json robot_json(const ScenarioRobot& robot) {
  if (const auto* body = std::get_if<Body3D>(&robot)) {
    json parts = json::array();
    for (const auto& p : body->parts()) parts.push_back(shape3_json(p));
    return {{"type", "rigid_3d"}, {"parts", parts}};
  }
  const auto& r = std::get<Robot2D>(robot);
  switch (r.linkage()) {
    case collision::Linkage::rigid: return {{"type", "rigid"}, {"body", shape2_json(r.body(0).shape())}};
    case collision::Linkage::translating: return {{"type", "translating"}, {"body", shape2_json(r.body(0).shape())}};
    case collision::Linkage::trailer_chain:
      return {{"type", "trailer_chain"}, {"car", shape2_json(r.body(0).shape())}, {"trailers", bodies_json(r, 1, r.body_count())}};
    case collision::Linkage::planar_arm:
      return {{"type", "planar_arm"}, {"links", bodies_json(r, 0, r.body_count())}, {"base", vector_json(r.base())},
              {"base_angle", r.base_angle()}};
  }
  return {};
}

Topology system_topology(const ScenarioSystem& system) {
  return std::visit([](const auto& s) { return Topology(s.topology()); }, system);
}

Goal parse_goal(const Field& f, const ScenarioSystem& system) {
  f.object({"center", "radius", "tolerance"});
  const int n = std::visit([](const auto& s) { return s.state_dim(); }, system);
  const Eigen::VectorXd center = f.at("center").vector(n);
  if (f.has("radius") == f.has("tolerance")) f.fail("give exactly one of radius (a metric ball) or tolerance (a box)");
  if (const auto r = f.find("radius")) {
    const double radius = r->positive();
    return f.rethrow([&] { return Goal::ball(center, radius, system_topology(system)); });
  }
  const Field t = f.at("tolerance");
  const Eigen::VectorXd tolerance = t.vector(n, true);
  return t.rethrow([&] { return Goal::box(center, tolerance, system_topology(system)); });
}

json goal_json(const Goal& goal) {
  json out = {{"center", vector_json(goal.center())}};
  if (goal.radius())
    out["radius"] = *goal.radius();
  else
    out["tolerance"] = vector_json(*goal.tolerance());
  return out;
}

collision::StateBounds parse_bounds(const Field& f, int n) {
  f.object({"lower", "upper"});
  collision::StateBounds b{f.at("lower").vector(n, true), f.at("upper").vector(n, true)};
  for (int i = 0; i < n; ++i)
    if (!(b.lower(i) <= b.upper(i)))
      f.fail("lower must not exceed upper, coordinate " + std::to_string(i) + " is [" + check::format_number(b.lower(i)) +
             ", " + check::format_number(b.upper(i)) + "]");
  return b;
}

/// The robot collides at the start state: judged by the scenario's own checker (visit_checker),
/// so that the robot is placed exactly as planners will place it. Called after the bounds have
/// been checked, and a scenario has no phase constraints: not valid means in collision.
bool start_collides(const Scenario& s) {
  return !visit_checker(s, [&](const auto& sys, const auto& checker) {
    using State = typename std::decay_t<decltype(sys)>::State;
    return checker.is_valid(State(s.start));
  });
}

}  // namespace

std::string system_type_name(const ScenarioSystem& system) { return kSystemTypes[system.index()]; }
const std::vector<std::string>& system_type_names() { return kSystemTypes; }

void Scenario::validate(const std::string& file) const {
  auto fail = [&](const std::string& field, const std::string& reason) { throw ScenarioError(file, field, reason); };
  const int n = state_dim();
  if (start.size() != n) fail("start", "must have " + std::to_string(n) + " entries, got " + std::to_string(start.size()));
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(start(i))) fail("start", "entry " + std::to_string(i) + " must be finite");
  if (goal.center().size() != n)
    fail("goal.center", "must have " + std::to_string(n) + " entries, got " + std::to_string(goal.center().size()));
  if (bounds.lower.size() != n || bounds.upper.size() != n) fail("bounds", "must have " + std::to_string(n) + " entries");
  for (int i = 0; i < n; ++i) {
    if (!(bounds.lower(i) <= bounds.upper(i))) fail("bounds", "lower must not exceed upper at coordinate " + std::to_string(i));
    if (!(start(i) >= bounds.lower(i) && start(i) <= bounds.upper(i)))
      fail("start", "coordinate " + std::to_string(i) + " = " + check::format_number(start(i)) + " is outside the bounds [" +
                        check::format_number(bounds.lower(i)) + ", " + check::format_number(bounds.upper(i)) + "]");
  }
  // X_G must be reachable: its centre inside the bounds on every real coordinate (angles and
  // quaternion blocks have no bounds to leave).
  const Topology topology = std::visit([](const auto& sys) { return Topology(sys.topology()); }, system);
  for (int i = 0; i < n; ++i) {
    const double c = goal.center()(i);
    if (topology.kind(i) == CoordinateKind::real && !(c >= bounds.lower(i) && c <= bounds.upper(i)))
      fail("goal.center", "coordinate " + std::to_string(i) + " = " + check::format_number(c) +
                              " is outside the bounds [" + check::format_number(bounds.lower(i)) + ", " +
                              check::format_number(bounds.upper(i)) + "]: the goal cannot be reached");
  }
  if (!(collision_tolerance > 0.0 && std::isfinite(collision_tolerance)))
    fail("collision_tolerance", "must be positive and finite, got " + check::format_number(collision_tolerance));
  if (time_limit && !(*time_limit > 0.0 && std::isfinite(*time_limit)))
    fail("time_limit", "must be positive and finite, got " + check::format_number(*time_limit));
  const bool spatial_system = std::holds_alternative<systems::RigidBody3D>(system);
  const bool planar_robot = std::holds_alternative<Robot2D>(robot);
  if (planar() != planar_robot)
    fail("robot", std::string(planar() ? "a 2-D world needs a planar robot" : "a 3-D world needs a rigid_3d robot"));
  if (planar() == spatial_system)
    fail("system", system_type_name(system) + (spatial_system ? " moves in 3-D: the world must have dimension 3"
                                                              : " moves in the plane: the world must have dimension 2"));
  const int config_dim = std::visit([&](const auto& sys) {
    using State = typename std::decay_t<decltype(sys)>::State;
    return static_cast<int>(sys.configuration(State(start)).size());
  }, system);
  if (planar_robot) {
    const int needed = std::get<Robot2D>(robot).configuration_dim();
    if (needed > config_dim)
      fail("robot", "reads " + std::to_string(needed) + " configuration coordinates, but " + system_type_name(system) +
                        " has " + std::to_string(config_dim));
  }
  if (start_collides(*this)) fail("start", "the robot at the start state is in collision");
}

Scenario parse_scenario(std::string_view text, const std::string& source, const std::filesystem::path& base) {
  json document;
  try {
    document = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    std::string what = e.what();
    const auto at = what.find("parse error");
    throw ScenarioError(source, "", "invalid JSON: " + (at == std::string::npos ? what : what.substr(at)));
  }
  const Field root(document, "", source);
  root.object({"format", "version", "name", "description", "system", "robot", "world", "start", "goal", "bounds",
               "time_limit", "collision_tolerance"});
  if (root.at("format").string() != kFormat) root.at("format").fail(std::string("must be \"") + kFormat + "\"");
  const long long version = root.at("version").integer(1, 1000000);
  if (version != scenario_format_version)
    root.at("version").fail("version " + std::to_string(version) + " is not supported (this is version " +
                            std::to_string(scenario_format_version) + ")");
  ScenarioSystem system = parse_system(root.at("system"));
  const int n = std::visit([](const auto& s) { return s.state_dim(); }, system);
  ScenarioWorld world = parse_world(root.at("world"), base);
  ScenarioRobot robot = parse_robot(root.at("robot"), system, base);
  Eigen::VectorXd start = root.at("start").vector(n);
  Goal goal = parse_goal(root.at("goal"), system);
  collision::StateBounds bounds = parse_bounds(root.at("bounds"), n);
  Scenario scenario{root.has("name") ? root.at("name").string() : std::string(),
                    root.has("description") ? root.at("description").string() : std::string(),
                    std::move(system),
                    std::move(world),
                    std::move(robot),
                    std::move(start),
                    std::move(goal),
                    std::move(bounds),
                    root.has("time_limit") ? std::optional<double>(root.at("time_limit").positive()) : std::nullopt,
                    root.has("collision_tolerance") ? root.at("collision_tolerance").positive() : 0.01};
  scenario.validate(source);
  return scenario;
}

Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string(), "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path.string(), path.parent_path());
}

std::string scenario_to_json(const Scenario& s) {
  s.validate(s.name.empty() ? "<scenario>" : s.name);
  json root;
  root["format"] = kFormat;
  root["version"] = scenario_format_version;
  root["name"] = s.name;
  root["description"] = s.description;
  root["system"] = system_json(s.system);
  root["robot"] = robot_json(s.robot);
  root["world"] = world_json(s.world);
  root["start"] = vector_json(s.start);
  root["goal"] = goal_json(s.goal);
  root["bounds"] = {{"lower", vector_json(s.bounds.lower)}, {"upper", vector_json(s.bounds.upper)}};
  if (s.time_limit) root["time_limit"] = *s.time_limit;
  root["collision_tolerance"] = s.collision_tolerance;
  return root.dump(2) + "\n";
}

void save_scenario(const Scenario& scenario, const std::filesystem::path& path) {
  const std::string text = scenario_to_json(scenario);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw ScenarioError(path.string(), "", "cannot open the file for writing");
  out << text;
  if (!out) throw ScenarioError(path.string(), "", "writing failed");
}

std::filesystem::path builtin_scenario_directory() {
  if (const char* env = std::getenv("KINOPLAN_DATA"); env && *env) return std::filesystem::path(env) / "scenarios";
  const std::filesystem::path source = std::filesystem::path(KINOPLAN_SOURCE_DATA_DIR) / "scenarios";
  std::error_code ec;
  if (!std::string(KINOPLAN_SOURCE_DATA_DIR).empty() && std::filesystem::is_directory(source, ec)) return source;
  return std::filesystem::path(KINOPLAN_INSTALL_DATA_DIR) / "scenarios";
}

std::vector<std::string> builtin_scenario_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(builtin_scenario_directory(), ec))
    if (entry.path().extension() == ".json" && entry.path().stem() != "schema") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Scenario builtin_scenario(const std::string& name) {
  const auto names = builtin_scenario_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    check::fail("builtin_scenario", "unknown scenario '" + name + "' (built-in: " + list + ")");
  }
  return load_scenario(builtin_scenario_directory() / (name + ".json"));
}

}  // namespace kinoplan::io
