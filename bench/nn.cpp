// `kinoplan-bench nn`: nearest-neighbour search for the sampling-based planners, kinoplan's
// incremental kd-tree (include/kinoplan/nn/kdtree.hpp) against OMPL's GNAT, the structure OMPL's
// planners use by default, on the same points and queries. Both structures are handed the same
// metric, Topology::distance on the same Eigen vectors (OMPL through a std::function, as its
// planners call it), so the comparison is of the search structure. A linear scan is the
// baseline every structure must beat.
//
// Each space: N points inserted one at a time (as a planner inserts a node per iteration), then
// nearest and 10-nearest queries at fresh random states. Rows report operations per second
// (median over the repeats) and ours / theirs; "agreement" is the largest difference between the
// distances found (0: both exact).

#include <ompl/datastructures/NearestNeighborsGNAT.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <kinoplan/core/topology.hpp>
#include <kinoplan/nn/kdtree.hpp>

#include "report.hpp"

namespace kinoplan::bench {
namespace {

Comparison nn_row(const std::string& problem, const std::string& metric, const std::string& baseline, double ours,
                  double theirs, int repeats, double agreement) {
  return Comparison{"nn", problem, metric, baseline, ours, theirs, repeats, agreement};
}

/// Uniform states of `topology`: reals in [-extent, extent], angles in (-pi, pi].
template <class Vec>
std::vector<Vec> uniform_states(const Topology& topology, int count, double extent, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> real(-extent, extent), angle(-pi, pi);
  std::vector<Vec> out(static_cast<std::size_t>(count), Vec::Zero(topology.dim()));
  for (Vec& x : out)
    for (int i = 0; i < topology.dim(); ++i) x(i) = topology.is_angle(i) ? angle(rng) : real(rng);
  return out;
}

template <int Dim>
void compare_space(std::vector<Comparison>& rows, const std::string& space, const Topology& topology, int n,
                   int query_count, int repeats, const std::function<void(const std::string&)>& progress) {
  using Vec = Eigen::Matrix<double, Dim, 1>;
  using Gnat = ompl::NearestNeighborsGNAT<const Vec*>;
  using GnatNts = ompl::NearestNeighborsGNATNoThreadSafety<const Vec*>;
  const std::vector<Vec> points = uniform_states<Vec>(topology, n, 10.0, 20261214 + static_cast<std::uint64_t>(n));
  const std::vector<Vec> queries = uniform_states<Vec>(topology, query_count, 10.0, 7 + static_cast<std::uint64_t>(n));
  const auto distance = [&topology](const Vec* const& a, const Vec* const& b) { return topology.distance(*a, *b); };
  const std::string problem = space + " N=" + std::to_string(n);
  progress(problem);

  // --- build by incremental insertion ---------------------------------------------------------
  std::vector<double> ours_s, gnat_s, nts_s;
  nn::KdTree<Dim> tree(topology);
  Gnat gnat;
  GnatNts nts;
  for (int r = 0; r < repeats; ++r) {
    tree.clear();
    ours_s.push_back(time_once([&] {
      for (const Vec& p : points) tree.add(p);
    }));
    gnat.clear();
    gnat.setDistanceFunction(distance);
    gnat_s.push_back(time_once([&] {
      for (const Vec& p : points) gnat.add(&p);
    }));
    nts.clear();
    nts.setDistanceFunction(distance);
    nts_s.push_back(time_once([&] {
      for (const Vec& p : points) nts.add(&p);
    }));
  }
  const double inserts = static_cast<double>(n);
  rows.push_back(nn_row(problem + " build", "inserts/s", "OMPL NearestNeighborsGNAT", inserts / median(ours_s),
                        inserts / median(gnat_s), repeats, 0.0));
  rows.push_back(nn_row(problem + " build", "inserts/s", "OMPL NearestNeighborsGNATNoThreadSafety",
                        inserts / median(ours_s), inserts / median(nts_s), repeats, 0.0));

  // --- nearest ------------------------------------------------------------------------------------
  const std::size_t qn = queries.size();
  std::vector<double> ours_d(qn), gnat_d(qn), nts_d(qn);
  auto rate = [&](auto&& one) {
    std::vector<double> seconds;
    for (int r = 0; r < repeats; ++r)
      seconds.push_back(time_once([&] {
        for (std::size_t i = 0; i < qn; ++i) one(i);
      }));
    return static_cast<double>(qn) / median(seconds);
  };
  auto largest_difference = [](const std::vector<double>& a, const std::vector<double>& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
    return worst;
  };
  const double ours_rate = rate([&](std::size_t i) { ours_d[i] = tree.nearest(queries[i]).distance; });
  const double gnat_rate = rate([&](std::size_t i) { gnat_d[i] = distance(gnat.nearest(&queries[i]), &queries[i]); });
  const double nts_rate = rate([&](std::size_t i) { nts_d[i] = distance(nts.nearest(&queries[i]), &queries[i]); });
  rows.push_back(nn_row(problem + " nearest", "queries/s", "OMPL NearestNeighborsGNAT", ours_rate, gnat_rate,
                        repeats, largest_difference(ours_d, gnat_d)));
  rows.push_back(nn_row(problem + " nearest", "queries/s", "OMPL NearestNeighborsGNATNoThreadSafety", ours_rate,
                        nts_rate, repeats, largest_difference(ours_d, nts_d)));

  // The linear scan on a subset of the queries (it is slow). The queries are independent and
  // identically distributed, so its rate compares with our rate over all of them; the answers
  // are compared on the subset.
  const std::size_t brute_count = std::max<std::size_t>(1, std::min<std::size_t>(qn, 2000000 / points.size()));
  std::vector<double> brute_d(brute_count);
  std::vector<double> brute_s;
  for (int r = 0; r < repeats; ++r) {
    brute_s.push_back(time_once([&] {
      for (std::size_t i = 0; i < brute_count; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (const Vec& p : points) best = std::min(best, topology.distance(p, queries[i]));
        brute_d[i] = best;
      }
    }));
  }
  ours_d.resize(brute_count);
  rows.push_back(nn_row(problem + " nearest", "queries/s", "linear scan (Topology::distance)", ours_rate,
                        static_cast<double>(brute_count) / median(brute_s), repeats,
                        largest_difference(ours_d, brute_d)));

  // --- 10 nearest ---------------------------------------------------------------------------------
  constexpr int k = 10;
  std::vector<nn::Neighbor> ours_k;
  ours_k.reserve(k);
  std::vector<const Vec*> theirs_k;
  std::vector<double> ours_k_d(qn), gnat_k_d(qn);
  const double ours_k_rate = rate([&](std::size_t i) {
    tree.k_nearest(queries[i], k, ours_k);
    ours_k_d[i] = ours_k.back().distance;
  });
  const double gnat_k_rate = rate([&](std::size_t i) {
    nts.nearestK(&queries[i], k, theirs_k);
    double worst = 0;
    for (const Vec* p : theirs_k) worst = std::max(worst, distance(p, &queries[i]));
    gnat_k_d[i] = worst;
  });
  rows.push_back(nn_row(problem + " 10-nearest", "queries/s", "OMPL NearestNeighborsGNATNoThreadSafety",
                        ours_k_rate, gnat_k_rate, repeats, largest_difference(ours_k_d, gnat_k_d)));
}

}  // namespace

std::vector<Comparison> run_nn_suite(const Options& options) {
  const int query_count = std::max(1, static_cast<int>(std::lround(20000 * options.scale)));
  auto progress = [&](const std::string& what) {
    if (options.progress) std::cerr << "nn: " << what << " (" << options.repeats << " repeats)\n";
  };
  std::vector<Comparison> rows;

  // SE(2) with a heading weight, as a car planner measures it.
  Topology se2(3);
  se2.set_angle(2).set_weight(2, 2.0);
  // 6-D: a car with three trailers, R^2 x (S^1)^4.
  Topology trailers(6);
  for (int i = 2; i < 6; ++i) trailers.set_angle(i).set_weight(i, 1.5);

  for (const int n : {10000, 100000}) {
    compare_space<3>(rows, "SE(2)", se2, n, query_count, options.repeats, progress);
    compare_space<6>(rows, "R^2 x (S^1)^4", trailers, n, query_count, options.repeats, progress);
  }
  return rows;
}

}  // namespace kinoplan::bench
