#pragma once
/// \file primitives.hpp
/// Motion-primitive sets for wheeled robots on an (x, y, theta) lattice (Section 14.2.3, "lattices
/// for wheeled systems"; Pivtoraiko and Kelly [198, 208]), generated with the optimal curves of
/// Section 15.3 as the boundary-value solver, saved and loaded in SBPL's .mprim format.
///
/// The lattice. Positions are the centres of the cells of a grid of side r (`resolution`), headings
/// the K (`headings`) angles theta_k = 2 pi k / K. A primitive leaves a lattice state (cell,
/// heading k) and ends exactly on another: its end is an integer cell offset (dx, dy) and a
/// heading j, the same from every cell. So a sequence of primitives stays on the lattice, and the
/// graph is the same everywhere: the reachability graph of Section 14.2.3 with merged vertices.
///
/// Generation. K must be a multiple of 4: the primitives of headings 0 .. K/4 - 1 are generated,
/// and those of the other headings are their exact rotations by quarter turns ((dx, dy) ->
/// (-dy, dx), k -> k + K/4; the curve's segments are frame-free). For a start heading k and a
/// heading change d in {0, +-1, +-2, +-4, ..., +-m} up to m = `max_heading_change` (the powers of
/// two keep the branching factor logarithmic in m, sums of them reach every heading, and m is the
/// sharpest turn), every cell offset p with
/// |p| r in [length / 2, 2 length] is a candidate end; the BVP from (0, 0, theta_k) to
/// (p r, theta_(k+d)) is solved with the shortest Dubins path of turning radius rho, which turns
/// in total T(p) >= |Delta theta| = 2 pi |d| / K (equality for a single-direction turn with
/// straight pieces; more for S-bends and loops). The candidate of least score
///
///     rho (T(p) - |Delta theta|) + |L(p) - length|
///
/// (the arc length spent turning beyond what the heading change needs, plus the distance of the
/// path length L(p) from the target `length`) is kept. With `reverse`, each forward primitive from
/// heading k - d to heading k with offset p gives a backward primitive from heading k with offset
/// -p to heading k - d: the same curve driven backward in reverse time order (a Reeds-Shepp path,
/// every segment in reverse gear), costing `reverse_cost` times its length.
///
/// The cost of a primitive is its length (the reference point's arc length, time at unit speed),
/// times reverse_cost when it reverses: never less than the Dubins or Reeds-Shepp distance between
/// its ends, which makes those distances admissible heuristics (planners/primitive_lattice.hpp).
///
/// Files. save() writes SBPL's .mprim text (resolution_m, numberofangles,
/// totalnumberofprimitives, then per primitive primID, startangle_c, endpose_c,
/// additionalactioncostmult, intermediateposes with poses relative to the start cell's centre),
/// which SBPL reads, followed by a kinoplan block SBPL ignores: the turning radius, the reverse
/// cost, and each primitive's exact length and curve segments. load() reads either; a file
/// without the block has no curves (the polyline of its poses gives the lengths).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/curves/path.hpp"

namespace kinoplan::planners {

/// How a primitive set is generated (see the file comment).
struct PrimitiveOptions {
  int headings = 72;             ///< K, a multiple of 4
  double resolution = 0.1;       ///< r, the cell side (m)
  double turning_radius = 1.0;   ///< rho (m)
  bool reverse = false;          ///< also the backward primitives (a Reeds-Shepp car)
  double length = 0.0;           ///< the target primitive length (m); 0: max(8 r, rho 2 pi / K * 3)
  /// m, in heading steps; 0: as many as a turn at radius rho achieves over `length` (at least 1).
  /// The heading changes generated are 0, +-1, +-2^i up to m, and +-m.
  int max_heading_change = 0;
  double reverse_cost = 2.0;     ///< cost factor of backward primitives, >= 1
  /// Also short primitives of about this length (m; 0: none): straight on, and one heading step
  /// either way when short_length >= rho 2 pi / K. They let a lattice shuffle in tight spaces
  /// (parallel parking in a slot 1.2 m longer than the car) where the long ones cannot.
  double short_length = 0.0;
};

/// One motion primitive of a lattice (see the file comment).
struct MotionPrimitive {
  int start_heading = 0;                          ///< k
  int end_heading = 0;                            ///< j
  Eigen::Vector2i offset = Eigen::Vector2i::Zero();  ///< (dx, dy) in cells
  double length = 0.0;                            ///< arc length of the reference point (m)
  double cost = 0.0;                              ///< length, times reverse_cost if backward
  bool reverse = false;                           ///< driven backward
  /// The poses along it relative to the start cell's centre (x, y in m, theta in rad), from
  /// (0, 0, theta_k) to (dx r, dy r, theta_j), at most r / 2 of arc length apart.
  std::vector<Eigen::Vector3d> poses;
  /// The curve it follows from (0, 0, theta_k), when known (generated by kinoplan).
  std::optional<curves::CurvePath> curve;
};

/// A set of motion primitives for every heading of the lattice.
class PrimitiveSet {
public:
  static constexpr const char* where = "PrimitiveSet";

  /// The primitives of a lattice with the given options (see the file comment). Throws
  /// kinoplan::invalid_argument for a heading count that is not a positive multiple of 4, a
  /// resolution, turning radius or length that is not positive and finite, a negative maximum
  /// heading change, or a reverse cost below 1.
  static PrimitiveSet generate(const PrimitiveOptions& options) {
    const std::string w = std::string(where) + ".generate";
    if (options.headings < 4 || options.headings % 4 != 0 || options.headings > 4096)
      check::fail(w, "headings must be a multiple of 4 in [4, 4096], got " + std::to_string(options.headings));
    check::positive(options.resolution, w, "resolution");
    check::positive(options.turning_radius, w, "turning_radius");
    check::non_negative(options.length, w, "length");
    check::non_negative(options.short_length, w, "short_length");
    if (options.max_heading_change < 0)
      check::fail(w, "max_heading_change must be >= 0, got " + std::to_string(options.max_heading_change));
    if (!std::isfinite(options.reverse_cost) || !(options.reverse_cost >= 1.0))
      check::fail(w, "reverse_cost must be >= 1 and finite, got " + check::format_number(options.reverse_cost));
    const int K = options.headings;
    const double r = options.resolution, rho = options.turning_radius;
    const double step_angle = 2.0 * std::numbers::pi / K;
    const double length = options.length > 0.0 ? options.length : std::max(8.0 * r, 3.0 * rho * step_angle);
    if (length / r > 2000.0)
      check::fail(w, "length / resolution = " + check::format_number(length / r) + " cells is more than 2000");
    const int m = options.max_heading_change > 0
                      ? std::min(options.max_heading_change, K / 2 - 1)
                      : std::clamp(static_cast<int>(std::floor(length / rho / step_angle)), 1, K / 2 - 1);

    PrimitiveSet set;
    set.headings_ = K;
    set.resolution_ = r;
    set.turning_radius_ = rho;
    set.reverse_cost_ = options.reverse_cost;
    set.by_heading_.assign(static_cast<std::size_t>(K), {});
    // The first quadrant's headings, by the score of the file comment.
    std::vector<MotionPrimitive> quadrant;
    // The primitives of target length `target` for the heading changes `changes` (the score of the
    // file comment picks each one's end), skipping ends already in `quadrant`.
    const auto add_family = [&](double target, const std::vector<int>& changes) {
      const int reach = static_cast<int>(std::ceil(2.0 * target / r));
      for (int k = 0; k < K / 4; ++k) {
        const curves::Pose from(0.0, 0.0, heading_angle(k, K));
        for (const int d : changes) {
          const int j = wrap_heading(k + d, K);
          const curves::Pose end_heading(0.0, 0.0, heading_angle(j, K));
          double best_score = std::numeric_limits<double>::infinity();
          std::optional<curves::CurvePath> best;
          Eigen::Vector2i best_offset = Eigen::Vector2i::Zero();
          for (int dy = -reach; dy <= reach; ++dy)
            for (int dx = -reach; dx <= reach; ++dx) {
              const double distance = r * std::hypot(dx, dy);
              if (distance < 0.5 * target || distance > 2.0 * target) continue;
              const curves::Pose to(dx * r, dy * r, end_heading.z());
              const curves::CurvePath path = curves::dubins(from, to, rho);
              double turning = 0.0;
              for (const curves::Segment& seg : path.segments())
                if (seg.letter != 'S') turning += seg.amount;
              const double score = rho * (turning - std::abs(d) * step_angle) + std::abs(path.length() - target);
              if (score < best_score - 1e-12) {
                best_score = score;
                best = path;
                best_offset = {dx, dy};
              }
            }
          if (!best) continue;
          bool known = false;
          for (const MotionPrimitive& q : quadrant)
            known = known || (q.start_heading == k && q.end_heading == j && q.offset == best_offset);
          if (known) continue;
          MotionPrimitive p;
          p.start_heading = k;
          p.end_heading = j;
          p.offset = best_offset;
          p.length = best->length();
          p.cost = p.length;
          p.curve = *best;
          quadrant.push_back(std::move(p));
        }
      }
    };
    std::vector<int> changes{0};
    int c = 1;
    for (; c <= m; c *= 2) changes.insert(changes.end(), {c, -c});
    // And m itself: the sharpest turn. Without it a primitive of length L turns at most the
    // largest power of two <= m, which can be nearly half of what radius rho allows (the bug trap's
    // car, m = 15: 8 steps, an effective radius of 2.9 m for rho = 1.46 m, no room to turn about).
    if (c / 2 != m) changes.insert(changes.end(), {m, -m});
    add_family(length, changes);
    if (options.short_length > 0.0) {
      // Short primitives: straight on and the turns of one heading step that fit the curvature.
      std::vector<int> short_changes{0};
      if (options.short_length >= rho * step_angle) short_changes.insert(short_changes.end(), {1, -1});
      add_family(options.short_length, short_changes);
    }
    // Quarter-turn rotations give the other headings exactly.
    std::vector<MotionPrimitive> forward;
    for (int q = 0; q < 4; ++q)
      for (const MotionPrimitive& p : quadrant) {
        MotionPrimitive t = p;
        t.start_heading = p.start_heading + q * K / 4;
        t.end_heading = wrap_heading(p.end_heading + q * K / 4, K);
        Eigen::Vector2i o = p.offset;
        for (int turn = 0; turn < q; ++turn) o = Eigen::Vector2i(-o.y(), o.x());
        t.offset = o;
        t.curve = curves::CurvePath::car(curves::Family::dubins, curves::Pose(0.0, 0.0, heading_angle(t.start_heading, K)),
                                         rho, p.curve->segments());
        forward.push_back(std::move(t));
      }
    for (MotionPrimitive& p : forward) set.add(std::move(p));
    if (options.reverse) {
      // The time reverse of forward primitive (k - d -> k, p): from heading k back by -p.
      for (const MotionPrimitive& f : forward) {
        MotionPrimitive b;
        b.start_heading = f.end_heading;
        b.end_heading = f.start_heading;
        b.offset = -f.offset;
        b.length = f.length;
        b.cost = f.length * options.reverse_cost;
        b.reverse = true;
        std::array<curves::Segment, curves::CurvePath::max_segments> segments{};
        const auto fs = f.curve->segments();
        for (std::size_t i = 0; i < fs.size(); ++i) {
          segments[i] = fs[fs.size() - 1 - i];
          segments[i].gear = -1;
        }
        b.curve = curves::CurvePath::car(curves::Family::reeds_shepp,
                                         curves::Pose(0.0, 0.0, heading_angle(b.start_heading, K)), rho,
                                         std::span<const curves::Segment>(segments.data(), fs.size()));
        set.add(std::move(b));
      }
    }
    set.reverse_ = options.reverse;
    // One canonical order per heading, the same for headings a quarter turn apart: forward first,
    // then by heading change, then by length.
    // (An index sort: std::sort moving the optional curves makes GCC 12 warn of uninitialised
    // reads at -O1 and -Og.)
    for (auto& list : set.by_heading_) {
      const auto change = [K](const MotionPrimitive& p) {
        return std::remainder(static_cast<double>(p.end_heading - p.start_heading), static_cast<double>(K));
      };
      std::vector<std::size_t> order(list.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (list[a].reverse != list[b].reverse) return !list[a].reverse;
        if (change(list[a]) != change(list[b])) return change(list[a]) < change(list[b]);
        return list[a].length < list[b].length;
      });
      std::vector<MotionPrimitive> sorted;
      sorted.reserve(list.size());
      for (const std::size_t i : order) sorted.push_back(std::move(list[i]));
      list = std::move(sorted);
    }
    set.sample_poses();
    set.verify_ends(w);
    return set;
  }

  /// Reads a .mprim file (SBPL's format, with or without kinoplan's block; see the file comment).
  /// Throws kinoplan::invalid_argument naming the file and the field for a malformed file, a
  /// primitive whose heading is not one of the file's numberofangles, or whose last pose is not
  /// its end pose (which is what a file written for another heading count or resolution shows),
  /// and for a heading without primitives.
  static PrimitiveSet load(const std::filesystem::path& path) {
    const std::string w = std::string(where) + ".load(" + path.string() + ")";
    std::ifstream in(path);
    if (!in) check::fail(w, "cannot open the file");
    const auto expect = [&](const char* label) {
      std::string token;
      if (!(in >> token) || token != label)
        check::fail(w, std::string("expected '") + label + "', got '" + token + "'");
    };
    const auto read_double = [&](const char* field) {
      double v = 0.0;
      if (!(in >> v) || !std::isfinite(v)) check::fail(w, std::string("bad number for ") + field);
      return v;
    };
    const auto read_int = [&](const char* field) {
      long long v = 0;
      if (!(in >> v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
        check::fail(w, std::string("bad integer for ") + field);
      return static_cast<int>(v);
    };
    PrimitiveSet set;
    expect("resolution_m:");
    set.resolution_ = read_double("resolution_m");
    check::positive(set.resolution_, w, "resolution_m");
    expect("numberofangles:");
    set.headings_ = read_int("numberofangles");
    if (set.headings_ < 1 || set.headings_ > 4096)
      check::fail(w, "numberofangles must lie in [1, 4096], got " + std::to_string(set.headings_));
    expect("totalnumberofprimitives:");
    const int total = read_int("totalnumberofprimitives");
    if (total < 1 || total > 1000000)
      check::fail(w, "totalnumberofprimitives must lie in [1, 1000000], got " + std::to_string(total));
    set.by_heading_.assign(static_cast<std::size_t>(set.headings_), {});
    std::vector<MotionPrimitive> all;
    for (int n = 0; n < total; ++n) {
      const std::string at = "primitive " + std::to_string(n);
      MotionPrimitive p;
      expect("primID:");
      read_int("primID");
      expect("startangle_c:");
      p.start_heading = read_int("startangle_c");
      expect("endpose_c:");
      p.offset.x() = read_int("endpose_c");
      p.offset.y() = read_int("endpose_c");
      p.end_heading = read_int("endpose_c");
      for (const int h : {p.start_heading, p.end_heading})
        if (h < 0 || h >= set.headings_)
          check::fail(w, at + ": heading " + std::to_string(h) + " is not one of the file's " +
                             std::to_string(set.headings_) + " (numberofangles)");
      expect("additionalactioncostmult:");
      const int multiplier = read_int("additionalactioncostmult");
      if (multiplier < 1) check::fail(w, at + ": additionalactioncostmult must be >= 1");
      expect("intermediateposes:");
      const int count = read_int("intermediateposes");
      if (count < 2 || count > 100000) check::fail(w, at + ": intermediateposes must lie in [2, 100000]");
      p.poses.resize(static_cast<std::size_t>(count));
      for (auto& pose : p.poses)
        for (int c = 0; c < 3; ++c) pose(c) = read_double("an intermediate pose");
      double polyline = 0.0;
      for (std::size_t i = 1; i < p.poses.size(); ++i)
        polyline += (p.poses[i].head<2>() - p.poses[i - 1].head<2>()).norm();
      p.length = polyline;
      // Backward when the first step moves against the heading.
      const Eigen::Vector2d first = p.poses[1].head<2>() - p.poses[0].head<2>();
      p.reverse = first.dot(Eigen::Vector2d(std::cos(p.poses[0].z()), std::sin(p.poses[0].z()))) < 0.0;
      p.cost = p.length * multiplier;
      all.push_back(std::move(p));
    }
    // kinoplan's block, if present.
    std::string token;
    if (in >> token) {
      if (token != "kinoplan_primitives:") check::fail(w, "unexpected '" + token + "' after the primitives");
      read_int("kinoplan_primitives");
      expect("turning_radius_m:");
      set.turning_radius_ = read_double("turning_radius_m");
      check::positive(set.turning_radius_, w, "turning_radius_m");
      expect("reverse_cost:");
      set.reverse_cost_ = read_double("reverse_cost");
      for (int n = 0; n < total; ++n) {
        MotionPrimitive& p = all[static_cast<std::size_t>(n)];
        expect("primitive:");
        if (read_int("primitive") != n) check::fail(w, "kinoplan block: primitives out of order at " + std::to_string(n));
        expect("length_m:");
        p.length = read_double("length_m");
        expect("segments:");
        const int segments = read_int("segments");
        if (segments < 1 || segments > curves::CurvePath::max_segments)
          check::fail(w, "kinoplan block, primitive " + std::to_string(n) + ": 1 to 5 segments");
        std::array<curves::Segment, curves::CurvePath::max_segments> seg{};
        for (int s = 0; s < segments; ++s) {
          std::string letter;
          in >> letter;
          if (letter != "L" && letter != "R" && letter != "S")
            check::fail(w, "kinoplan block, primitive " + std::to_string(n) + ": segment letter '" + letter + "'");
          seg[static_cast<std::size_t>(s)].letter = letter[0];
          seg[static_cast<std::size_t>(s)].gear = read_int("a segment's gear");
          seg[static_cast<std::size_t>(s)].amount = read_double("a segment's amount");
        }
        p.curve = curves::CurvePath::car(p.reverse ? curves::Family::reeds_shepp : curves::Family::dubins,
                                         curves::Pose(0.0, 0.0, heading_angle(p.start_heading, set.headings_)),
                                         set.turning_radius_,
                                         std::span<const curves::Segment>(seg.data(), static_cast<std::size_t>(segments)));
        p.cost = p.reverse ? p.length * set.reverse_cost_ : p.length;
      }
    }
    for (MotionPrimitive& p : all) {
      set.reverse_ = set.reverse_ || p.reverse;
      set.add(std::move(p));
    }
    set.verify_ends(w);
    for (int k = 0; k < set.headings_; ++k)
      if (set.by_heading_[static_cast<std::size_t>(k)].empty())
        check::fail(w, "heading " + std::to_string(k) + " of " + std::to_string(set.headings_) + " has no primitives");
    return set;
  }

  /// Writes the set as .mprim with kinoplan's block (see the file comment).
  void save(const std::filesystem::path& path) const {
    const std::string w = std::string(where) + ".save(" + path.string() + ")";
    std::ofstream out(path);
    if (!out) check::fail(w, "cannot open the file for writing");
    out << std::setprecision(17);
    out << "resolution_m: " << resolution_ << "\nnumberofangles: " << headings_
        << "\ntotalnumberofprimitives: " << size() << "\n";
    for (const auto& list : by_heading_)
      for (std::size_t id = 0; id < list.size(); ++id) {
        const MotionPrimitive& p = list[id];
        out << "primID: " << id << "\nstartangle_c: " << p.start_heading << "\nendpose_c: " << p.offset.x() << " "
            << p.offset.y() << " " << p.end_heading << "\nadditionalactioncostmult: "
            << (p.reverse ? std::max(1, static_cast<int>(std::lround(reverse_cost_))) : 1)
            << "\nintermediateposes: " << p.poses.size() << "\n";
        for (const auto& pose : p.poses) out << pose.x() << " " << pose.y() << " " << pose.z() << "\n";
      }
    out << "kinoplan_primitives: 1\nturning_radius_m: " << turning_radius_ << "\nreverse_cost: " << reverse_cost_
        << "\n";
    int n = 0;
    for (const auto& list : by_heading_)
      for (const MotionPrimitive& p : list) {
        out << "primitive: " << n++ << " length_m: " << p.length << " segments: ";
        if (!p.curve) check::fail(w, "primitive without a curve (loaded from a file without kinoplan's block)");
        out << p.curve->size();
        for (const curves::Segment& s : p.curve->segments()) out << " " << s.letter << " " << s.gear << " " << s.amount;
        out << "\n";
      }
    if (!out) check::fail(w, "writing failed");
  }

  int headings() const { return headings_; }
  double resolution() const { return resolution_; }
  /// rho (0 when loaded from a file without kinoplan's block).
  double turning_radius() const { return turning_radius_; }
  /// Whether some primitive drives backward.
  bool reverse() const { return reverse_; }
  double reverse_cost() const { return reverse_cost_; }
  /// The primitives leaving heading k.
  const std::vector<MotionPrimitive>& from(int k) const {
    if (k < 0 || k >= headings_)
      check::fail(where, "heading " + std::to_string(k) + " is not in [0, " + std::to_string(headings_) + ")");
    return by_heading_[static_cast<std::size_t>(k)];
  }
  /// The number of primitives over all headings.
  std::size_t size() const {
    std::size_t n = 0;
    for (const auto& list : by_heading_) n += list.size();
    return n;
  }
  /// theta_k = 2 pi k / K, in (-pi, pi].
  double heading_angle(int k) const { return heading_angle(k, headings_); }
  static double heading_angle(int k, int K) {
    return std::remainder(2.0 * std::numbers::pi * static_cast<double>(k) / K, 2.0 * std::numbers::pi);
  }
  /// The heading nearest the angle theta.
  int nearest_heading(double theta) const {
    const double t = std::remainder(theta, 2.0 * std::numbers::pi) / (2.0 * std::numbers::pi) * headings_;
    return wrap_heading(static_cast<int>(std::lround(t)), headings_);
  }
  static int wrap_heading(int k, int K) { return ((k % K) + K) % K; }

private:
  void add(MotionPrimitive p) { by_heading_[static_cast<std::size_t>(p.start_heading)].push_back(std::move(p)); }

  // Poses along each curve at most r / 2 of arc length apart.
  void sample_poses() {
    for (auto& list : by_heading_)
      for (MotionPrimitive& p : list) {
        const auto rows = p.curve->sample(0.5 * resolution_);
        p.poses.resize(static_cast<std::size_t>(rows.rows()));
        for (Eigen::Index i = 0; i < rows.rows(); ++i) p.poses[static_cast<std::size_t>(i)] = rows.row(i).transpose();
      }
  }

  // Every primitive's first pose is (0, 0, theta_k) and its last (dx r, dy r, theta_j).
  void verify_ends(const std::string& w) const {
    for (const auto& list : by_heading_)
      for (const MotionPrimitive& p : list) {
        const Eigen::Vector3d start(0.0, 0.0, heading_angle(p.start_heading));
        const Eigen::Vector3d end(p.offset.x() * resolution_, p.offset.y() * resolution_, heading_angle(p.end_heading));
        const auto gap = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double scale) {
          return std::max((a.head<2>() - b.head<2>()).norm() / scale,
                          std::abs(std::remainder(a.z() - b.z(), 2.0 * std::numbers::pi)));
        };
        const std::string name = "the primitive from heading " + std::to_string(p.start_heading) + " to (" +
                                 std::to_string(p.offset.x()) + ", " + std::to_string(p.offset.y()) + ", " +
                                 std::to_string(p.end_heading) + ")";
        if (gap(p.poses.front(), start, resolution_) > 1e-3)
          check::fail(w, name + " does not start at (0, 0, theta_k) = (0, 0, " + check::format_number(start.z()) +
                             "): a file of another heading count or resolution?");
        if (gap(p.poses.back(), end, resolution_) > 1e-3)
          check::fail(w, name + " ends at (" + check::format_number(p.poses.back().x()) + ", " +
                             check::format_number(p.poses.back().y()) + ", " + check::format_number(p.poses.back().z()) +
                             "), not at its end pose (" + check::format_number(end.x()) + ", " +
                             check::format_number(end.y()) + ", " + check::format_number(end.z()) +
                             "): a file of another heading count or resolution?");
      }
  }

  int headings_ = 0;
  double resolution_ = 0.0;
  double turning_radius_ = 0.0;
  double reverse_cost_ = 1.0;
  bool reverse_ = false;
  std::vector<std::vector<MotionPrimitive>> by_heading_;
};

}  // namespace kinoplan::planners
