#pragma once
/// \file occupancy.hpp
/// Occupancy grids: the world of the lattice planners over maps (planners/primitive_lattice.hpp),
/// and of users who bring a map rather than polygons (a ROS map_server PGM, or a polygonal
/// World2D rasterised here).
///
/// Cell (i, j) is the closed square [x0 + i r, x0 + (i + 1) r] x [y0 + j r, y0 + (j + 1) r] of
/// side r = resolution, (x0, y0) the origin (the lower-left corner of cell (0, 0)); rows run upward
/// in y. Everything outside the map counts as occupied.
///
/// Rasterising a world is conservative: a cell is occupied when its square meets an obstacle, so
/// the obstacles lie inside the union of occupied squares, and a footprint that meets no occupied
/// square meets no obstacle. `footprint_free` decides exactly whether a footprint (convex polygons
/// and discs, placed at a pose) meets an occupied square: a convex piece meets the horizontal band
/// of row j in one interval of x, so each row costs one lookup of the row's prefix counts of
/// occupied cells. `clearance` is the exact Euclidean distance transform (Felzenszwalb and
/// Huttenlocher's lower envelope of parabolas, linear time): the distance from a cell's centre to
/// the nearest occupied cell's centre (or outside cell's), for fast acceptance of poses far from
/// everything.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "kinoplan/collision/shapes.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/errors.hpp"

namespace kinoplan::collision {

/// A convex piece of a planar shape in its own frame: a disc, or a convex polygon (vertices in
/// counter-clockwise order).
struct ConvexPiece {
  bool disc = false;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< the disc's centre
  double radius = 0.0;                               ///< the disc's radius
  std::vector<Eigen::Vector2d> vertices;             ///< the polygon's vertices
};

/// The convex pieces of a shape (a non-convex polygon gives the pieces Polygon split it into).
inline std::vector<ConvexPiece> convex_pieces(const Shape2D& shape) {
  std::vector<ConvexPiece> out;
  if (const auto* c = std::get_if<Circle>(&shape)) {
    ConvexPiece p;
    p.disc = true;
    p.center = c->center();
    p.radius = c->radius();
    out.push_back(std::move(p));
  } else if (const auto* b = std::get_if<OrientedBox>(&shape)) {
    ConvexPiece p;
    p.vertices = b->corners();
    out.push_back(std::move(p));
  } else {
    for (const auto& piece : std::get<Polygon>(shape).convex_pieces()) {
      ConvexPiece p;
      p.vertices = piece;
      out.push_back(std::move(p));
    }
  }
  return out;
}

/// A planar pose (x, y, theta).
using PlanarPose = Eigen::Vector3d;

namespace detail {
/// Calls row(j, lo, hi) for every row j of cells (in cell units: x and y divided by the
/// resolution after subtracting the origin) that the piece placed at (position, cos, sin) meets,
/// with [lo, hi] the interval of x (cell units) the piece covers within the row's band [j, j + 1].
template <class Row>
void for_each_row_span(const ConvexPiece& piece, const Eigen::Vector2d& position, double cos_t, double sin_t,
                       double inverse_resolution, Row&& row) {
  const auto place = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    return (position + Eigen::Vector2d(cos_t * p.x() - sin_t * p.y(), sin_t * p.x() + cos_t * p.y())) *
           inverse_resolution;
  };
  if (piece.disc) {
    const Eigen::Vector2d c = place(piece.center);
    const double rad = piece.radius * inverse_resolution;
    const int j0 = static_cast<int>(std::floor(c.y() - rad)), j1 = static_cast<int>(std::floor(c.y() + rad));
    for (int j = j0; j <= j1; ++j) {
      // The disc's widest chord within the band [j, j + 1] is at the band's point nearest the centre.
      const double dy = c.y() < j ? j - c.y() : (c.y() > j + 1 ? c.y() - (j + 1) : 0.0);
      const double half = std::sqrt(std::max(0.0, rad * rad - dy * dy));
      row(j, c.x() - half, c.x() + half);
    }
    return;
  }
  // At most 16 vertices on the stack would do for boxes; footprints are small polygons.
  const std::size_t n = piece.vertices.size();
  thread_local std::vector<Eigen::Vector2d> v;
  v.resize(n);
  double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
  for (std::size_t k = 0; k < n; ++k) {
    v[k] = place(piece.vertices[k]);
    y_lo = std::min(y_lo, v[k].y());
    y_hi = std::max(y_hi, v[k].y());
  }
  const int j0 = static_cast<int>(std::floor(y_lo)), j1 = static_cast<int>(std::floor(y_hi));
  for (int j = j0; j <= j1; ++j) {
    const double b0 = std::max(static_cast<double>(j), y_lo), b1 = std::min(static_cast<double>(j + 1), y_hi);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    // The piece within the band is convex: its x-extent is reached at a vertex inside the band or
    // where an edge crosses the band's lines.
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& a = v[k];
      const Eigen::Vector2d& b = v[(k + 1) % n];
      if (a.y() >= b0 && a.y() <= b1) {
        lo = std::min(lo, a.x());
        hi = std::max(hi, a.x());
      }
      for (const double line : {b0, b1}) {
        if ((a.y() - line) * (b.y() - line) < 0.0) {
          const double x = a.x() + (b.x() - a.x()) * (line - a.y()) / (b.y() - a.y());
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
    }
    if (lo <= hi) row(j, lo, hi);
  }
}
}  // namespace detail

/// An occupancy grid with the derived data of fast footprint checks (immutable once built).
class OccupancyGrid {
public:
  /// A grid of width x height cells of side `resolution`, lower-left corner at `origin`, with
  /// `occupied` given row by row from the bottom (width * height entries, nonzero = occupied).
  OccupancyGrid(int width, int height, double resolution, const Eigen::Vector2d& origin,
                std::vector<std::uint8_t> occupied)
      : width_(width), height_(height), resolution_(resolution), origin_(origin), occupied_(std::move(occupied)) {
    static constexpr const char* where = "OccupancyGrid";
    if (width < 1 || height < 1)
      check::fail(where, "width and height must be >= 1, got " + std::to_string(width) + " x " + std::to_string(height));
    if (static_cast<double>(width) * height > 1.0e9)
      check::fail(where, "at most 1e9 cells, got " + std::to_string(width) + " x " + std::to_string(height));
    check::positive(resolution, where, "resolution");
    check::finite(origin, where, "origin");
    if (occupied_.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
      check::fail(where, "occupied has " + std::to_string(occupied_.size()) + " entries, expected width * height = " +
                             std::to_string(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)));
    for (auto& c : occupied_) c = c != 0;
    build_row_counts();
    build_clearance();
  }

  /// An empty (all free) grid.
  OccupancyGrid(int width, int height, double resolution, const Eigen::Vector2d& origin = Eigen::Vector2d::Zero())
      : OccupancyGrid(width, height, resolution, origin,
                      std::vector<std::uint8_t>(static_cast<std::size_t>(std::max(width, 0)) *
                                                    static_cast<std::size_t>(std::max(height, 0)),
                                                0)) {}

  /// The world rasterised over the box [lower, upper] (rounded outward to whole cells): a cell is
  /// occupied when its square meets an obstacle. `frame`: the pose (x, y, theta) of the grid's
  /// frame in the world's (a world point p is at R(-theta) (p - (x, y)) in the grid's frame, the
  /// frame of lower and upper); the identity by default.
  static OccupancyGrid from_world(const World2D& world, const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                                  double resolution, const PlanarPose& frame = PlanarPose::Zero()) {
    return from_shapes(world.obstacles(), lower, upper, resolution, frame);
  }

  /// from_world for a list of shapes.
  static OccupancyGrid from_shapes(const std::vector<Shape2D>& shapes, const Eigen::Vector2d& lower,
                                   const Eigen::Vector2d& upper, double resolution,
                                   const PlanarPose& frame = PlanarPose::Zero()) {
    static constexpr const char* where = "OccupancyGrid::from_world";
    check::positive(resolution, where, "resolution");
    check::finite(lower, where, "lower");
    check::finite(upper, where, "upper");
    check::finite(frame, where, "frame");
    if (!(upper.x() > lower.x() && upper.y() > lower.y()))
      check::fail(where, "upper must exceed lower on both axes");
    const double w = std::ceil((upper.x() - lower.x()) / resolution - 1e-9);
    const double h = std::ceil((upper.y() - lower.y()) / resolution - 1e-9);
    if (w * h > 1.0e9) check::fail(where, "the box holds more than 1e9 cells at this resolution");
    const int width = static_cast<int>(w), height = static_cast<int>(h);
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
    // p -> R(-theta) p + R(-theta) (-t) - lower, in the placement for_each_row_span makes.
    const double c = std::cos(frame.z()), s = -std::sin(frame.z());
    const Eigen::Vector2d t = frame.head<2>();
    const Eigen::Vector2d position = -Eigen::Vector2d(c * t.x() - s * t.y(), s * t.x() + c * t.y()) - lower;
    for (const Shape2D& shape : shapes)
      for (const ConvexPiece& piece : convex_pieces(shape))
        detail::for_each_row_span(piece, position, c, s, 1.0 / resolution, [&](int j, double lo, double hi) {
          if (j < 0 || j >= height) return;
          const int i0 = std::max(0, static_cast<int>(std::floor(lo)));
          const int i1 = std::min(width - 1, static_cast<int>(std::floor(hi)));
          for (int i = i0; i <= i1; ++i) cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) + i] = 1;
        });
    return OccupancyGrid(width, height, resolution, lower, std::move(cells));
  }

  /// A ROS map_server image (PGM, binary P5 or plain P2): occupancy p = (255 - value) / 255 (value
  /// / 255 with `negate`); a cell is free when p < free_threshold, else occupied (unknown cells
  /// count as occupied). The image's first row is the top of the map.
  static OccupancyGrid load_pgm(const std::filesystem::path& path, double resolution,
                                const Eigen::Vector2d& origin = Eigen::Vector2d::Zero(), double free_threshold = 0.196,
                                bool negate = false) {
    const std::string where = "OccupancyGrid::load_pgm(" + path.string() + ")";
    check::positive(resolution, where, "resolution");
    if (!(free_threshold >= 0.0 && free_threshold <= 1.0))
      check::fail(where, "free_threshold must lie in [0, 1], got " + check::format_number(free_threshold));
    std::ifstream in(path, std::ios::binary);
    if (!in) check::fail(where, "cannot open the file");
    std::string magic;
    in >> magic;
    if (magic != "P5" && magic != "P2") check::fail(where, "not a PGM image (magic '" + magic + "', expected P5 or P2)");
    const auto next_number = [&](const char* field) {
      in >> std::ws;
      while (in.peek() == '#') {
        std::string comment;
        std::getline(in, comment);
        in >> std::ws;
      }
      long value = -1;
      if (!(in >> value) || value < 1) check::fail(where, std::string("bad or missing ") + field + " in the header");
      return value;
    };
    const long width = next_number("width"), height = next_number("height"), max_value = next_number("maxval");
    if (max_value > 65535) check::fail(where, "maxval " + std::to_string(max_value) + " exceeds 65535");
    if (static_cast<double>(width) * static_cast<double>(height) > 1.0e9)
      check::fail(where, "image of more than 1e9 pixels");
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(width * height));
    if (magic == "P5") in.get();  // the single whitespace after maxval
    for (long row = 0; row < height; ++row)
      for (long col = 0; col < width; ++col) {
        long value = 0;
        if (magic == "P2") {
          if (!(in >> value)) check::fail(where, "the image ends before pixel " + std::to_string(row * width + col));
        } else if (max_value < 256) {
          const int c = in.get();
          if (c == EOF) check::fail(where, "the image ends before pixel " + std::to_string(row * width + col));
          value = c;
        } else {
          const int hi = in.get(), lo = in.get();
          if (lo == EOF) check::fail(where, "the image ends before pixel " + std::to_string(row * width + col));
          value = hi * 256 + lo;
        }
        const double shade = static_cast<double>(std::min(value, max_value)) / static_cast<double>(max_value);
        const double p = negate ? shade : 1.0 - shade;
        cells[static_cast<std::size_t>((height - 1 - row) * width + col)] = p < free_threshold ? 0 : 1;
      }
    return OccupancyGrid(static_cast<int>(width), static_cast<int>(height), resolution, origin, std::move(cells));
  }

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  /// The cells row by row from the bottom, 1 = occupied.
  const std::vector<std::uint8_t>& cells() const { return occupied_; }

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width_ && j < height_; }
  /// Whether cell (i, j) is occupied (outside the map: yes).
  bool occupied(int i, int j) const {
    return !inside(i, j) || occupied_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) + i] != 0;
  }
  /// The cell holding the point (x, y) (possibly outside the map).
  Eigen::Vector2i cell_of(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
  }
  Eigen::Vector2d cell_center(int i, int j) const {
    return origin_ + resolution_ * Eigen::Vector2d(i + 0.5, j + 0.5);
  }
  /// The distance from the centre of cell (i, j) to the centre of the nearest occupied or outside
  /// cell (0 for an occupied cell; outside the map: 0).
  double clearance(int i, int j) const {
    return inside(i, j) ? clearance_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) + i] : 0.0;
  }
  /// The number of occupied cells i0..i1 of row j (cells outside the map count).
  int occupied_in_row(int j, int i0, int i1) const {
    if (i1 < i0) return 0;
    if (j < 0 || j >= height_) return i1 - i0 + 1;
    int outside = 0;
    if (i0 < 0) outside += std::min(i1, -1) - i0 + 1, i0 = 0;
    if (i1 >= width_) outside += i1 - std::max(i0, width_) + 1, i1 = width_ - 1;
    if (i1 < i0) return outside;
    const std::size_t base = static_cast<std::size_t>(j) * static_cast<std::size_t>(width_ + 1);
    return outside + row_counts_[base + i1 + 1] - row_counts_[base + i0];
  }

  /// Whether the footprint's pieces placed at `pose` meet no occupied (or outside) cell.
  bool footprint_free(const std::vector<ConvexPiece>& pieces, const PlanarPose& pose) const {
    const double c = std::cos(pose.z()), s = std::sin(pose.z());
    const Eigen::Vector2d position = pose.head<2>() - origin_;
    bool free = true;
    for (const ConvexPiece& piece : pieces) {
      detail::for_each_row_span(piece, position, c, s, 1.0 / resolution_, [&](int j, double lo, double hi) {
        if (free && occupied_in_row(j, static_cast<int>(std::floor(lo)), static_cast<int>(std::floor(hi))) > 0)
          free = false;
      });
      if (!free) return false;
    }
    return true;
  }

private:
  void build_row_counts() {
    row_counts_.assign(static_cast<std::size_t>(width_ + 1) * static_cast<std::size_t>(height_), 0);
    for (int j = 0; j < height_; ++j) {
      const std::size_t base = static_cast<std::size_t>(j) * static_cast<std::size_t>(width_ + 1);
      for (int i = 0; i < width_; ++i)
        row_counts_[base + i + 1] = row_counts_[base + i] + occupied_[static_cast<std::size_t>(j) * width_ + i];
    }
  }

  // One dimension of the exact squared distance transform (Felzenszwalb and Huttenlocher 2012):
  // d(q) = min_p (q - p)^2 + f(p), the lower envelope of the parabolas rooted at (p, f(p)).
  static void distance_transform_1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                                    std::vector<double>& z) {
    const int n = static_cast<int>(f.size());
    constexpr double inf = std::numeric_limits<double>::infinity();
    int k = -1;
    for (int q = 0; q < n; ++q) {
      if (f[static_cast<std::size_t>(q)] == inf) continue;
      double s = -inf;
      while (k >= 0) {
        const int p = v[static_cast<std::size_t>(k)];
        s = ((f[static_cast<std::size_t>(q)] + double(q) * q) - (f[static_cast<std::size_t>(p)] + double(p) * p)) /
            (2.0 * (q - p));
        if (s > z[static_cast<std::size_t>(k)]) break;
        --k;
      }
      ++k;
      v[static_cast<std::size_t>(k)] = q;
      z[static_cast<std::size_t>(k)] = k == 0 ? -inf : s;
      z[static_cast<std::size_t>(k) + 1] = inf;
    }
    if (k < 0) {
      std::fill(d.begin(), d.end(), inf);
      return;
    }
    int j = 0;
    for (int q = 0; q < n; ++q) {
      while (z[static_cast<std::size_t>(j) + 1] < q) ++j;
      const int p = v[static_cast<std::size_t>(j)];
      d[static_cast<std::size_t>(q)] = double(q - p) * (q - p) + f[static_cast<std::size_t>(p)];
    }
  }

  // The map padded by one ring of occupied cells (the outside), transformed by columns then rows.
  void build_clearance() {
    const int w = width_ + 2, h = height_ + 2;
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::vector<double> grid(static_cast<std::size_t>(w) * h, 0.0);
    for (int j = 0; j < height_; ++j)
      for (int i = 0; i < width_; ++i)
        grid[static_cast<std::size_t>(j + 1) * w + (i + 1)] =
            occupied_[static_cast<std::size_t>(j) * width_ + i] ? 0.0 : inf;
    const int n = std::max(w, h);
    std::vector<double> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n) + 1);
    std::vector<int> v(static_cast<std::size_t>(n));
    f.resize(static_cast<std::size_t>(h));
    d.resize(static_cast<std::size_t>(h));
    for (int i = 0; i < w; ++i) {
      for (int j = 0; j < h; ++j) f[static_cast<std::size_t>(j)] = grid[static_cast<std::size_t>(j) * w + i];
      distance_transform_1d(f, d, v, z);
      for (int j = 0; j < h; ++j) grid[static_cast<std::size_t>(j) * w + i] = d[static_cast<std::size_t>(j)];
    }
    f.resize(static_cast<std::size_t>(w));
    d.resize(static_cast<std::size_t>(w));
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) f[static_cast<std::size_t>(i)] = grid[static_cast<std::size_t>(j) * w + i];
      distance_transform_1d(f, d, v, z);
      for (int i = 0; i < w; ++i) grid[static_cast<std::size_t>(j) * w + i] = d[static_cast<std::size_t>(i)];
    }
    clearance_.resize(static_cast<std::size_t>(width_) * height_);
    for (int j = 0; j < height_; ++j)
      for (int i = 0; i < width_; ++i)
        clearance_[static_cast<std::size_t>(j) * width_ + i] =
            static_cast<float>(std::sqrt(grid[static_cast<std::size_t>(j + 1) * w + (i + 1)]) * resolution_);
  }

  int width_, height_;
  double resolution_;
  Eigen::Vector2d origin_;
  std::vector<std::uint8_t> occupied_;
  std::vector<int> row_counts_;   // per row: width + 1 prefix counts of occupied cells
  std::vector<float> clearance_;  // per cell: distance to the nearest occupied centre (m)
};

}  // namespace kinoplan::collision
