// Validation of triangle meshes and the OBJ / STL loaders (shapes3d.hpp).
#include "kinoplan/collision/shapes3d.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {
namespace {

/// Why the triangle (a, b, c) of `vertices` is unusable, or nullopt. Indices are 0-based here.
std::optional<std::string> triangle_problem(const std::vector<Eigen::Vector3d>& vertices, const std::array<int, 3>& t) {
  const long n = static_cast<long>(vertices.size());
  for (int k = 0; k < 3; ++k)
    if (t[k] < 0 || t[k] >= n)
      return "index " + std::to_string(t[k]) + " out of range (" + std::to_string(n) + " vertices)";
  const Eigen::Vector3d &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  // |(b - a) x (c - a)| is twice the area; relative to the longest edge squared it is the
  // triangle's height over that edge, in units of the edge: 0 for repeated or collinear vertices.
  if (!((b - a).cross(c - a).norm() > 1e-12 * longest))
    return "zero area (vertices " + std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " + std::to_string(t[2]) +
           " are repeated or collinear)";
  return std::nullopt;
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

/// Error reporting for one file: "TriangleMesh::load: <path>[ line N]: <reason>".
struct Reporter {
  const std::string& path;
  [[noreturn]] void fail(const std::string& reason) const { check::fail("TriangleMesh::load", path + ": " + reason); }
  [[noreturn]] void fail(std::size_t line, const std::string& reason) const {
    check::fail("TriangleMesh::load", path + " line " + std::to_string(line) + ": " + reason);
  }
};

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

/// The whole token as a double, or nullopt (trailing characters, empty, out of range).
std::optional<double> parse_double(const std::string& token) {
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0' || errno == ERANGE) return std::nullopt;
  return v;
}

std::optional<long> parse_long(const std::string& token) {
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE) return std::nullopt;
  return v;
}

/// Three coordinates from tokens [first, first + 3), each finite; fails naming `what`.
Eigen::Vector3d parse_point(const std::vector<std::string>& tok, std::size_t first, const Reporter& report,
                            std::size_t line, const char* what) {
  if (tok.size() < first + 3)
    report.fail(line, std::string(what) + " needs 3 coordinates, got " + std::to_string(tok.size() - first));
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    const std::string& t = tok[first + static_cast<std::size_t>(k)];
    const std::optional<double> v = parse_double(t);
    if (!v) report.fail(line, std::string(what) + " coordinate '" + t + "' is not a number");
    if (!std::isfinite(*v)) report.fail(line, std::string(what) + " coordinate '" + t + "' is not finite");
    p[k] = *v;
  }
  return p;
}

std::string read_file(const std::string& path, const Reporter& report) {
  std::ifstream in(path, std::ios::binary);
  if (!in) report.fail("cannot open file");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) report.fail("read error");
  return data;
}

TriangleMesh load_obj(const std::string& data, const Reporter& report) {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::istringstream in(data);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> tok = tokens(line);
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      vertices.push_back(parse_point(tok, 1, report, number, "vertex"));
    } else if (tok[0] == "f") {
      if (tok.size() < 4) report.fail(number, "face has " + std::to_string(tok.size() - 1) + " vertices, needs at least 3");
      std::vector<int> face;
      for (std::size_t k = 1; k < tok.size(); ++k) {
        // i, i/j, i//k, i/j/k: the vertex index is what precedes the first slash.
        const std::string index_text = tok[k].substr(0, tok[k].find('/'));
        const std::optional<long> index = parse_long(index_text);
        if (!index) report.fail(number, "face entry '" + tok[k] + "' is not a vertex index");
        const long n = static_cast<long>(vertices.size());
        if (*index == 0) report.fail(number, "face index 0 is invalid (OBJ indices start at 1)");
        // Positive indices are 1-based; negative ones count back from the last vertex so far.
        const long resolved = *index > 0 ? *index - 1 : n + *index;
        if (resolved < 0 || resolved >= n)
          report.fail(number, "face index " + std::to_string(*index) + " out of range (" + std::to_string(n) + " vertices)");
        face.push_back(static_cast<int>(resolved));
      }
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        const std::array<int, 3> t{face[0], face[k], face[k + 1]};
        if (const auto problem = triangle_problem(vertices, t)) report.fail(number, "face triangle has " + *problem);
        triangles.push_back(t);
      }
    }
    // Every other record (vt, vn, vp, o, g, s, l, usemtl, mtllib, ...) carries no geometry we use.
  }
  if (triangles.empty()) report.fail("no faces (a mesh needs at least one triangle)");
  return TriangleMesh(std::move(vertices), std::move(triangles));
}

/// Merges identical vertices (STL stores every triangle's corners separately).
struct VertexPool {
  std::vector<Eigen::Vector3d> vertices;
  std::map<std::array<double, 3>, int> index;
  int add(const Eigen::Vector3d& p) {
    const auto [it, inserted] = index.try_emplace({p.x(), p.y(), p.z()}, static_cast<int>(vertices.size()));
    if (inserted) vertices.push_back(p);
    return it->second;
  }
};

TriangleMesh load_ascii_stl(const std::string& data, const Reporter& report) {
  VertexPool pool;
  std::vector<std::array<int, 3>> triangles;
  std::istringstream in(data);
  std::string line;
  std::size_t number = 0, facet_line = 0;
  bool in_facet = false, seen_solid = false;
  std::vector<Eigen::Vector3d> corners;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> tok = tokens(line);
    if (tok.empty()) continue;
    const std::string key = lower(tok[0]);
    if (key == "solid") {
      seen_solid = true;
    } else if (key == "facet") {
      if (in_facet) report.fail(number, "facet inside the facet of line " + std::to_string(facet_line) + " (missing endfacet)");
      in_facet = true;
      facet_line = number;
      corners.clear();
    } else if (key == "vertex") {
      if (!in_facet) report.fail(number, "vertex outside a facet");
      if (corners.size() == 3) report.fail(number, "facet has more than 3 vertices");
      corners.push_back(parse_point(tok, 1, report, number, "vertex"));
    } else if (key == "endfacet") {
      if (!in_facet) report.fail(number, "endfacet without facet");
      if (corners.size() != 3) report.fail(number, "facet has " + std::to_string(corners.size()) + " vertices, expected 3");
      const std::array<int, 3> t{pool.add(corners[0]), pool.add(corners[1]), pool.add(corners[2])};
      if (const auto problem = triangle_problem(pool.vertices, t)) report.fail(facet_line, "facet has " + *problem);
      triangles.push_back(t);
      in_facet = false;
    } else if (key == "outer" || key == "endloop" || key == "endsolid") {
      // structure only
    } else {
      report.fail(number, "unexpected record '" + tok[0] + "' in ASCII STL");
    }
  }
  if (!seen_solid) report.fail("ASCII STL does not start with 'solid'");
  if (in_facet) report.fail(facet_line, "facet is not closed (missing endfacet)");
  if (triangles.empty()) report.fail("no facets (a mesh needs at least one triangle)");
  return TriangleMesh(std::move(pool.vertices), std::move(triangles));
}

TriangleMesh load_binary_stl(const std::string& data, std::uint32_t count, const Reporter& report) {
  static_assert(sizeof(float) == 4, "binary STL stores IEEE 754 single precision");
  VertexPool pool;
  std::vector<std::array<int, 3>> triangles;
  for (std::uint32_t i = 0; i < count; ++i) {
    const char* record = data.data() + 84 + 50 * static_cast<std::size_t>(i);
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      std::array<float, 3> xyz{};
      // The normal takes bytes 0-11; the corners follow (little-endian floats, as on x86/ARM).
      std::memcpy(xyz.data(), record + 12 + 12 * k, 12);
      const Eigen::Vector3d p(xyz[0], xyz[1], xyz[2]);
      if (!p.allFinite()) report.fail("triangle " + std::to_string(i) + " has a non-finite vertex");
      t[static_cast<std::size_t>(k)] = pool.add(p);
    }
    if (const auto problem = triangle_problem(pool.vertices, t))
      report.fail("triangle " + std::to_string(i) + " has " + *problem);
    triangles.push_back(t);
  }
  if (triangles.empty()) report.fail("binary STL has no triangles");
  return TriangleMesh(std::move(pool.vertices), std::move(triangles));
}

TriangleMesh load_stl(const std::string& data, const Reporter& report) {
  if (data.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    if (data.size() == 84 + 50 * static_cast<std::uint64_t>(count)) return load_binary_stl(data, count, report);
  }
  // Not a consistent binary file: ASCII if it is text starting with "solid".
  const auto first = data.find_first_not_of(" \t\r\n");
  const bool text = data.find('\0') == std::string::npos;
  if (text && first != std::string::npos && lower(data.substr(first, 5)) == "solid") return load_ascii_stl(data, report);
  if (data.size() < 84)
    report.fail("not an STL file: " + std::to_string(data.size()) +
                " bytes is shorter than a binary STL header (84) and the text does not start with 'solid'");
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  report.fail("truncated or corrupt binary STL: the header declares " + std::to_string(count) + " triangles (" +
              std::to_string(84 + 50 * static_cast<std::uint64_t>(count)) + " bytes), the file has " +
              std::to_string(data.size()) + " bytes");
}

}  // namespace

TriangleMesh::TriangleMesh(std::vector<Eigen::Vector3d> vertices, std::vector<std::array<int, 3>> triangles)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)) {
  constexpr const char* where = "TriangleMesh";
  if (triangles_.empty()) check::fail(where, "triangles must not be empty");
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    check::finite(vertices_[i], where, "vertices[" + std::to_string(i) + "]");
  for (std::size_t i = 0; i < triangles_.size(); ++i)
    if (const auto problem = triangle_problem(vertices_, triangles_[i]))
      check::fail(where, "triangles[" + std::to_string(i) + "] has " + *problem);
}

TriangleMesh TriangleMesh::load(const std::string& path) {
  const Reporter report{path};
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of("/\\");
  const std::string extension =
      dot == std::string::npos || (slash != std::string::npos && dot < slash) ? "" : lower(path.substr(dot));
  if (extension != ".obj" && extension != ".stl")
    report.fail("unknown extension '" + extension + "' (expected .obj or .stl)");
  const std::string data = read_file(path, report);
  return extension == ".obj" ? load_obj(data, report) : load_stl(data, report);
}

}  // namespace kinoplan::collision
