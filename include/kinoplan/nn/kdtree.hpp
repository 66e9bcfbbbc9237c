#pragma once
/// \file kdtree.hpp
/// Exact, incremental nearest-neighbour search under the weighted topology metric of
/// core/topology.hpp: the "nearest point in the swath" of the RDT (Section 14.4.3, Figure 14.19),
/// the near queries of RRT*, PRM and SST.
///
/// The metric is Topology::distance, rho(a, b) = sqrt(sum_i (w_i d_i)^2) with d_i the short-way
/// difference of angle coordinates and the rotation angle 2 acos(|q_a . q_b|) of a quaternion
/// block (so q and -q are the same orientation). Every distance the structure reports is
/// computed by Topology::distance itself on the stored point, so answers equal a brute-force scan
/// exactly, ties broken by the smaller id.
///
/// Structure: a bucketed kd-tree over "keys" (the state with angles wrapped into (-pi, pi] and
/// quaternion blocks normalised). Every node stores the tight bounding box of the keys below it;
/// a subtree is skipped only when a lower bound of rho from the query to its box exceeds the
/// current search radius:
///  - real coordinate:  gap of q_i to [lo_i, hi_i];
///  - angle coordinate: the box is an arc [lo_i, hi_i] of (-pi, pi]; the short-way distance from
///    q_i to the arc is min(lo_i - q_i, q_i + 2 pi - hi_i) when q_i < lo_i (and symmetrically),
///    i.e. the minimum over the two wrap images of the query;
///  - quaternion block: for unit p, q with p . q >= 0 the chord is |p - q| = 2 sin(theta / 4),
///    theta = 2 acos(p . q) the rotation angle, so theta = 4 asin(c / 2) >= 2 c with
///    c = min(|p - q|, |p + q|) (the sign ambiguity: both images q and -q), and c is at least
///    the Euclidean distance from q (or -q) to the 4-D box.
/// The same bounds, applied to single points (a box of one key) in SIMD lanes over a leaf's keys
/// stored coordinate by coordinate, decide which points of a visited leaf are worth an exact
/// Topology::distance (with its wrap_angle and acos). All bounds are shaved by a few rounding
/// units (see `relative_slack` and friends) so that a rounding difference between a bound and
/// Topology::distance can never prune a true answer.
///
/// With MetricCombination::block_sum (the distance is the sum over blocks of each block's L2
/// part) the same per-coordinate bounds are summed within each block, square-rooted and added
/// over the blocks: a lower bound of every block's part gives one of their sum.
///
/// Points are inserted one at a time (ids 0, 1, 2, ... in insertion order, stable forever); a
/// leaf that overflows is split at the median of its widest weighted coordinate, and a subtree
/// whose children become unbalanced (one child holding more than `alpha` of it) is rebuilt at
/// medians (the scapegoat rule), so the depth stays O(log n) whatever the insertion order (an RRT
/// grows outward: a plain insert-only kd-tree would degenerate into a chain). No removal: SST
/// deactivates nodes, which queries then skip.
///
/// Queries do not allocate (k_nearest and within_radius write into a caller-supplied vector
/// whose capacity is reused) and are const, so several threads may query at once.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"

namespace kinoplan::nn {

/// One answer of a query: the id of a stored point and its distance to the query.
struct Neighbor {
  int id = -1;
  double distance = std::numeric_limits<double>::infinity();
};

/// The order of answers: by distance, ties by the smaller id.
inline bool closer(const Neighbor& a, const Neighbor& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.id < b.id);
}

/// Incremental kd-tree for the weighted topology metric. `Dim` is the state dimension when known
/// at compile time (loops then unroll), Eigen::Dynamic otherwise (at most `max_dim` = 64).
template <int Dim = Eigen::Dynamic>
class KdTree {
  static_assert(Dim == Eigen::Dynamic || Dim > 0, "KdTree: Dim must be positive or Eigen::Dynamic");

public:
  using Point = Eigen::Matrix<double, Dim, 1>;
  using PointMap = Eigen::Map<const Point>;
  static constexpr int max_dim = Dim == Eigen::Dynamic ? 64 : Dim;

  /// Relative safety factor on squared lower bounds (rounding of the sums).
  static constexpr double relative_slack = 1e-10;
  /// Absolute safety on an angle gap (rounding of wrap_angle near +-pi).
  static constexpr double angle_slack = 1e-12;
  /// Absolute safety on a rotation angle: Topology::distance evaluates 2 acos(cos), whose
  /// rounding near cos = 1 can make it smaller than the true angle by up to
  /// 2 acos(1 - 4 eps) ~ 6e-8.
  static constexpr double quaternion_slack = 2e-7;
  /// Scapegoat balance: a child may hold at most this fraction of its parent's points. Rebuilds
  /// at medians cost more than the slightly deeper trees a looser bound allows: with 0.85 instead
  /// of 0.75 the RDT's trees (outward growth, every swath state inserted) took 4% less time over
  /// parking, the bug trap, the Reeds-Shepp corridor and the spacecraft (20 runs each, same trees;
  /// 0.95 gained 2% more but lets the depth grow further).
  static constexpr double alpha = 0.85;

  /// An empty structure for states of `topology`; leaves hold up to `bucket_size` points.
  explicit KdTree(Topology topology, int bucket_size = 32)
      : topology_(std::move(topology)), dim_(topology_.dim()), bucket_(bucket_size) {
    if (dim_ < 1 || dim_ > max_dim || (Dim != Eigen::Dynamic && dim_ != Dim))
      check::fail("KdTree", "topology dimension must be " +
                                (Dim == Eigen::Dynamic ? "in [1, 64]" : std::to_string(Dim)) + ", got " +
                                std::to_string(dim_));
    if (bucket_size < 2)
      check::fail("KdTree", "bucket_size must be at least 2, got " + std::to_string(bucket_size));
    split_scale_.assign(static_cast<std::size_t>(dim_), 0.0);
    period_.fill(std::numeric_limits<double>::infinity());
    for (int i = 0; i < dim_; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const CoordinateKind kind = topology_.kind(i);
      w2_[u] = kind == CoordinateKind::quaternion ? 0.0 : topology_.weight(i) * topology_.weight(i);
      if (kind == CoordinateKind::angle) {
        period_[u] = 2.0 * pi;
        slack_[u] = angle_slack;
      }
    }
    for (int i = 0; i < dim_; ++i) {
      const double w = topology_.weight(i);
      switch (topology_.kind(i)) {
        case CoordinateKind::real:
          reals_.push_back({i, w * w});
          split_scale_[static_cast<std::size_t>(i)] = w;
          break;
        case CoordinateKind::angle:
          angles_.push_back({i, w * w});
          split_scale_[static_cast<std::size_t>(i)] = w;
          break;
        case CoordinateKind::quaternion: {
          // The block's weight is that of its first coordinate (Topology::distance); a chord
          // of length c is a rotation of about 2 c.
          const double wb = topology_.weight(i);
          quaternions_.push_back({i, wb * wb});
          for (int k = 0; k < 4; ++k) split_scale_[static_cast<std::size_t>(i + k)] = 2.0 * wb;
          i += 3;
          break;
        }
      }
    }
    if (topology_.combination() == MetricCombination::block_sum) {
      blocks_.resize(static_cast<std::size_t>(topology_.block_count()));
      auto of = [this](int i) -> Coordinates& { return blocks_[static_cast<std::size_t>(topology_.block_of(i))]; };
      for (const Weighted& c : reals_) of(c.index).reals.push_back(c);
      for (const Weighted& c : angles_) of(c.index).angles.push_back(c);
      for (const Weighted& c : quaternions_) of(c.index).quaternions.push_back(c);
      for (int i = 0; i < dim_; ++i) block_[static_cast<std::size_t>(i)] = topology_.block_of(i);
    }
  }

  const Topology& topology() const { return topology_; }
  int dim() const { return dim_; }
  /// Number of points inserted (active or not); the ids are 0 .. size() - 1.
  int size() const { return size_; }
  /// Number of points not deactivated.
  int active_size() const { return active_size_; }
  bool empty() const { return size_ == 0; }

  /// Removes every point (ids restart at 0).
  void clear() {
    nodes_.clear();
    boxes_.clear();
    leaves_.clear();
    free_nodes_.clear();
    free_leaves_.clear();
    leaf_of_.clear();
    slot_of_.clear();
    root_ = -1;
    size_ = active_size_ = 0;
  }

  /// Inserts x (finite; quaternion blocks non-zero) and returns its id (= size() before the call).
  template <class D>
  int add(const Eigen::MatrixBase<D>& x) {
    validate(x, "KdTree::add");
    std::array<double, max_dim> key;
    make_key(x, key.data());
    const int id = size_;
    ++size_;
    ++active_size_;
    if (root_ < 0) {
      root_ = new_node(-1);
      nodes_[static_cast<std::size_t>(root_)].leaf = new_leaf();
      double* lo = box(root_);
      for (int i = 0; i < dim_; ++i) lo[i] = lo[dim_ + i] = key[static_cast<std::size_t>(i)];
    }
    // The top-most node on the path that loses its balance by this insertion, if any, is rebuilt
    // at medians. Only the child on the path grows, so only its share needs checking.
    int unbalanced = -1;
    int n = root_;
    for (;;) {
      double* lo = box(n);
      double* hi = lo + dim_;
      for (int i = 0; i < dim_; ++i) {
        lo[i] = std::min(lo[i], key[static_cast<std::size_t>(i)]);
        hi[i] = std::max(hi[i], key[static_cast<std::size_t>(i)]);
      }
      Node& node = nodes_[static_cast<std::size_t>(n)];
      ++node.size;
      ++node.active;
      if (node.leaf >= 0) break;
      const int child = key[static_cast<std::size_t>(node.split_dim)] < node.split ? node.left : node.right;
      if (unbalanced < 0 && node.size > 4 * bucket_ &&
          nodes_[static_cast<std::size_t>(child)].size + 1 > alpha * node.size)
        unbalanced = n;
      n = child;
    }
    Leaf& leaf = leaves_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(n)].leaf)];
    leaf_of_.push_back(n);
    slot_of_.push_back(static_cast<int>(leaf.ids.size()));
    leaf.ids.push_back(id);
    leaf.active.push_back(1);
    for (int i = 0; i < dim_; ++i) leaf.coords.push_back(x(i));
    push_key(leaf, key.data());
    const int count = static_cast<int>(leaf.ids.size());
    if (unbalanced >= 0)
      rebuild(unbalanced);  // splits the leaf too
    else if (count > bucket_ && count >= leaf.retry_at)
      rebuild(n);  // split the full leaf
    return id;
  }

  /// Marks point `id` inactive: queries no longer return it. Idempotent.
  void deactivate(int id) {
    check_id(id, "KdTree::deactivate");
    const int n = leaf_of_[static_cast<std::size_t>(id)];
    Leaf& leaf = leaves_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(n)].leaf)];
    std::uint8_t& flag = leaf.active[static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(id)])];
    if (!flag) return;
    flag = 0;
    --active_size_;
    for (int a = n; a >= 0; a = nodes_[static_cast<std::size_t>(a)].parent) --nodes_[static_cast<std::size_t>(a)].active;
  }

  /// Makes point `id` active again (the inverse of deactivate). Idempotent.
  void activate(int id) {
    check_id(id, "KdTree::activate");
    const int n = leaf_of_[static_cast<std::size_t>(id)];
    Leaf& leaf = leaves_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(n)].leaf)];
    std::uint8_t& flag = leaf.active[static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(id)])];
    if (flag) return;
    flag = 1;
    ++active_size_;
    for (int a = n; a >= 0; a = nodes_[static_cast<std::size_t>(a)].parent) ++nodes_[static_cast<std::size_t>(a)].active;
  }

  bool is_active(int id) const {
    check_id(id, "KdTree::is_active");
    const Leaf& leaf = leaf_of(id);
    return leaf.active[static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(id)])] != 0;
  }

  /// The stored point `id` exactly as it was inserted.
  PointMap point(int id) const {
    check_id(id, "KdTree::point");
    const Leaf& leaf = leaf_of(id);
    return PointMap(leaf.coords.data() + static_cast<std::size_t>(slot_of_[static_cast<std::size_t>(id)]) *
                                             static_cast<std::size_t>(dim_),
                    dim_);
  }

  /// The active point nearest to x, or {-1, inf} when there is none.
  template <class D>
  Neighbor nearest(const Eigen::MatrixBase<D>& x) const {
    validate(x, "KdTree::nearest");
    NearestVisitor v;
    search(x, v);
    return v.best;
  }

  /// The active point minimising another distance `exact(id, best)` to x (ties: the smaller id),
  /// or {-1, inf} when there is none. Exact when that distance dominates the topology metric:
  /// exact(id) >= scale * rho(point(id), x) for every stored point, scale > 0 (e.g. a Dubins
  /// length, at least the planar distance and rho times the heading change: planners/metric.hpp).
  /// Subtrees and points are then skipped when scale times their lower bound of rho cannot
  /// beat the best exact distance so far, and `exact` is evaluated only for the points that can.
  /// `best` is the best distance so far: `exact` may return +inf instead of the distance when it
  /// can tell, from a cheaper bound, that the distance exceeds `best`.
  template <class D, class Exact>
  Neighbor nearest_dominating(const Eigen::MatrixBase<D>& x, double scale, Exact&& exact) const {
    validate(x, "KdTree::nearest_dominating");
    if (!(scale > 0.0) || !std::isfinite(scale))
      check::fail("KdTree::nearest_dominating", "scale must be positive and finite, got " + check::format_number(scale));
    DominatingVisitor<Exact> v{exact, 1.0 / scale, {}};
    search(x, v);
    return v.best;
  }

  /// The k active points nearest to x (fewer if there are fewer), sorted by `closer`.
  template <class D>
  void k_nearest(const Eigen::MatrixBase<D>& x, int k, std::vector<Neighbor>& out) const {
    validate(x, "KdTree::k_nearest");
    if (k < 0) check::fail("KdTree::k_nearest", "k must be non-negative, got " + std::to_string(k));
    out.clear();
    if (k == 0) return;
    KNearestVisitor v{out, static_cast<std::size_t>(k)};
    search(x, v);
    std::sort_heap(out.begin(), out.end(), closer);
  }

  /// Every active point within distance r of x (distance <= r), sorted by `closer`.
  template <class D>
  void within_radius(const Eigen::MatrixBase<D>& x, double r, std::vector<Neighbor>& out) const {
    validate(x, "KdTree::within_radius");
    if (std::isnan(r) || r < 0)
      check::fail("KdTree::within_radius", "r must be non-negative, got " + check::format_number(r));
    out.clear();
    RadiusVisitor v{out, r, r * r};
    search(x, v);
    std::sort(out.begin(), out.end(), closer);
  }

  /// Depth of the tree (a leaf alone has depth 1): O(log n) by the balance rule.
  int depth() const { return root_ < 0 ? 0 : depth(root_); }

private:
  struct Weighted {
    int index;
    double w2;  // squared weight
  };
  struct Node {
    int left = -1, right = -1, parent = -1;
    int split_dim = -1;
    double split = 0;
    int size = 0;    // points below
    int active = 0;  // active points below
    int leaf = -1;   // index into leaves_, or -1 for an inner node
  };
  struct Leaf {
    std::vector<int> ids;
    std::vector<double> coords;  // points as inserted, dim_ per point
    // Their keys, coordinate-major (keys[i * capacity + j] is coordinate i of slot j), so that
    // the lower bounds of a whole leaf are computed coordinate by coordinate in SIMD lanes.
    std::vector<double> keys;
    int capacity = 0;
    std::vector<std::uint8_t> active;
    int retry_at = 0;  // an unsplittable (all keys equal) leaf is retried when it doubles
  };

  struct NearestVisitor {
    Neighbor best;
    double radius2() const { return best.distance * best.distance; }
    void offer(int id, double d) {
      if (closer({id, d}, best)) best = {id, d};
    }
  };
  // Candidates come with their topology distance d; `exact` is called only when scale d (a
  // lower bound of the exact distance) could still beat the best one.
  template <class Exact>
  struct DominatingVisitor {
    Exact& exact;
    double inverse_scale;
    Neighbor best;
    double radius2() const {
      const double r = best.distance * inverse_scale;
      return r * r;
    }
    void offer(int id, double d) {
      if (d * (1.0 - relative_slack) > best.distance * inverse_scale) return;
      const Neighbor c{id, static_cast<double>(exact(id, best.distance))};
      if (closer(c, best)) best = c;
    }
  };
  struct KNearestVisitor {
    std::vector<Neighbor>& heap;  // max-heap under `closer`: the worst answer on top
    std::size_t k;
    double radius2() const {
      if (heap.size() < k) return std::numeric_limits<double>::infinity();
      return heap.front().distance * heap.front().distance;
    }
    void offer(int id, double d) {
      const Neighbor c{id, d};
      if (heap.size() < k) {
        heap.push_back(c);
        std::push_heap(heap.begin(), heap.end(), closer);
      } else if (closer(c, heap.front())) {
        std::pop_heap(heap.begin(), heap.end(), closer);
        heap.back() = c;
        std::push_heap(heap.begin(), heap.end(), closer);
      }
    }
  };
  struct RadiusVisitor {
    std::vector<Neighbor>& out;
    double r, r2;
    double radius2() const { return r2; }
    void offer(int id, double d) {
      if (d <= r) out.push_back({id, d});
    }
  };

  template <class D>
  void validate(const Eigen::MatrixBase<D>& x, const char* where) const {
    if (x.size() != dim_)
      check::fail(where, "x must have " + std::to_string(dim_) + " entries, got " + std::to_string(x.size()));
    check::finite(x, where, "x");
    for (const Weighted& q : quaternions_) {
      const int i = q.index;
      if (x(i) == 0 && x(i + 1) == 0 && x(i + 2) == 0 && x(i + 3) == 0)
        check::fail(where, "x has a zero quaternion block at " + std::to_string(i));
    }
  }

  void check_id(int id, const char* where) const {
    if (id < 0 || id >= size_)
      check::fail(where, "id " + std::to_string(id) + " out of range [0, " + std::to_string(size_) + ")");
  }

  const Leaf& leaf_of(int id) const {
    return leaves_[static_cast<std::size_t>(
        nodes_[static_cast<std::size_t>(leaf_of_[static_cast<std::size_t>(id)])].leaf)];
  }

  /// The key of x: angles wrapped into (-pi, pi], quaternion blocks normalised.
  template <class D>
  void make_key(const Eigen::MatrixBase<D>& x, double* key) const {
    for (int i = 0; i < dim_; ++i) key[i] = x(i);
    for (const Weighted& a : angles_) key[a.index] = wrap_angle(key[a.index]);
    if constexpr (detail::may_hold_quaternion<Point>)
    for (const Weighted& q : quaternions_) {
      double* b = key + q.index;
      const double norm = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
      for (int k = 0; k < 4; ++k) b[k] /= norm;
    }
  }

  double* box(int n) { return boxes_.data() + static_cast<std::size_t>(n) * 2 * static_cast<std::size_t>(dim_); }
  const double* box(int n) const {
    return boxes_.data() + static_cast<std::size_t>(n) * 2 * static_cast<std::size_t>(dim_);
  }

  /// A lower bound of the squared distance from a point of key q to any key in the box of node n
  /// (see the file comment for the three kinds of coordinates).
  double lower_bound2(int n, const double* q) const {
    const double* lo = box(n);
    const double* hi = lo + dim_;
    if (!blocks_.empty()) [[unlikely]]
      return block_sum_lower_bound2(lo, hi, q);
    double sum = 0.0;
    // Real and angle coordinates in one branch-free pass (it vectorises for a fixed Dim): the
    // direct gap max(lo - q, q - hi, 0), and for an angle the gap through the wrap,
    // min(q + 2 pi - hi, lo + 2 pi - q) (infinite for a real coordinate); the smaller one.
    constexpr int fixed = Dim;
    const int n_coords = Dim == Eigen::Dynamic ? dim_ : fixed;
    for (int i = 0; i < n_coords; ++i) sum += coordinate_bound2(lo, hi, q, i);
    if constexpr (detail::may_hold_quaternion<Point>)
    for (const Weighted& c : quaternions_) sum += quaternion_bound2(lo, hi, q, c);
    return sum;
  }

  // (w_i g_i)^2 for the gap g_i of a real or angle coordinate i to [lo_i, hi_i] (0 for the
  // coordinates of a quaternion block, whose w2_ is 0): the direct gap max(lo - q, q - hi, 0),
  // and for an angle the gap through the wrap, min(q + 2 pi - hi, lo + 2 pi - q) (infinite for a
  // real coordinate); the smaller one. Branch-free, so that the loop over a fixed Dim vectorises.
  KINOPLAN_ALWAYS_INLINE double coordinate_bound2(const double* lo, const double* hi, const double* q, int i) const {
    const auto u = static_cast<std::size_t>(i);
    const double direct = std::max(std::max(lo[i] - q[i], q[i] - hi[i]), 0.0);
    const double wrapped = std::min(q[i] + period_[u] - hi[i], lo[i] + period_[u] - q[i]);
    const double g = std::max(std::min(direct, wrapped) - slack_[u], 0.0);
    return w2_[u] * g * g;
  }

  // (w theta)^2 for the lower bound theta of the rotation angle from the quaternion block c of q
  // to the 4-D box.
  double quaternion_bound2(const double* lo, const double* hi, const double* q, const Weighted& c) const {
    double plus = 0.0, minus = 0.0;  // squared distances of q and of -q to the 4-D box
    for (int k = c.index; k < c.index + 4; ++k) {
      const double gp = std::max({lo[k] - q[k], q[k] - hi[k], 0.0});
      const double gm = std::max({lo[k] + q[k], -q[k] - hi[k], 0.0});
      plus += gp * gp;
      minus += gm * gm;
    }
    const double theta = 2.0 * std::sqrt(std::min(plus, minus)) - quaternion_slack;
    return theta > 0 ? c.w2 * theta * theta : 0.0;
  }

  // MetricCombination::block_sum: (sum over blocks of sqrt(the block's squared bound))^2.
  double block_sum_lower_bound2(const double* lo, const double* hi, const double* q) const {
    std::array<double, max_dim> part{};
    for (int i = 0; i < dim_; ++i) part[static_cast<std::size_t>(block_[static_cast<std::size_t>(i)])] += coordinate_bound2(lo, hi, q, i);
    if constexpr (detail::may_hold_quaternion<Point>)
    for (const Weighted& c : quaternions_)
      part[static_cast<std::size_t>(block_[static_cast<std::size_t>(c.index)])] += quaternion_bound2(lo, hi, q, c);
    double total = 0.0;
    for (std::size_t b = 0; b < blocks_.size(); ++b) total += std::sqrt(part[b]);
    return total * total;
  }

  /// Appends a key to the coordinate-major key block of a leaf, growing its capacity if full.
  void push_key(Leaf& leaf, const double* key) const {
    const int count = static_cast<int>(leaf.ids.size()) - 1;  // the slot of this key (ids pushed first)
    if (count >= leaf.capacity) {
      const int capacity = std::max({bucket_ + 1, 2 * leaf.capacity, count + 1});
      std::vector<double> grown(static_cast<std::size_t>(capacity) * static_cast<std::size_t>(dim_));
      for (int i = 0; i < dim_; ++i)
        for (int j = 0; j < count; ++j)
          grown[static_cast<std::size_t>(i * capacity + j)] = leaf.keys[static_cast<std::size_t>(i * leaf.capacity + j)];
      leaf.keys.swap(grown);
      leaf.capacity = capacity;
    }
    for (int i = 0; i < dim_; ++i) leaf.keys[static_cast<std::size_t>(i * leaf.capacity + count)] = key[i];
  }

  /// Offers the points of a leaf to the visitor. The exact (and dearer: wrap_angle, acos)
  /// Topology::distance runs only for the points whose lower bound on the keys does not already
  /// rule them out. That bound is exact up to rounding for real and angle coordinates (the short
  /// way round between wrapped keys is min(|p - q|, 2 pi - |p - q|)) and 2 min(|p - q|, |p + q|)
  /// for the rotation angle of a quaternion block.
  template <class D, class Visitor>
  void scan_leaf(const Leaf& leaf, const double* q, const Eigen::MatrixBase<D>& x, Visitor& v) const {
    const int count = static_cast<int>(leaf.ids.size());
    const std::size_t stride = static_cast<std::size_t>(leaf.capacity);
    for (int base = 0; base < count; base += batch) {
      const int m = std::min(batch, count - base);
      double sum[batch] = {};
      const double* keys = leaf.keys.data() + base;
      if (blocks_.empty()) [[likely]] {
        add_point_bounds2(reals_, angles_, quaternions_, keys, stride, q, m, sum);
      } else {
        // block_sum: each block's squared bound, square-rooted and summed, then squared.
        double total[batch] = {};
        for (const Coordinates& block : blocks_) {
          double part[batch] = {};
          add_point_bounds2(block.reals, block.angles, block.quaternions, keys, stride, q, m, part);
          for (int j = 0; j < m; ++j) total[j] += std::sqrt(part[j]);
        }
        for (int j = 0; j < m; ++j) sum[j] = total[j] * total[j];
      }
      for (int j = 0; j < m; ++j) {
        const std::size_t slot = static_cast<std::size_t>(base + j);
        if (sum[j] * (1.0 - relative_slack) <= v.radius2() && leaf.active[slot])
          v.offer(leaf.ids[slot], topology_.distance(PointMap(leaf.coords.data() + slot * static_cast<std::size_t>(dim_), dim_), x));
      }
    }
  }

  // Adds to sum[j] the squared lower bound of rho over the given coordinates from q to the key in
  // slot j (j < m) of a coordinate-major key block (`keys` at the batch's first slot, `stride`
  // slots per coordinate).
  static constexpr int batch = 32;
  static void add_point_bounds2(const std::vector<Weighted>& reals, const std::vector<Weighted>& angles,
                                const std::vector<Weighted>& quaternions, const double* keys, std::size_t stride,
                                const double* q, int m, double* sum) {
    for (const Weighted& c : reals) {
      const double* col = keys + static_cast<std::size_t>(c.index) * stride;
      const double qi = q[c.index];
      for (int j = 0; j < m; ++j) {
        const double d = col[j] - qi;
        sum[j] += c.w2 * d * d;
      }
    }
    for (const Weighted& c : angles) {
      const double* col = keys + static_cast<std::size_t>(c.index) * stride;
      const double qi = q[c.index];
      for (int j = 0; j < m; ++j) {
        const double e = std::abs(col[j] - qi);
        const double d = std::max(std::min(e, 2.0 * pi - e) - angle_slack, 0.0);
        sum[j] += c.w2 * d * d;
      }
    }
    if constexpr (detail::may_hold_quaternion<Point>)
    for (const Weighted& c : quaternions) {
      double plus[batch] = {}, minus[batch] = {};
      for (int k = c.index; k < c.index + 4; ++k) {
        const double* col = keys + static_cast<std::size_t>(k) * stride;
        const double qk = q[k];
        for (int j = 0; j < m; ++j) {
          plus[j] += (col[j] - qk) * (col[j] - qk);
          minus[j] += (col[j] + qk) * (col[j] + qk);
        }
      }
      for (int j = 0; j < m; ++j) {
        const double theta = std::max(2.0 * std::sqrt(std::min(plus[j], minus[j])) - quaternion_slack, 0.0);
        sum[j] += c.w2 * theta * theta;
      }
    }
  }

  template <class D, class Visitor>
  void search(const Eigen::MatrixBase<D>& x, Visitor& v) const {
    if (root_ < 0 || nodes_[static_cast<std::size_t>(root_)].active == 0) return;
    std::array<double, max_dim> key;
    make_key(x, key.data());
    descend(root_, key.data(), x, v);
  }

  template <class D, class Visitor>
  void descend(int n, const double* q, const Eigen::MatrixBase<D>& x, Visitor& v) const {
    const Node& node = nodes_[static_cast<std::size_t>(n)];
    if (node.leaf >= 0) {
      const Leaf& leaf = leaves_[static_cast<std::size_t>(node.leaf)];
      scan_leaf(leaf, q, x, v);
      return;
    }
    constexpr double infinity = std::numeric_limits<double>::infinity();
    int a = node.left, b = node.right;
    double la = nodes_[static_cast<std::size_t>(a)].active ? lower_bound2(a, q) : infinity;
    double lb = nodes_[static_cast<std::size_t>(b)].active ? lower_bound2(b, q) : infinity;
    if (lb < la) {
      std::swap(a, b);
      std::swap(la, lb);
    }
    // Nearer child first; the far one only if its bound can still beat the current radius.
    if (la < infinity && la * (1.0 - relative_slack) <= v.radius2()) descend(a, q, x, v);
    if (lb < infinity && lb * (1.0 - relative_slack) <= v.radius2()) descend(b, q, x, v);
  }

  int depth(int n) const {
    const Node& node = nodes_[static_cast<std::size_t>(n)];
    return node.leaf >= 0 ? 1 : 1 + std::max(depth(node.left), depth(node.right));
  }

  int new_node(int parent) {
    int n;
    if (!free_nodes_.empty()) {
      n = free_nodes_.back();
      free_nodes_.pop_back();
      nodes_[static_cast<std::size_t>(n)] = Node{};
    } else {
      n = static_cast<int>(nodes_.size());
      nodes_.emplace_back();
      boxes_.resize(boxes_.size() + 2 * static_cast<std::size_t>(dim_));
    }
    nodes_[static_cast<std::size_t>(n)].parent = parent;
    return n;
  }

  int new_leaf() {
    if (!free_leaves_.empty()) {
      const int l = free_leaves_.back();
      free_leaves_.pop_back();
      return l;
    }
    leaves_.emplace_back();
    return static_cast<int>(leaves_.size()) - 1;
  }

  /// Replaces the subtree at n by one built at medians from the same points.
  void rebuild(int n) {
    const int parent = nodes_[static_cast<std::size_t>(n)].parent;
    tmp_ids_.clear();
    tmp_coords_.clear();
    tmp_active_.clear();
    stack_.assign(1, n);
    while (!stack_.empty()) {
      const int m = stack_.back();
      stack_.pop_back();
      Node& node = nodes_[static_cast<std::size_t>(m)];
      if (node.leaf >= 0) {
        Leaf& leaf = leaves_[static_cast<std::size_t>(node.leaf)];
        tmp_ids_.insert(tmp_ids_.end(), leaf.ids.begin(), leaf.ids.end());
        tmp_coords_.insert(tmp_coords_.end(), leaf.coords.begin(), leaf.coords.end());
        tmp_active_.insert(tmp_active_.end(), leaf.active.begin(), leaf.active.end());
        leaf.ids.clear();  // keeps its capacity for reuse
        leaf.coords.clear();
        leaf.keys.clear();
        leaf.capacity = 0;
        leaf.active.clear();
        leaf.retry_at = 0;
        free_leaves_.push_back(node.leaf);
      } else {
        stack_.push_back(node.left);
        stack_.push_back(node.right);
      }
      free_nodes_.push_back(m);
    }
    const int count = static_cast<int>(tmp_ids_.size());
    tmp_keys_.resize(static_cast<std::size_t>(count) * static_cast<std::size_t>(dim_));
    for (int j = 0; j < count; ++j)
      make_key(Eigen::Map<const Eigen::VectorXd>(tmp_coords_.data() + static_cast<std::size_t>(j) * dim_, dim_),
               tmp_keys_.data() + static_cast<std::size_t>(j) * dim_);
    perm_.resize(static_cast<std::size_t>(count));
    std::iota(perm_.begin(), perm_.end(), 0);
    const int built = build(perm_.data(), count, parent);
    if (parent < 0) {
      root_ = built;
    } else {
      Node& p = nodes_[static_cast<std::size_t>(parent)];
      (p.left == n ? p.left : p.right) = built;
    }
  }

  const double* tmp_key(int j) const { return tmp_keys_.data() + static_cast<std::size_t>(j) * dim_; }

  int build(int* perm, int count, int parent) {
    const int n = new_node(parent);
    {
      double* lo = box(n);
      double* hi = lo + dim_;
      std::fill(lo, hi, std::numeric_limits<double>::infinity());
      std::fill(hi, hi + dim_, -std::numeric_limits<double>::infinity());
      int active = 0;
      for (int j = 0; j < count; ++j) {
        const double* k = tmp_key(perm[j]);
        for (int i = 0; i < dim_; ++i) {
          lo[i] = std::min(lo[i], k[i]);
          hi[i] = std::max(hi[i], k[i]);
        }
        active += tmp_active_[static_cast<std::size_t>(perm[j])];
      }
      Node& node = nodes_[static_cast<std::size_t>(n)];
      node.size = count;
      node.active = active;
    }
    // The widest coordinate in the metric's units.
    int split_dim = -1;
    double widest = 0.0;
    {
      const double* lo = box(n);
      for (int i = 0; i < dim_; ++i) {
        const double spread = split_scale_[static_cast<std::size_t>(i)] * (lo[dim_ + i] - lo[i]);
        if (spread > widest) {
          widest = spread;
          split_dim = i;
        }
      }
    }
    if (count <= bucket_ || split_dim < 0) {
      const int l = new_leaf();
      Leaf& leaf = leaves_[static_cast<std::size_t>(l)];
      leaf.retry_at = count > bucket_ ? 2 * count : 0;
      for (int j = 0; j < count; ++j) {
        const int t = perm[j];
        const int id = tmp_ids_[static_cast<std::size_t>(t)];
        leaf_of_[static_cast<std::size_t>(id)] = n;
        slot_of_[static_cast<std::size_t>(id)] = j;
        leaf.ids.push_back(id);
        leaf.active.push_back(tmp_active_[static_cast<std::size_t>(t)]);
        const double* c = tmp_coords_.data() + static_cast<std::size_t>(t) * dim_;
        leaf.coords.insert(leaf.coords.end(), c, c + dim_);
        push_key(leaf, tmp_key(t));
      }
      nodes_[static_cast<std::size_t>(n)].leaf = l;
      return n;
    }
    const int half = count / 2;
    std::nth_element(perm, perm + half, perm + count,
                     [&](int a, int b) { return tmp_key(a)[split_dim] < tmp_key(b)[split_dim]; });
    const double split = tmp_key(perm[half])[split_dim];
    const int left = build(perm, half, n);
    const int right = build(perm + half, count - half, n);
    Node& node = nodes_[static_cast<std::size_t>(n)];
    node.split_dim = split_dim;
    node.split = split;
    node.left = left;
    node.right = right;
    return n;
  }

  Topology topology_;
  int dim_;
  int bucket_;
  std::vector<Weighted> reals_, angles_, quaternions_;  // quaternions_: index = block start
  // MetricCombination::block_sum only (else empty): the coordinates of each block, and the
  // block of each coordinate.
  struct Coordinates {
    std::vector<Weighted> reals, angles, quaternions;
  };
  std::vector<Coordinates> blocks_;
  std::array<int, max_dim> block_{};
  std::vector<double> split_scale_;                     // per coordinate: weight for spreads
  // Per coordinate, for the branch-free box bound: squared weight (0 inside quaternion blocks,
  // which are bounded separately), period (2 pi for angles, infinity otherwise), slack.
  std::array<double, max_dim> w2_{}, period_{}, slack_{};

  std::vector<Node> nodes_;
  std::vector<double> boxes_;  // per node: lo[dim_], hi[dim_] of the keys below
  std::vector<Leaf> leaves_;
  std::vector<int> free_nodes_, free_leaves_;
  std::vector<int> leaf_of_, slot_of_;  // per id: its leaf node and slot
  int root_ = -1;
  int size_ = 0, active_size_ = 0;

  // Scratch of rebuild() (insertion may allocate; queries never do).
  std::vector<int> tmp_ids_, perm_, stack_;
  std::vector<double> tmp_coords_, tmp_keys_;
  std::vector<std::uint8_t> tmp_active_;
};

}  // namespace kinoplan::nn
