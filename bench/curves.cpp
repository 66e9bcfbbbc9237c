// `kinoplan-bench curves`: shortest-path queries of the curve families of Section 15.3 against
// OMPL's DubinsStateSpace and ReedsSheppStateSpace on the same random queries, measured in the
// same run. Balkcom-Mason curves exist in no other library: those rows report ours only.

#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <cmath>
#include <random>
#include <vector>

#include <kinoplan/curves/balkcom_mason.hpp>
#include <kinoplan/curves/dubins.hpp>
#include <kinoplan/curves/reeds_shepp.hpp>

#include "report.hpp"

namespace kinoplan::bench {
namespace {

namespace ob = ompl::base;
using curves::Pose;

/// Random start/goal pairs: positions uniform in [-extent, extent]^2, headings uniform.
std::vector<std::pair<Pose, Pose>> random_queries(int count, double extent, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> position(-extent, extent), heading(-kinoplan::pi, kinoplan::pi);
  std::vector<std::pair<Pose, Pose>> out(static_cast<std::size_t>(count));
  for (auto& [a, b] : out) {
    a = Pose(position(rng), position(rng), heading(rng));
    b = Pose(position(rng), position(rng), heading(rng));
  }
  return out;
}

/// The same queries as OMPL states, allocated before the timing starts.
class OmplQueries {
public:
  OmplQueries(ob::StateSpace& space, const std::vector<std::pair<Pose, Pose>>& queries) : space_(space) {
    for (const auto& [a, b] : queries) {
      starts_.push_back(make(a));
      goals_.push_back(make(b));
    }
  }
  ~OmplQueries() {
    for (ob::State* s : starts_) space_.freeState(s);
    for (ob::State* s : goals_) space_.freeState(s);
  }
  OmplQueries(const OmplQueries&) = delete;
  OmplQueries& operator=(const OmplQueries&) = delete;
  std::size_t size() const { return starts_.size(); }
  const ob::State* start(std::size_t i) const { return starts_[i]; }
  const ob::State* goal(std::size_t i) const { return goals_[i]; }

private:
  ob::State* make(const Pose& q) {
    ob::State* s = space_.allocState();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(q(0), q(1));
    se2->setYaw(q(2));
    return s;
  }
  ob::StateSpace& space_;
  std::vector<ob::State*> starts_, goals_;
};

/// Times `query(i)` over all queries, `repeats` times; returns queries per second (median) and
/// fills `values` with the answers of the last repeat.
template <class Query>
double queries_per_second(std::size_t count, int repeats, std::vector<double>& values, Query query) {
  values.assign(count, 0.0);
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    seconds.push_back(time_once([&] {
      for (std::size_t i = 0; i < count; ++i) values[i] = query(i);
    }));
  }
  return static_cast<double>(count) / median(seconds);
}

double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double out = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) out = std::max(out, std::fabs(a[i] - b[i]));
  return out;
}

Comparison row(const std::string& problem, const std::string& baseline, double ours, double theirs, int repeats,
               double agreement) {
  return Comparison{"curves", problem, "queries/s", baseline, ours, theirs, repeats, agreement};
}

/// Distance and shortest-path rows of one car family against an OMPL state space of the same
/// turning radius: ours(q0, q1) vs space.distance, and our path vs OMPL's path object.
template <class Space, class OurDistance, class OurPath, class TheirPath>
void compare_family(std::vector<Comparison>& rows, const std::string& name, Space& space,
                    const std::vector<std::pair<Pose, Pose>>& queries, int repeats, OurDistance our_distance,
                    OurPath our_path, TheirPath their_path) {
  const OmplQueries ompl(space, queries);
  std::vector<double> ours, theirs;
  const double our_rate = queries_per_second(queries.size(), repeats, ours,
                                             [&](std::size_t i) { return our_distance(queries[i].first, queries[i].second); });
  const double their_rate = queries_per_second(queries.size(), repeats, theirs,
                                               [&](std::size_t i) { return space.distance(ompl.start(i), ompl.goal(i)); });
  rows.push_back(row(name + " distance", "OMPL " + std::string(name) + "StateSpace::distance", our_rate, their_rate,
                     repeats, largest_difference(ours, theirs)));
  const double our_path_rate = queries_per_second(queries.size(), repeats, ours, [&](std::size_t i) {
    return our_path(queries[i].first, queries[i].second).length();
  });
  const double their_path_rate = queries_per_second(queries.size(), repeats, theirs,
                                                    [&](std::size_t i) { return their_path(ompl.start(i), ompl.goal(i)); });
  rows.push_back(row(name + " shortest path", "OMPL " + std::string(name) + "StateSpace path", our_path_rate,
                     their_path_rate, repeats, largest_difference(ours, theirs)));
}

}  // namespace

std::vector<Comparison> run_curves_suite(const Options& options) {
  const int count = std::max(1, static_cast<int>(std::lround(100000 * options.scale)));
  const int repeats = options.repeats;
  const auto queries = random_queries(count, 5.0, 20261213);
  std::vector<Comparison> rows;
  auto progress = [&](const char* what) {
    if (options.progress) std::cerr << "curves: " << what << "\n";
  };

  for (const double radius : {1.0}) {
    progress("Dubins");
    ob::DubinsStateSpace dubins_space(radius);
    compare_family(
        rows, "Dubins", dubins_space, queries, repeats,
        [radius](const Pose& a, const Pose& b) { return curves::dubins_distance(a, b, radius); },
        [radius](const Pose& a, const Pose& b) { return curves::dubins(a, b, radius); },
        [&](const ob::State* a, const ob::State* b) { return radius * dubins_space.dubins(a, b).length(); });

    progress("Reeds-Shepp");
    ob::ReedsSheppStateSpace reeds_shepp_space(radius);
    compare_family(
        rows, "ReedsShepp", reeds_shepp_space, queries, repeats,
        [radius](const Pose& a, const Pose& b) { return curves::reeds_shepp_distance(a, b, radius); },
        [radius](const Pose& a, const Pose& b) { return curves::reeds_shepp(a, b, radius); },
        [&](const ob::State* a, const ob::State* b) { return radius * reeds_shepp_space.reedsShepp(a, b).length(); });
  }

  progress("Balkcom-Mason");
  std::vector<double> times;
  const curves::DriveGeometry geometry{1.0, 1.0};
  Comparison time_row = row("Balkcom-Mason time", "", queries_per_second(queries.size(), repeats, times, [&](std::size_t i) {
                              return curves::balkcom_mason_time(queries[i].first, queries[i].second, geometry);
                            }),
                            0.0, repeats, 0.0);
  rows.push_back(time_row);
  rows.push_back(row("Balkcom-Mason path", "", queries_per_second(queries.size(), repeats, times, [&](std::size_t i) {
                       return curves::balkcom_mason(queries[i].first, queries[i].second, geometry).duration();
                     }),
                     0.0, repeats, 0.0));
  return rows;
}

}  // namespace kinoplan::bench
