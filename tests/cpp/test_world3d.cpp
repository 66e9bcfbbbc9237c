// World3D, Body3D, the 3-D shapes and mesh loaders, and SpatialValidityChecker, checked against
// closed-form distances (point-box, point-cylinder, box-box by features), separating-axis tests,
// dense sampling of the pose segment, analytic contact times and the box inertia by quadrature.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>  // getpid: one temporary folder per test process

#include "kinoplan/collision/shapes3d.hpp"
#include "kinoplan/collision/validity3d.hpp"
#include "kinoplan/collision/world3d.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/systems/newton_euler.hpp"
#include "prefix_reference.hpp"

using kinoplan::collision::Body3D;
using kinoplan::collision::Box3;
using kinoplan::collision::Cylinder;
using kinoplan::collision::SpatialValidityChecker;
using kinoplan::collision::Sphere;
using kinoplan::collision::TriangleMesh;
using kinoplan::collision::World3D;
using kinoplan::systems::RigidBody3D;
using V3 = Eigen::Vector3d;
using Q = Eigen::Quaterniond;
using M3 = Eigen::Matrix3d;
using Checker = SpatialValidityChecker<RigidBody3D>;

namespace {

constexpr double pi = 3.14159265358979323846;
// GJK (libccd) pairs are asked for a tolerance of 1e-10; the largest error measured in these
// tests is 3e-15.
constexpr double gjk_tol = 1e-10;

/// An absolute comparison (Catch's Approx adds a relative 1.2e-5 by default; not here).
Approx near(double value, double margin) { return Approx(value).epsilon(0.0).margin(margin); }

Q random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Q q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

V3 random_point(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

/// Euclidean distance from x to the solid box (center, half extents h, rotation R): clamp in the
/// box frame.
double point_box_distance(const V3& x, const V3& center, const V3& half, const M3& rotation) {
  const V3 local = rotation.transpose() * (x - center);
  return (local.cwiseAbs() - half).cwiseMax(0.0).norm();
}

/// Distance from x to the solid finite cylinder (center, radius, length, axis = R e_z).
double point_cylinder_distance(const V3& x, const V3& center, double radius, double length, const M3& rotation) {
  const V3 local = rotation.transpose() * (x - center);
  const double radial = std::max(std::hypot(local.x(), local.y()) - radius, 0.0);
  const double axial = std::max(std::abs(local.z()) - 0.5 * length, 0.0);
  return std::hypot(radial, axial);
}

/// Closest distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision
/// Detection, 5.1.9), for non-degenerate segments.
double segment_distance(const V3& p1, const V3& q1, const V3& p2, const V3& q2) {
  const V3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  double s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

struct Cuboid {
  V3 center, half;
  M3 rotation;
  std::array<V3, 8> corners() const {
    std::array<V3, 8> out;
    for (int k = 0; k < 8; ++k)
      out[k] = center + rotation * V3(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(),
                                      k & 4 ? half.z() : -half.z());
    return out;
  }
};

/// Exact distance between two disjoint boxes: the closest pair of two convex polyhedra is a
/// vertex-face, face-vertex or edge-edge pair (or degenerate cases contained in these), so the
/// minimum of all vertex-to-box and edge-to-edge distances is the distance.
double box_box_distance(const Cuboid& a, const Cuboid& b) {
  double best = std::numeric_limits<double>::infinity();
  const auto ca = a.corners(), cb = b.corners();
  for (const V3& v : ca) best = std::min(best, point_box_distance(v, b.center, b.half, b.rotation));
  for (const V3& v : cb) best = std::min(best, point_box_distance(v, a.center, a.half, a.rotation));
  // Edges join corners differing in one bit of the index.
  for (int i = 0; i < 8; ++i)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (i & bit) continue;
      for (int j = 0; j < 8; ++j)
        for (int bit2 = 1; bit2 < 8; bit2 <<= 1) {
          if (j & bit2) continue;
          best = std::min(best, segment_distance(ca[i], ca[i | bit], cb[j], cb[j | bit2]));
        }
    }
  return best;
}

/// Separating-axis test for two boxes (15 axes): true when they overlap.
bool boxes_overlap(const Cuboid& a, const Cuboid& b) {
  std::vector<V3> axes;
  for (int i = 0; i < 3; ++i) {
    axes.push_back(a.rotation.col(i));
    axes.push_back(b.rotation.col(i));
    for (int j = 0; j < 3; ++j) {
      const V3 c = a.rotation.col(i).cross(b.rotation.col(j));
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  }
  for (const V3& n : axes) {
    const double ra = (a.rotation.transpose() * n).cwiseAbs().dot(a.half);
    const double rb = (b.rotation.transpose() * n).cwiseAbs().dot(b.half);
    if (std::abs(n.dot(b.center - a.center)) > ra + rb) return false;
  }
  return true;
}

RigidBody3D::State rigid_state(const V3& p, const Q& h) {
  RigidBody3D::State x = RigidBody3D::State::Zero();
  x.head<3>() = p;
  x(6) = h.w();
  x(7) = h.x();
  x(8) = h.y();
  x(9) = h.z();
  return x;
}

Q about_z(double angle) { return Q(Eigen::AngleAxisd(angle, V3::UnitZ())); }

/// One temporary folder per test process, removed at exit.
std::filesystem::path temp_dir() {
  struct Folder {
    std::filesystem::path path;
    Folder() : path(std::filesystem::temp_directory_path() / ("kinoplan_world3d_" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(path);
    }
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder;
  return folder.path;
}

std::string write_text(const std::string& name, const std::string& text) {
  const auto path = temp_dir() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

// The cube mesh used below: centre (1, 0.5, -0.25), size (2, 1, 1.5), all coordinates multiples of
// 0.25 (exact in single precision for binary STL).
const V3 cube_center(1.0, 0.5, -0.25), cube_size(2.0, 1.0, 1.5);

std::array<V3, 8> cube_vertices() {
  std::array<V3, 8> v;
  for (int k = 0; k < 8; ++k)
    v[k] = cube_center + V3(k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5).cwiseProduct(cube_size);
  return v;
}

// The six faces as quads of corner indices (0-based), each counter-clockwise seen from outside.
const std::array<std::array<int, 4>, 6> cube_quads{{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};

/// The cube as OBJ text using every face syntax: quads, triangles, i/j, i//k, i/j/k and negative
/// indices, with comments and records the loader ignores.
std::string cube_obj() {
  std::string s = "# a cube\nmtllib cube.mtl\no cube\n";
  for (const V3& v : cube_vertices())
    s += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "  # corner\n";
  s += "vt 0 0\nvn 0 0 1\ng sides\ns off\nusemtl grey\n";
  for (std::size_t f = 0; f < cube_quads.size(); ++f) {
    const auto& q = cube_quads[f];
    auto idx = [&](int k) { return std::to_string(q[k] + 1); };
    auto neg = [&](int k) { return std::to_string(q[k] - 8); };  // -8 is vertex 0
    switch (f) {
      case 0: s += "f " + idx(0) + " " + idx(1) + " " + idx(2) + " " + idx(3) + "\n"; break;
      case 1: s += "f " + idx(0) + "/1 " + idx(1) + "/1 " + idx(2) + "/1 " + idx(3) + "/1\n"; break;
      case 2: s += "f " + idx(0) + "//1 " + idx(1) + "//1 " + idx(2) + "//1 " + idx(3) + "//1\n"; break;
      case 3: s += "f " + idx(0) + "/1/1 " + idx(1) + "/1/1 " + idx(2) + "/1/1\nf " + idx(0) + "/1/1 " + idx(2) +
                   "/1/1 " + idx(3) + "/1/1\n"; break;
      case 4: s += "f " + neg(0) + " " + neg(1) + " " + neg(2) + " " + neg(3) + "\n"; break;
      default: s += "f " + neg(0) + "/1/1 " + neg(1) + "//1 " + idx(2) + "/1 " + idx(3) + "\n"; break;
    }
  }
  return s;
}

std::vector<std::array<V3, 3>> cube_triangles() {
  const auto v = cube_vertices();
  std::vector<std::array<V3, 3>> out;
  for (const auto& q : cube_quads) {
    out.push_back({v[q[0]], v[q[1]], v[q[2]]});
    out.push_back({v[q[0]], v[q[2]], v[q[3]]});
  }
  return out;
}

std::string cube_ascii_stl() {
  std::string s = "solid cube\n";
  for (const auto& t : cube_triangles()) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (const V3& p : t)
      s += "      vertex " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid cube\n";
}

/// Binary STL; the 80-byte header starts with "solid" on purpose (the loader must not trust it).
std::string cube_binary_stl() {
  std::string s(80, ' ');
  std::memcpy(s.data(), "solid binary cube", 17);
  const auto tris = cube_triangles();
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (const V3& p : t) {
      const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      s.append(reinterpret_cast<const char*>(xyz), 12);
    }
    s.append(2, '\0');
  }
  return s;
}

}  // namespace

TEST_CASE("Sphere against sphere: clearance is the centre distance minus the radii", "[world3d]") {
  World3D world;
  const V3 c(1.0, -2.0, 0.5);
  REQUIRE(world.add_sphere(c, 0.7) == 0);
  const Body3D ball = Body3D::sphere(0.3);
  CHECK(ball.bounding_radius() == near(0.3, 1e-12));
  std::mt19937 rng(1);
  int free = 0;
  for (int i = 0; i < 300; ++i) {
    const V3 p = random_point(rng, -2.0, 3.0);
    const Q q = random_rotation(rng);
    const double d = (p - c).norm() - 1.0;
    if (std::abs(d) < 1e-9) continue;
    CHECK(world.collides(ball, p, q) == (d < 0));
    if (d > 0) {
      ++free;
      CHECK(world.clearance(ball, p, q) == near(d, 1e-12));
    } else {
      CHECK(world.clearance(ball, p, q) == 0.0);
    }
  }
  CHECK(free > 150);
  // An offset sphere part turns with the body: part at (0, 1, 0) turned by 90 deg about z sits at -x.
  const Body3D offset(Sphere(V3(0, 1, 0), 0.2));
  CHECK(offset.bounding_radius() == near(1.2, 1e-12));
  CHECK(world.clearance(offset, c + V3(2.0, 0, 0), about_z(pi / 2)) == near(2.0 - 1.0 - 0.9, 1e-12));
  CHECK(World3D().clearance(ball, V3::Zero(), Q::Identity()) == std::numeric_limits<double>::infinity());
  CHECK_FALSE(World3D().collides(ball, V3::Zero(), Q::Identity()));
}

TEST_CASE("Sphere against rotated boxes matches the closed-form point-box distance", "[world3d]") {
  std::mt19937 rng(2);
  World3D world;
  const V3 center(0.5, 0.0, -1.0), size(2.0, 1.0, 0.6);
  const M3 rotation = random_rotation(rng).toRotationMatrix();
  world.add_box(center, size, rotation);
  const double r = 0.25;
  const Body3D ball = Body3D::sphere(r);
  int free = 0, hit = 0;
  for (int i = 0; i < 400; ++i) {
    const V3 p = center + random_point(rng, -1.5, 1.5);
    const double d = point_box_distance(p, center, 0.5 * size, rotation) - r;
    if (std::abs(d) < 1e-9) continue;
    const Q q = random_rotation(rng);
    CHECK(world.collides(ball, p, q) == (d < 0));
    if (d > 0) {
      ++free;
      CHECK(world.clearance(ball, p, q) == near(d, 1e-9));
    } else {
      ++hit;
      CHECK(world.clearance(ball, p, q) == 0.0);
    }
  }
  CHECK(free > 100);
  CHECK(hit > 10);
}

TEST_CASE("Axis-aligned boxes: clearance is the norm of the per-axis gaps", "[world3d]") {
  World3D world;
  const V3 c(0.0, 0.0, 0.0), size(1.0, 2.0, 3.0);
  world.add_box(c, size);
  const V3 body_size(0.4, 0.6, 0.8);
  const Body3D box = Body3D::box(body_size);
  CHECK(box.bounding_radius() == near(0.5 * body_size.norm(), 1e-12));
  std::mt19937 rng(3);
  int free = 0;
  for (int i = 0; i < 300; ++i) {
    const V3 p = random_point(rng, -3.0, 3.0);
    const V3 gap = (p - c).cwiseAbs() - 0.5 * (size + body_size);
    const double d = gap.cwiseMax(0.0).norm();
    const bool overlap = (gap.array() < 0.0).all();
    if (gap.cwiseAbs().minCoeff() < 1e-9) continue;
    CHECK(world.collides(box, p, Q::Identity()) == overlap);
    if (!overlap) {
      ++free;
      CHECK(world.clearance(box, p, Q::Identity()) == near(d, gjk_tol));
    } else {
      CHECK(world.clearance(box, p, Q::Identity()) == 0.0);
    }
  }
  CHECK(free > 150);
  // Face to face along x, and a rotation by 90 deg about z that swaps the body's x and y extents.
  CHECK(world.clearance(box, V3(1.0, 0, 0), Q::Identity()) == near(1.0 - 0.5 - 0.2, gjk_tol));
  CHECK(world.clearance(box, V3(1.0, 0, 0), about_z(pi / 2)) == near(1.0 - 0.5 - 0.3, gjk_tol));
}

TEST_CASE("Rotated boxes agree with the exact feature-pair distance and the separating-axis test", "[world3d]") {
  std::mt19937 rng(4);
  int free = 0, hit = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Cuboid obstacle{random_point(rng, -0.5, 0.5), random_point(rng, 0.1, 0.8), random_rotation(rng).toRotationMatrix()};
    const V3 body_half = random_point(rng, 0.05, 0.6);
    World3D world;
    world.add_box(obstacle.center, 2.0 * obstacle.half, obstacle.rotation);
    const Body3D body = Body3D::box(2.0 * body_half);
    const V3 p = random_point(rng, -1.5, 1.5);
    const Q q = random_rotation(rng);
    const Cuboid placed{p, body_half, q.toRotationMatrix()};
    const bool overlap = boxes_overlap(obstacle, placed);
    if (overlap) {
      ++hit;
      CHECK(world.collides(body, p, q));
      CHECK(world.clearance(body, p, q) == 0.0);
    } else {
      const double d = box_box_distance(obstacle, placed);
      if (d < 1e-7) continue;
      ++free;
      CHECK_FALSE(world.collides(body, p, q));
      CHECK(world.clearance(body, p, q) == near(d, gjk_tol));
    }
  }
  CHECK(free > 60);
  CHECK(hit > 20);
}

TEST_CASE("Cylinders against spheres match the closed-form distance to a finite cylinder", "[world3d]") {
  std::mt19937 rng(5);
  const V3 center(0.0, 1.0, 0.0);
  const double radius = 0.5, length = 2.0;
  const M3 rotation = random_rotation(rng).toRotationMatrix();
  World3D world;
  world.add_cylinder(center, radius, length, rotation);
  const double r = 0.2;
  const Body3D ball = Body3D::sphere(r);
  // The mirror case: a cylinder body turned by q against a sphere obstacle.
  World3D ball_world;
  const V3 ball_center(0.3, -0.2, 0.1);
  ball_world.add_sphere(ball_center, r);
  const Body3D cylinder_body(Cylinder(V3::Zero(), radius, length));
  CHECK(cylinder_body.bounding_radius() == near(std::hypot(radius, 0.5 * length), 1e-12));
  int free = 0, hit = 0;
  for (int i = 0; i < 400; ++i) {
    const V3 p = random_point(rng, -2.0, 2.0) + center;
    const double d = point_cylinder_distance(p, center, radius, length, rotation) - r;
    if (std::abs(d) < 1e-9) continue;
    CHECK(world.collides(ball, p, Q::Identity()) == (d < 0));
    const Q q = random_rotation(rng);
    const V3 pc = ball_center + random_point(rng, -2.0, 2.0);
    const double dc = point_cylinder_distance(ball_center, pc, radius, length, q.toRotationMatrix()) - r;
    if (d > 0) {
      ++free;
      CHECK(world.clearance(ball, p, Q::Identity()) == near(d, gjk_tol));
    } else {
      ++hit;
      CHECK(world.clearance(ball, p, Q::Identity()) == 0.0);
    }
    if (std::abs(dc) < 1e-9) continue;
    CHECK(ball_world.collides(cylinder_body, pc, q) == (dc < 0));
    CHECK(ball_world.clearance(cylinder_body, pc, q) == near(std::max(dc, 0.0), gjk_tol));
  }
  CHECK(free > 150);
  CHECK(hit > 20);
  // Off-centre cylinder part: the bounding radius formula against the farthest rim point found by
  // sampling the two rims.
  const M3 tilt = random_rotation(rng).toRotationMatrix();
  const Body3D off(Cylinder(V3(0.3, -0.4, 0.8), 0.25, 0.6, tilt));
  double sampled = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double phi = 2 * pi * k / 20000.0;
    for (double z : {-0.3, 0.3})
      sampled = std::max(sampled, (V3(0.3, -0.4, 0.8) + tilt * V3(0.25 * std::cos(phi), 0.25 * std::sin(phi), z)).norm());
  }
  CHECK(off.bounding_radius() == Approx(sampled).epsilon(1e-8));
}

TEST_CASE("A cube mesh from OBJ and from ASCII and binary STL behaves as the box", "[world3d]") {
  const std::string obj = write_text("cube.obj", cube_obj());
  const std::string ascii = write_text("cube_ascii.STL", cube_ascii_stl());
  const std::string binary = write_text("cube_binary.stl", cube_binary_stl());
  const TriangleMesh from_obj = TriangleMesh::load(obj);
  const TriangleMesh from_ascii = TriangleMesh::load(ascii);
  const TriangleMesh from_binary = TriangleMesh::load(binary);
  for (const TriangleMesh* m : {&from_obj, &from_ascii, &from_binary}) {
    CHECK(m->vertices().size() == 8);  // STL corners are merged
    CHECK(m->triangles().size() == 12);
    // Every vertex is a cube corner.
    for (const V3& v : m->vertices()) CHECK(((v - cube_center).cwiseAbs() - 0.5 * cube_size).norm() < 1e-12);
  }
  World3D box_world;
  box_world.add_box(cube_center, cube_size);
  std::vector<World3D> mesh_worlds(3);
  mesh_worlds[0].add_mesh(from_obj);
  mesh_worlds[1].add_mesh(from_ascii);
  mesh_worlds[2].add(from_binary);
  const Body3D ball = Body3D::sphere(0.3);
  const Body3D slab = Body3D::box(V3(0.5, 0.2, 0.1));
  std::mt19937 rng(6);
  int free = 0, hit = 0;
  for (int i = 0; i < 150; ++i) {
    const V3 p = cube_center + random_point(rng, -2.0, 2.0);
    const Q q = random_rotation(rng);
    // A mesh is a surface: skip bodies entirely inside the cube (there the box collides and the
    // mesh does not). The ball is inside when its centre is deeper than its radius (the depth of
    // a point inside a box is min_i (h_i - |x_i|)); the slab, a convex body, when its 8 corners are.
    auto inside = [&](const V3& x, double margin) {
      return (0.5 * cube_size - (x - cube_center).cwiseAbs()).minCoeff() > margin;
    };
    bool slab_inside = true;
    for (int k = 0; k < 8; ++k)
      slab_inside = slab_inside && inside(p + q * V3(k & 1 ? 0.25 : -0.25, k & 2 ? 0.1 : -0.1, k & 4 ? 0.05 : -0.05), 0.0);
    for (const Body3D* body : {&ball, &slab}) {
      if (body == &ball ? inside(p, 0.3) : slab_inside) continue;
      const bool box_hit = box_world.collides(*body, p, q);
      const double box_clearance = box_world.clearance(*body, p, q);
      if (!box_hit && box_clearance < 1e-7) continue;
      (box_hit ? hit : free)++;
      for (const World3D& w : mesh_worlds) {
        CHECK(w.collides(*body, p, q) == box_hit);
        CHECK(w.clearance(*body, p, q) == near(box_clearance, gjk_tol));
      }
    }
  }
  CHECK(free > 50);
  CHECK(hit > 20);
  // A mesh as a body part: the cube mesh body against a sphere obstacle, same as the box body.
  World3D sphere_world;
  sphere_world.add_sphere(V3(4.0, 0.0, 0.0), 0.5);
  const Body3D mesh_body(from_obj);
  const Body3D box_body(Box3(cube_center, cube_size));
  CHECK(mesh_body.bounding_radius() == near(box_body.bounding_radius(), 1e-12));
  for (int i = 0; i < 50; ++i) {
    const Q q = random_rotation(rng);
    const V3 p = random_point(rng, 0.0, 2.0);
    CHECK(sphere_world.collides(mesh_body, p, q) == sphere_world.collides(box_body, p, q));
    CHECK(sphere_world.clearance(mesh_body, p, q) == near(sphere_world.clearance(box_body, p, q), gjk_tol));
  }
  CHECK(sphere_world.obstacles().size() == 1);
  CHECK(std::holds_alternative<TriangleMesh>(mesh_worlds[2].obstacles()[0]));
}

TEST_CASE("OBJ loader: face index out of range names file line and reason", "[world3d][mesh]") {
  std::string text = "# cube corners\n";
  for (const V3& v : cube_vertices())
    text += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  // Lines 1-9: comment and 8 vertices; line 10: a good face; line 11: index 9 of 8 vertices.
  text += "f 1 2 3\nf 1 2 9\n";
  const std::string path = write_text("cube.obj", text);
  CHECK_THROWS_AS(TriangleMesh::load(path), kinoplan::invalid_argument);
  CHECK_THROWS_WITH(TriangleMesh::load(path),
                    Catch::Contains("TriangleMesh::load: " + path + " line 11: face index 9 out of range (8 vertices)"));
}

TEST_CASE("OBJ loader: negative index before the first vertex", "[world3d][mesh]") {
  const std::string path = write_text("neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 4: face index -4 out of range (3 vertices)"));
}

TEST_CASE("OBJ loader: index zero", "[world3d][mesh]") {
  const std::string path = write_text("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 4: face index 0 is invalid"));
}

TEST_CASE("OBJ loader: non-numeric vertex coordinate", "[world3d][mesh]") {
  const std::string path = write_text("bad_vertex.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 2: vertex coordinate 'x' is not a number"));
}

TEST_CASE("OBJ loader: vertex with two coordinates", "[world3d][mesh]") {
  const std::string path = write_text("short_vertex.obj", "v 0 0 0\nv 1 0\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 2: vertex needs 3 coordinates, got 2"));
}

TEST_CASE("OBJ loader: infinite vertex coordinate", "[world3d][mesh]") {
  const std::string path = write_text("inf_vertex.obj", "v 0 0 inf\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 1: vertex coordinate 'inf' is not finite"));
}

TEST_CASE("OBJ loader: face with two vertices", "[world3d][mesh]") {
  const std::string path = write_text("short_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 5: face has 2 vertices, needs at least 3"));
}

TEST_CASE("OBJ loader: malformed face entry", "[world3d][mesh]") {
  const std::string path = write_text("bad_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a/1\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 4: face entry 'a/1' is not a vertex index"));
}

TEST_CASE("OBJ loader: zero-area face", "[world3d][mesh]") {
  const std::string path = write_text("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 4: face triangle has zero area"));
  const std::string repeated = write_text("repeated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 2\n");
  CHECK_THROWS_WITH(TriangleMesh::load(repeated), Catch::Contains(repeated + " line 5: face triangle has zero area"));
}

TEST_CASE("OBJ loader: no faces", "[world3d][mesh]") {
  const std::string path = write_text("nofaces.obj", "# only vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + ": no faces"));
}

TEST_CASE("Mesh loader: missing file and unknown extension", "[world3d][mesh]") {
  const std::string missing = (temp_dir() / "does_not_exist.obj").string();
  CHECK_THROWS_AS(TriangleMesh::load(missing), kinoplan::invalid_argument);
  CHECK_THROWS_WITH(TriangleMesh::load(missing), Catch::Contains("TriangleMesh::load: " + missing + ": cannot open file"));
  const std::string ply = write_text("cube.ply", "ply\n");
  CHECK_THROWS_WITH(TriangleMesh::load(ply), Catch::Contains(ply + ": unknown extension '.ply' (expected .obj or .stl)"));
  const std::string none = write_text("cube", "v 0 0 0\n");
  CHECK_THROWS_WITH(TriangleMesh::load(none), Catch::Contains("unknown extension ''"));
}

TEST_CASE("STL loader: truncated binary file", "[world3d][mesh]") {
  std::string data = cube_binary_stl();
  data.resize(data.size() - 30);  // 84 + 50 * 12 - 30 bytes
  const std::string path = write_text("truncated.stl", data);
  CHECK_THROWS_WITH(TriangleMesh::load(path),
                    Catch::Contains(path + ": truncated or corrupt binary STL: the header declares 12 triangles (684 bytes), the file has 654 bytes"));
  const std::string tiny = write_text("tiny.stl", std::string("\x01\x02\x00", 3));
  CHECK_THROWS_WITH(TriangleMesh::load(tiny), Catch::Contains(tiny + ": not an STL file: 3 bytes"));
}

TEST_CASE("STL loader: ASCII facet with two vertices", "[world3d][mesh]") {
  const std::string path = write_text("two.stl",
                                      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"
                                      "endfacet\nendsolid t\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 7: facet has 2 vertices, expected 3"));
}

TEST_CASE("STL loader: ASCII non-numeric vertex and unknown record", "[world3d][mesh]") {
  const std::string path = write_text("nan.stl",
                                      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 zero\n");
  CHECK_THROWS_WITH(TriangleMesh::load(path), Catch::Contains(path + " line 5: vertex coordinate 'zero' is not a number"));
  const std::string odd = write_text("odd.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvortex 0 0 0\n");
  CHECK_THROWS_WITH(TriangleMesh::load(odd), Catch::Contains(odd + " line 4: unexpected record 'vortex'"));
}

TEST_CASE("STL loader: ASCII zero-area facet and unterminated facet", "[world3d][mesh]") {
  const std::string flat = write_text("flat.stl",
                                      "solid t\n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 1\nvertex 2 2 2\n"
                                      "endloop\nendfacet\nendsolid t\n");
  CHECK_THROWS_WITH(TriangleMesh::load(flat), Catch::Contains(flat + " line 3: facet has zero area"));
  const std::string open = write_text("open.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n");
  CHECK_THROWS_WITH(TriangleMesh::load(open), Catch::Contains(open + " line 2: facet is not closed"));
}

TEST_CASE("TriangleMesh and shape constructors reject bad input naming the field", "[world3d]") {
  using Catch::Contains;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<V3> tri{V3(0, 0, 0), V3(1, 0, 0), V3(0, 1, 0)};
  CHECK_NOTHROW(TriangleMesh(tri, {{0, 1, 2}}));
  CHECK_THROWS_WITH(TriangleMesh(tri, {}), Contains("TriangleMesh: triangles must not be empty"));
  CHECK_THROWS_WITH(TriangleMesh(tri, {{0, 1, 3}}), Contains("TriangleMesh: triangles[0] has index 3 out of range (3 vertices)"));
  CHECK_THROWS_WITH(TriangleMesh(tri, {{0, 1, 2}, {0, 0, 1}}), Contains("TriangleMesh: triangles[1] has zero area"));
  CHECK_THROWS_WITH(TriangleMesh({V3(0, 0, 0), V3(1, nan, 0), V3(0, 1, 0)}, {{0, 1, 2}}),
                    Contains("TriangleMesh: vertices[1] must be finite"));
  CHECK_THROWS_WITH(Sphere(V3::Zero(), -1.0), Contains("Sphere: radius must be positive"));
  CHECK_THROWS_WITH(Sphere(V3(nan, 0, 0), 1.0), Contains("Sphere: center must be finite"));
  CHECK_THROWS_WITH(Cylinder(V3::Zero(), 1.0, -2.0), Contains("Cylinder: length must be positive"));
  CHECK_THROWS_WITH(Cylinder(V3::Zero(), 0.0, 2.0), Contains("Cylinder: radius must be positive"));
  CHECK_THROWS_WITH(Box3(V3::Zero(), V3(1, 0, 1)), Contains("Box3: size must be positive and finite, entry 1"));
  M3 skew = M3::Identity();
  skew(0, 1) = 1e-6;
  CHECK_THROWS_WITH(Box3(V3::Zero(), V3::Ones(), skew), Contains("Box3: rotation must be orthonormal"));
  CHECK_THROWS_WITH(Box3(V3::Zero(), V3::Ones(), M3(V3(1, 1, -1).asDiagonal())), Contains("Box3: rotation must have determinant +1"));
  M3 bad = M3::Identity();
  bad(2, 2) = nan;
  CHECK_THROWS_WITH(Box3(V3::Zero(), V3::Ones(), bad), Contains("Box3: rotation must be finite"));
  CHECK_THROWS_WITH(Cylinder(V3::Zero(), 1.0, 1.0, 2.0 * M3::Identity()), Contains("Cylinder: rotation must be orthonormal"));
  // A rotation accurate to 1e-12 is accepted.
  CHECK_NOTHROW(Box3(V3::Zero(), V3::Ones(), Q(1, 1e-13, 0, 0).toRotationMatrix()));
  CHECK_THROWS_WITH(Body3D(std::vector<kinoplan::collision::Shape3D>{}), Contains("Body3D: parts must not be empty"));
  CHECK_THROWS_WITH(Body3D::sphere(-1.0), Contains("Sphere: radius"));

  World3D world;
  CHECK_THROWS_WITH(world.add_sphere(V3::Zero(), -0.5), Contains("Sphere: radius"));
  CHECK_THROWS_WITH(world.add_box(V3::Zero(), V3(1, 1, -1)), Contains("Box3: size"));
  CHECK_THROWS_WITH(world.add_cylinder(V3::Zero(), 1.0, 1.0, skew), Contains("Cylinder: rotation"));
  CHECK(world.empty());
  world.add_sphere(V3(3, 0, 0), 1.0);
  CHECK(world.size() == 1);
  const Body3D ball = Body3D::sphere(0.5);
  CHECK_THROWS_WITH(world.collides(ball, V3(0, nan, 0), Q::Identity()), Contains("World3D::collides: position must be finite"));
  CHECK_THROWS_WITH(world.clearance(ball, V3::Zero(), Q(nan, 0, 0, 0)), Contains("World3D::clearance: orientation must be finite"));
  CHECK_THROWS_WITH(world.clearance(ball, V3::Zero(), Q(0, 0, 0, 0)), Contains("orientation must be a non-zero quaternion"));
  // A non-unit quaternion is normalised: 3 h is the same rotation as h.
  const Body3D offset(Sphere(V3(1, 0, 0), 0.1));
  const Q h = about_z(0.4);
  CHECK(world.clearance(offset, V3::Zero(), Q(3 * h.w(), 3 * h.x(), 3 * h.y(), 3 * h.z())) ==
        near(world.clearance(offset, V3::Zero(), h), 1e-12));
}

TEST_CASE("A thin wall between two valid 3-D states is caught by segment checking", "[world3d][validity3d]") {
  const RigidBody3D spacecraft;
  const Body3D body = Body3D::box(V3(0.2, 0.1, 0.1));
  const double tolerance = 0.005;  // below the wall thickness 0.01
  const auto x0 = rigid_state(V3(0.0, 0.0, 0.0), Q(Eigen::AngleAxisd(0.3, V3(1, 2, 3).normalized())));
  const auto x1 = rigid_state(V3(2.0, 0.1, -0.1), Q(Eigen::AngleAxisd(-0.5, V3(0, 1, 0))));
  for (int i = 0; i <= 60; ++i) {
    // 61 wall positions so that bisection midpoints do not land in the wall by luck.
    const double w = 0.4 + 0.02 * i + 0.00123;
    World3D wall;
    wall.add_box(V3(w, 0.0, 0.0), V3(0.01, 4.0, 4.0));
    const Checker checker(wall, body, spacecraft, tolerance);
    REQUIRE(checker.is_valid(x0));  // the endpoint-only check sees nothing
    REQUIRE(checker.is_valid(x1));
    CHECK_FALSE(checker.segment_valid(x0, x1));
    CHECK_FALSE(checker.segment_valid(x1, x0));
  }
  // A mesh sheet (two triangles, zero thickness) is crossed too: the body meets its plane over
  // 0.2 of travel, far more than the tolerance.
  for (int i = 0; i <= 20; ++i) {
    const double w = 0.4 + 0.06 * i + 0.00123;
    World3D sheet;
    sheet.add_mesh(TriangleMesh({V3(w, -2, -2), V3(w, 2, -2), V3(w, 2, 2), V3(w, -2, 2)}, {{0, 1, 2}, {0, 2, 3}}));
    const Checker checker(sheet, body, spacecraft, tolerance);
    REQUIRE(checker.is_valid(x0));
    REQUIRE(checker.is_valid(x1));
    CHECK_FALSE(checker.segment_valid(x0, x1));
  }
  // The same wall with a square hole of side 0.6 around the line: the body (bounding radius
  // 0.122) passes through.
  World3D holed;
  holed.add_box(V3(1.0, 1.15, 0.0), V3(0.01, 1.7, 4.0));    // y in [0.3, 2]
  holed.add_box(V3(1.0, -1.15, 0.0), V3(0.01, 1.7, 4.0));   // y in [-2, -0.3]
  holed.add_box(V3(1.0, 0.0, 1.15), V3(0.01, 0.6, 1.7));    // z in [0.3, 2]
  holed.add_box(V3(1.0, 0.0, -1.15), V3(0.01, 0.6, 1.7));   // z in [-2, -0.3]
  const Checker checker(holed, body, spacecraft, tolerance);
  CHECK(checker.segment_valid(x0, x1));
  CHECK(checker.segment_valid(x1, x0));
  // ...but not along a line that crosses the wall at y = 0.5.
  CHECK_FALSE(checker.segment_valid(x0, rigid_state(V3(2.0, 1.0, 0.0), Q::Identity())));
}

TEST_CASE("A rotation-only segment is checked through the slerp motion bound the short way round", "[world3d][validity3d]") {
  const RigidBody3D spacecraft;
  const Body3D rod = Body3D::box(V3(2.0, 0.1, 0.1));  // along the body x axis
  CHECK(rod.bounding_radius() == near(std::sqrt(1.0 + 2 * 0.05 * 0.05), 1e-12));
  const double tolerance = 0.005;
  // Spin in place by 90 deg about z: the rod sweeps the angles [0, 90] and [180, 270] deg.
  const auto x0 = rigid_state(V3::Zero(), Q::Identity());
  const Q quarter = about_z(pi / 2);
  const auto x1 = rigid_state(V3::Zero(), quarter);
  const auto x1_negated = rigid_state(V3::Zero(), Q(-quarter.coeffs()));  // the same rotation
  for (int i = 0; i <= 40; ++i) {
    // 10 .. 80 deg: outside that the sphere touches the rod at an end pose.
    const double angle = (10.0 + 1.75 * i + 0.0123) * pi / 180.0;
    World3D world;
    world.add_sphere(0.7 * V3(std::cos(angle), std::sin(angle), 0.0), 0.02);
    const Checker checker(world, rod, spacecraft, tolerance);
    REQUIRE(checker.is_valid(x0));
    REQUIRE(checker.is_valid(x1));
    CHECK_FALSE(checker.segment_valid(x0, x1));
    CHECK_FALSE(checker.segment_valid(x0, x1_negated));
    CHECK_FALSE(checker.segment_valid(x1, x0));
  }
  // The angle is recovered as 90 deg whichever sign the quaternion has.
  CHECK(Checker::rotation_angle(Q::Identity(), Q(-quarter.coeffs())) == near(pi / 2, 1e-12));
  CHECK(Checker::rotation_angle(Q::Identity(), quarter) == near(pi / 2, 1e-12));
  // An obstacle at -45 deg is swept only by the long way round (-270 deg): the short way is free.
  World3D behind;
  behind.add_sphere(0.7 * V3(std::cos(-pi / 4), std::sin(-pi / 4), 0.0), 0.02);
  const Checker checker(behind, rod, spacecraft, tolerance);
  CHECK(checker.segment_valid(x0, x1));
  CHECK(checker.segment_valid(x0, x1_negated));
  // Whereas a spin by 135 deg the other way (-135 deg, short) does sweep it.
  CHECK_FALSE(checker.segment_valid(x0, rigid_state(V3::Zero(), about_z(-3 * pi / 4))));
}

TEST_CASE("3-D segment validity agrees with dense sampling of the pose segment", "[world3d][validity3d]") {
  std::mt19937 rng(2027);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double tolerance = 0.01;
  // The world, and the same world eroded by tolerance / 2: the points of an obstacle deeper than
  // tolerance / 2 inside it (a sphere or cylinder radius minus tolerance / 2, a box or cylinder
  // length minus tolerance). The guarantee says a segment reported valid keeps every body point at
  // depth <= tolerance / 2, i.e. free of the eroded world (a point in an eroded obstacle is deeper
  // than tolerance / 2 in the union too).
  World3D world, eroded;
  const double d = tolerance / 2;
  for (int i = 0; i < 20; ++i) {
    const V3 c = random_point(rng, 0.0, 4.0);
    const double r = 0.05 + 0.3 * unit(rng);
    world.add_sphere(c, r);
    eroded.add_sphere(c, r - d);
  }
  for (int i = 0; i < 12; ++i) {
    const V3 c = random_point(rng, 0.0, 4.0), size = random_point(rng, 0.05, 0.8);
    const M3 rot = random_rotation(rng).toRotationMatrix();
    world.add_box(c, size, rot);
    eroded.add_box(c, size - V3::Constant(2 * d), rot);
  }
  for (int i = 0; i < 5; ++i) {
    const V3 c = random_point(rng, 0.0, 4.0);
    const double r = 0.05 + 0.2 * unit(rng), length = 0.3 + unit(rng);
    const M3 rot = random_rotation(rng).toRotationMatrix();
    world.add_cylinder(c, r, length, rot);
    eroded.add_cylinder(c, r - d, length - 2 * d, rot);
  }
  const Body3D body(std::vector<kinoplan::collision::Shape3D>{Box3(V3::Zero(), V3(0.4, 0.15, 0.1)),
                                                              Sphere(V3(0.25, 0, 0), 0.08)});
  const Checker checker(world, body, RigidBody3D(), tolerance);
  // s = k / 2^12 contains every bisection midpoint (motion <= 2 + 0.33 pi, at most 10 levels above
  // the tolerance), so a reported collision shows up in the sampling (no false alarms), and a
  // segment reported valid must have no sample in the eroded world. (It may graze the world
  // itself: a collision over less than `tolerance` of motion can fall inside an accepted piece.)
  constexpr int samples = 1 << 12;
  int valid = 0, invalid = 0, grazed = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto a = rigid_state(random_point(rng, 0.0, 4.0), random_rotation(rng));
    if (!checker.is_valid(a)) continue;
    const V3 step = random_point(rng, -1.0, 1.0).normalized() * 2.0 * unit(rng);
    const auto b = rigid_state(a.head<3>() + step, random_rotation(rng));
    if (!checker.is_valid(b)) continue;
    const Checker::Pose pa = checker.pose(a), pb = checker.pose(b);
    bool dense = false, deep = false;
    for (int k = 0; k <= samples && !deep; ++k) {
      const Checker::Pose p = Checker::interpolate(pa, pb, static_cast<double>(k) / samples);
      dense = dense || world.collides(body, p.position, p.orientation);
      deep = eroded.collides(body, p.position, p.orientation);
    }
    if (checker.segment_valid(a, b)) {
      ++valid;
      grazed += dense;
      CHECK_FALSE(deep);
    } else {
      ++invalid;
      CHECK(dense);
    }
  }
  INFO("valid " << valid << ", invalid " << invalid << ", valid but grazing " << grazed);
  CHECK(valid > 40);
  CHECK(invalid > 20);

  // The interpolation itself: ends reproduced, constant rotation rate (angle to q0 is s theta).
  const Q q0 = random_rotation(rng), q1 = random_rotation(rng);
  const Checker::Pose e0{V3(1, 2, 3), q0}, e1{V3(-1, 0, 2), q1};
  const double theta = Checker::rotation_angle(q0, q1);
  CHECK(theta == near(q0.angularDistance(q1), 1e-12));
  for (double s : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    const Checker::Pose p = Checker::interpolate(e0, e1, s);
    CHECK((p.position - (e0.position + s * (e1.position - e0.position))).norm() < 1e-14);
    CHECK(Checker::rotation_angle(q0, p.orientation) == near(s * theta, 1e-12));
    CHECK(Checker::rotation_angle(p.orientation, q1) == near((1 - s) * theta, 1e-12));
  }
}

TEST_CASE("clearance_bound is a lower bound on clearance, tight for face separation, 0 exactly when colliding",
          "[world3d]") {
  std::mt19937 rng(404);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  World3D world;
  for (int i = 0; i < 8; ++i)
    world.add_box(random_point(rng, 0.0, 4.0), random_point(rng, 0.1, 1.0), random_rotation(rng).toRotationMatrix());
  for (int i = 0; i < 5; ++i) world.add_sphere(random_point(rng, 0.0, 4.0), 0.1 + 0.4 * unit(rng));
  for (int i = 0; i < 4; ++i)
    world.add_cylinder(random_point(rng, 0.0, 4.0), 0.1 + 0.3 * unit(rng), 0.3 + unit(rng),
                       random_rotation(rng).toRotationMatrix());
  const std::vector<Body3D> bodies = {
      Body3D::box(V3(0.6, 0.3, 0.2)), Body3D::sphere(0.2),
      Body3D(std::vector<kinoplan::collision::Shape3D>{Box3(V3(0.1, 0, 0), V3(0.4, 0.15, 0.1)),
                                                      Sphere(V3(-0.2, 0, 0), 0.08),
                                                      Cylinder(V3(0, 0.2, 0), 0.05, 0.3)})};
  int free = 0, colliding = 0, tight = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Body3D& body = bodies[static_cast<std::size_t>(trial % 3)];
    const V3 p = random_point(rng, -0.5, 4.5);
    const Q q = random_rotation(rng);
    const double exact = world.clearance(body, p, q), bound = world.clearance_bound(body, p, q);
    INFO("trial " << trial << ": clearance " << exact << ", bound " << bound);
    REQUIRE(bound >= 0.0);
    REQUIRE(bound <= exact + gjk_tol);  // a lower bound
    if (world.collides(body, p, q)) {
      ++colliding;
      REQUIRE(bound == 0.0);
    } else {
      ++free;
    }
    if (bound > 0.0) REQUIRE_FALSE(world.collides(body, p, q));
    tight += bound >= exact - 1e-9 && exact > 0.0;
  }
  INFO("free " << free << ", colliding " << colliding << ", tight " << tight);
  REQUIRE(free > 500);
  REQUIRE(colliding > 150);
  REQUIRE(tight > 300);  // often exact (face separation, balls and ball-box pairs)
  // Face-to-face boxes: exact. An axis-aligned unit cube 0.75 beyond a box's face, then turned
  // about the face normal (still face-to-face).
  World3D wall;
  wall.add_box(V3(0, 0, 0), V3(1, 4, 4));
  const Body3D cube = Body3D::box(V3(1, 1, 1));
  CHECK(wall.clearance_bound(cube, V3(1.75, 0.3, -0.2), Q::Identity()) == near(0.75, 1e-12));
  CHECK(wall.clearance_bound(cube, V3(1.75, 0.3, -0.2), Q(Eigen::AngleAxisd(0.7, V3::UnitX()))) == near(0.75, 1e-12));
  // Parallel edges, diagonally apart: every separating axis gives 1 (the edge axes of parallel
  // edges are left out), the bounding boxes give the true sqrt(2).
  World3D block;
  block.add_box(V3(0, 0, 0), V3(1, 1, 1));
  CHECK(block.clearance(cube, V3(2, 2, 0), Q::Identity()) == near(std::sqrt(2.0), 1e-6));
  CHECK(block.clearance_bound(cube, V3(2, 2, 0), Q::Identity()) == near(std::sqrt(2.0), 1e-12));
  // A mesh in the world: clearance itself. The empty world: +inf.
  World3D with_mesh;
  with_mesh.add_box(V3(0, 0, 0), V3(1, 4, 4));
  with_mesh.add_mesh(TriangleMesh({V3(3, 0, 0), V3(3, 1, 0), V3(3, 0, 1)}, {{0, 1, 2}}));
  const Q turn(Eigen::AngleAxisd(0.4, V3(1, 2, 0).normalized()));
  CHECK(with_mesh.clearance_bound(cube, V3(1.8, 0.2, 0.3), turn) == with_mesh.clearance(cube, V3(1.8, 0.2, 0.3), turn));
  const World3D empty;
  CHECK(empty.clearance_bound(cube, V3::Zero(), Q::Identity()) == std::numeric_limits<double>::infinity());
  CHECK_THROWS_WITH(wall.clearance_bound(cube, V3(std::nan(""), 0, 0), Q::Identity()),
                    Catch::Contains("World3D::clearance_bound: position must be finite"));
}

TEST_CASE("3-D valid_prefix equals segment_valid step by step along random paths", "[world3d][validity3d]") {
  // SpatialValidityChecker::valid_prefix shares each state's clearance between the two segments
  // meeting there; its answer must be that of segment_valid applied to each segment in turn.
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  World3D world;
  for (int i = 0; i < 25; ++i) world.add_sphere(random_point(rng, 0.0, 4.0), 0.05 + 0.3 * unit(rng));
  for (int i = 0; i < 15; ++i)
    world.add_box(random_point(rng, 0.0, 4.0), random_point(rng, 0.02, 0.8), random_rotation(rng).toRotationMatrix());
  const Body3D body(std::vector<kinoplan::collision::Shape3D>{Box3(V3::Zero(), V3(0.4, 0.15, 0.1)),
                                                              Sphere(V3(0.25, 0, 0), 0.08)});
  kinoplan::collision::StateBounds bounds{Eigen::VectorXd::Constant(13, -100), Eigen::VectorXd::Constant(13, 100)};
  bounds.upper(2) = 3.5;  // z <= 3.5: bounds cut paths too
  const Checker checker(world, body, RigidBody3D(), 0.01, bounds);
  int full = 0, cut = 0, invalid_start = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::vector<RigidBody3D::State> path{rigid_state(random_point(rng, 0.0, 4.0), random_rotation(rng))};
    const V3 step = random_point(rng, -1.0, 1.0).normalized() * (0.02 + 0.25 * unit(rng));
    const Q turn(Eigen::AngleAxisd(0.3 * unit(rng), random_point(rng, -1.0, 1.0).normalized()));
    for (int k = 1; k <= 10; ++k) {
      const RigidBody3D::State& p = path.back();
      const Q h(p(6), p(7), p(8), p(9));
      path.push_back(rigid_state(p.head<3>() + step, h * turn));
    }
    const int expected = prefix_reference::expected_and_count(checker, path, full, cut, invalid_start);
    INFO("trial " << trial);
    REQUIRE(checker.valid_prefix(path.data(), 10) == expected);
  }
  INFO("full " << full << ", cut " << cut << ", invalid start " << invalid_start);
  REQUIRE(full > 100);
  REQUIRE(cut > 100);
  REQUIRE(invalid_start > 100);
  auto bad = rigid_state(V3::Zero(), Q::Identity());
  bad(0) = std::nan("");
  CHECK_THROWS_WITH(checker.valid_prefix(&bad, 0), Catch::Contains("SpatialValidityChecker::valid_prefix: x[0]"));
  const auto start = rigid_state(V3::Zero(), Q::Identity());
  CHECK_THROWS_WITH(checker.valid_prefix(&start, -1), Catch::Contains("n must be non-negative"));
}

TEST_CASE("trajectory_valid finds the contact time of a spinning body flying into a wall", "[world3d][validity3d]") {
  const RigidBody3D spacecraft;
  World3D world;
  world.add_box(V3(3.25, 0.0, 0.0), V3(0.5, 4.0, 4.0));  // the wall face is x = 3
  // A box elongated along body x, spinning about body x: its x extent stays [-0.2, 0.2].
  const Body3D body = Body3D::box(V3(0.4, 0.3, 0.1));
  const double tolerance = 0.001, speed = 0.8, spin = 2.0, x_start = 0.5, step = 0.1;
  const Checker checker(world, body, spacecraft, tolerance);
  auto exact = [&](double t) {  // free flight: p = p0 + v t, h = exp(spin t e_x / 2)
    auto x = rigid_state(V3(x_start + speed * t, 0.2, -0.1), Q(Eigen::AngleAxisd(spin * t, V3::UnitX())));
    x(3) = speed;
    x(10) = spin;
    return x;
  };
  kinoplan::StateTrajectory<13, Eigen::Dynamic> trajectory;
  for (int k = 0; k <= 50; ++k) trajectory.push_back(k * step, exact(k * step), Eigen::VectorXd(0));
  const auto result = checker.trajectory_valid(trajectory);
  REQUIRE_FALSE(result.valid);
  const double contact = (3.0 - 0.2 - x_start) / speed;  // front face x + 0.2 reaches 3
  CHECK(result.first_invalid_time >= contact - 1e-9);
  // Within one accepted piece of the contact (the piece ending at the reported pose cannot be
  // certified, its end collides): the motion bound per unit time is speed + r spin, and a piece is
  // accepted when its motion bound is <= tolerance.
  const double rate = speed + body.bounding_radius() * spin;
  CHECK(result.first_invalid_time <= contact + tolerance / rate + 1e-9);

  // Stopping short of the wall is valid.
  kinoplan::StateTrajectory<13, Eigen::Dynamic> short_trajectory;
  for (int k = 0; k <= 20; ++k) short_trajectory.push_back(k * step, exact(k * step), Eigen::VectorXd(0));
  const auto short_result = checker.trajectory_valid(short_trajectory);
  CHECK(short_result.valid);
  CHECK(std::isnan(short_result.first_invalid_time));
}

TEST_CASE("SpatialValidityChecker checks bounds and constraints and rejects bad input", "[world3d][validity3d]") {
  using Catch::Contains;
  World3D world;
  world.add_sphere(V3(5, 0, 0), 1.0);
  const RigidBody3D spacecraft;
  const Body3D ball = Body3D::sphere(0.5);
  kinoplan::collision::StateBounds bounds{Eigen::VectorXd::Constant(13, -10), Eigen::VectorXd::Constant(13, 10)};
  bounds.upper(3) = 1.0;  // v1 <= 1
  auto speed_limit = [](const RigidBody3D::State& x) { return x.segment<3>(3).norm() - 1.5; };  // |v| <= 1.5
  const Checker checker(world, ball, spacecraft, 0.01, bounds, {speed_limit});
  auto x = rigid_state(V3(2, 0, 0), Q::Identity());
  CHECK(checker.is_valid(x));
  CHECK(checker.clearance(x) == near(3.0 - 1.5, 1e-12));
  x(3) = 1.2;
  CHECK_FALSE(checker.satisfies_constraints(x));  // v1 bound
  x(3) = 0.9;
  x(4) = 1.3;
  CHECK_FALSE(checker.is_valid(x));  // |v| = 1.59 > 1.5
  x(4) = 0.0;
  CHECK(checker.satisfies_constraints(x));
  // A non-unit quaternion gives the unit pose.
  auto scaled = rigid_state(V3(4.2, 0, 0), Q::Identity());
  scaled(6) = 2.0;  // (a, b, c, d) = (2, 0, 0, 0)
  const Checker::Pose pose = checker.pose(scaled);
  CHECK(pose.orientation.w() == near(1.0, 1e-12));
  CHECK_FALSE(checker.is_valid(scaled));  // centre 0.8 from the obstacle centre
  CHECK(checker.clearance(scaled) == 0.0);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(Checker(world, ball, spacecraft, 0.0), Contains("tolerance"));
  CHECK_THROWS_WITH(Checker(world, ball, spacecraft, nan), Contains("tolerance"));
  kinoplan::collision::StateBounds short_bounds{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6)};
  CHECK_THROWS_WITH(Checker(world, ball, spacecraft, 0.1, short_bounds), Contains("bounds.lower has dimension 6"));
  CHECK_THROWS_WITH(Checker(world, ball, spacecraft, 0.1, std::nullopt, {Checker::Constraint()}),
                    Contains("phase_constraints[0]"));
  auto bad = rigid_state(V3::Zero(), Q::Identity());
  bad(1) = nan;
  CHECK_THROWS_WITH(checker.is_valid(bad), Contains("SpatialValidityChecker::is_valid: x must be finite"));
  CHECK_THROWS_WITH(checker.segment_valid(x, bad), Contains("x1"));
  CHECK_THROWS_WITH(checker.segment_valid(bad, x), Contains("x0"));
  CHECK_THROWS_WITH(checker.clearance(bad), Contains("x must be finite"));
  auto zero = rigid_state(V3::Zero(), Q::Identity());
  zero.segment<4>(6).setZero();
  CHECK_THROWS_WITH(checker.pose(zero), Contains("quaternion (a, b, c, d) is zero"));
  CHECK_THROWS_WITH(checker.trajectory_valid(kinoplan::StateTrajectory<13, Eigen::Dynamic>()), Contains("empty"));
  // Wrong state dimension in a dynamic-size trajectory.
  kinoplan::StateTrajectory<Eigen::Dynamic, Eigen::Dynamic> wrong;
  wrong.push_back(0.0, Eigen::VectorXd(rigid_state(V3::Zero(), Q::Identity())), Eigen::VectorXd(0));
  wrong.push_back(1.0, Eigen::VectorXd::Zero(12), Eigen::VectorXd(0));
  CHECK_THROWS_WITH(checker.trajectory_valid(wrong), Contains("trajectory state 1 has dimension 12, expected 13"));
}

TEST_CASE("default_body is the uniform box with the spacecraft's mass and inertia", "[world3d][validity3d]") {
  // Independent of the side-length formula: the inertia of the returned box about its centre by
  // 2-point Gauss-Legendre quadrature per axis (exact for the quadratic integrand),
  // I = rho * integral (|x|^2 1 - x x^T) dV, rho = m / volume.
  auto box_inertia = [](const Box3& b, double m) {
    const double g = 0.5 / std::sqrt(3.0);  // nodes +-1/sqrt(3) on [-1/2, 1/2] scaled
    M3 sum = M3::Zero();
    for (int k = 0; k < 8; ++k) {
      const V3 local(k & 1 ? g : -g, k & 2 ? g : -g, k & 4 ? g : -g);
      const V3 x = b.center() + b.rotation() * local.cwiseProduct(b.size());
      sum += x.squaredNorm() * M3::Identity() - x * x.transpose();
    }
    return (m / 8.0 * sum).eval();  // each node weighs 1/8 of the volume
  };
  std::mt19937 rng(8);
  const double m = 3.0;
  const M3 diagonal = V3(1.0, 2.0, 2.5).asDiagonal();
  const Body3D aligned = kinoplan::collision::default_body(RigidBody3D(m, diagonal, {}));
  const Box3& box = std::get<Box3>(aligned.parts().at(0));
  CHECK((box.rotation() - M3::Identity()).norm() == 0.0);
  CHECK(box.center().norm() == 0.0);
  CHECK((box_inertia(box, m) - diagonal).norm() < 1e-12);
  for (int trial = 0; trial < 20; ++trial) {
    std::uniform_real_distribution<double> side(0.2, 3.0);
    const V3 sides(side(rng), side(rng), side(rng));
    const M3 r = random_rotation(rng).toRotationMatrix();
    // The inertia of a box with these sides, rotated by r: the function must recover a box with
    // the same inertia (its sides are a permutation of these).
    const M3 principal = (m / 12.0 * V3(sides(1) * sides(1) + sides(2) * sides(2), sides(0) * sides(0) + sides(2) * sides(2),
                                       sides(0) * sides(0) + sides(1) * sides(1)))
                             .asDiagonal();
    M3 inertia = r * principal * r.transpose();
    inertia = (0.5 * (inertia + inertia.transpose())).eval();
    const Body3D b = kinoplan::collision::default_body(RigidBody3D(m, inertia, {}));
    const Box3& found = std::get<Box3>(b.parts().at(0));
    CHECK((box_inertia(found, m) - inertia).norm() < 1e-9 * inertia.norm());
    V3 got = found.size(), want = sides;
    std::sort(got.data(), got.data() + 3);
    std::sort(want.data(), want.data() + 3);
    CHECK((got - want).norm() < 1e-8);
  }
  // A rod-like inertia (I3 > I1 + I2) is not that of any box.
  CHECK_THROWS_WITH(kinoplan::collision::default_body(RigidBody3D(1.0, V3(1.0, 1.0, 2.5).asDiagonal(), {})),
                    Catch::Contains("default_body: inertia with principal moments (1, 1, 2.5) is not that of a box"));
  // Equality (a flat plate of zero thickness) is refused too.
  CHECK_THROWS_AS(kinoplan::collision::default_body(RigidBody3D(1.0, V3(1.0, 1.0, 2.0).asDiagonal(), {})),
                  kinoplan::invalid_argument);
}

TEST_CASE("Concurrent 3-D queries give the sequential answers", "[world3d]") {
  std::mt19937 rng(9);
  World3D world;
  for (int i = 0; i < 30; ++i) world.add_box(random_point(rng, 0, 5), random_point(rng, 0.1, 0.6), random_rotation(rng).toRotationMatrix());
  const auto corners = cube_vertices();
  world.add_mesh(TriangleMesh(std::vector<V3>(corners.begin(), corners.end()),
                              [] {
                                std::vector<std::array<int, 3>> t;
                                for (const auto& q : cube_quads) {
                                  t.push_back({q[0], q[1], q[2]});
                                  t.push_back({q[0], q[2], q[3]});
                                }
                                return t;
                              }()));
  const Body3D body = Body3D::box(V3(0.3, 0.2, 0.1));
  std::vector<V3> ps;
  std::vector<Q> qs;
  for (int i = 0; i < 200; ++i) {
    ps.push_back(random_point(rng, 0, 5));
    qs.push_back(random_rotation(rng));
  }
  std::vector<double> expected(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) expected[i] = world.clearance(body, ps[i], qs[i]);
  std::vector<std::vector<double>> got(4, std::vector<double>(ps.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < ps.size(); ++i) got[t][i] = world.clearance(body, ps[i], qs[i]);
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) CHECK(got[t] == expected);
}
