// Reeds-Shepp curves (Section 15.3.2) against the geometry of the car (15.48), OMPL's
// ReedsSheppStateSpace, explicit competing paths, the word list of Figure 15.10 and the parameter
// ranges of Figure 15.7.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <kinoplan/curves/reeds_shepp.hpp>
#include <kinoplan/sim/simulate.hpp>

#include "curve_test_support.hpp"
#include "ompl_distance.hpp"
#include "sanitizer_scale.hpp"

using namespace kinoplan;
using curves::CurvePath;
using curves::Pose;
using curves::Segment;

namespace {

constexpr double half_pi = kinoplan::pi / 2;

/// Figure 15.10 with the cusp marks restored (SEED-NOTES), typed in from the notes: 46 words, then
/// the two that Sussmann and Tang eliminated.
const std::vector<std::string>& book_words() {
  static const std::vector<std::string> words{
      "L+|R-|L+",     "R+|L-|R+",                                                          // C|C|C
      "L+R+|L-",      "L-R-|L+",      "R+L+|R-",      "R-L-|R+",                           // CC|C
      "L+|R-L-",      "L-|R+L+",      "R+|L-R-",      "R-|L+R+",                           // C|CC
      "L+S+L+",       "L-S-L-",       "R+S+R+",       "R-S-R-",                            // CSC
      "L+S+R+",       "L-S-R-",       "R+S+L+",       "R-S-L-",                            //
      "L+R+|L-R-",    "L-R-|L+R+",    "R+L+|R-L-",    "R-L-|R+L+",                         // CC_b|C_bC
      "L+|R-L-|R+",   "L-|R+L+|R-",   "R+|L-R-|L+",   "R-|L+R+|L-",                        // C|C_bC_b|C
      "L+|R-S-R-",    "L-|R+S+R+",    "R+|L-S-L-",    "R-|L+S+L+",                         // C|C_{pi/2}SC
      "L+|R-S-L-",    "L-|R+S+L+",    "R+|L-S-R-",    "R-|L+S+R+",                         //
      "L+S+L+|R-",    "L-S-L-|R+",    "R+S+R+|L-",    "R-S-R-|L+",                         // CSC_{pi/2}|C
      "R+S+L+|R-",    "R-S-L-|R+",    "L+S+R+|L-",    "L-S-R-|L+",                         //
      "L+|R-S-L-|R+", "L-|R+S+L+|R-", "R+|L-S-R-|L+", "R-|L+S+R+|L-",                      // C|C_{pi/2}SC_{pi/2}|C
      "L-|R+|L-",     "R-|L+|R-"};                                                         // Sussmann-Tang
  return words;
}

bool is_sussmann_tang(const std::string& word) { return word == "L-|R+|L-" || word == "R-|L+|R-"; }

/// Two sums of the same segment lengths, computed in different places: equal up to rounding.
/// (Bit equality cannot be promised: where the target has FMA, the compiler contracts the
/// products with the sums differently in different inlining contexts.) Four ulp of the length.
bool same_sum(double a, double b) { return std::fabs(a - b) <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(std::fabs(a), std::fabs(b)); }

using OmplReedsShepp = curve_test::OmplDistance<ompl::base::ReedsSheppStateSpace>;

/// q expressed in the world when given in the frame of `frame` (the inverse of relative_pose).
Pose compose(const Pose& frame, const Pose& q) {
  const double c = std::cos(frame(2)), s = std::sin(frame(2));
  return {frame(0) + c * q(0) - s * q(1), frame(1) + s * q(0) + c * q(1), wrap_angle(frame(2) + q(2))};
}

/// The base word of a Reeds-Shepp word: C for L and R, S, and the cusps ("L+|R-S-L-" -> "C|CSC").
std::string base_word(const CurvePath& path) {
  std::string out;
  int previous = 0;
  for (const Segment& seg : path.segments()) {
    if (previous != 0 && seg.gear != previous) out += '|';
    out += seg.letter == 'S' ? 'S' : 'C';
    previous = seg.gear;
  }
  return out;
}

/// The parameter ranges of Figure 15.7, row by row in the order of (15.49) (SEED-NOTES: rows 7-9
/// are printed in another order, but their ranges are the same), with a tolerance of 1e-9.
bool in_figure_15_7_ranges(const CurvePath& path) {
  const std::string base = base_word(path);
  const double e = 1e-9, h = half_pi;
  auto a = [&](int k) { return path.segment(k).amount; };
  if (base == "C|C|C") return a(0) <= kinoplan::pi + e && a(1) <= kinoplan::pi + e && a(2) <= kinoplan::pi + e;
  if (base == "CC|C" || base == "C|CC") return a(1) <= h + e && a(0) <= a(1) + e && a(2) <= a(1) + e;
  if (base == "CSC") return a(0) <= h + e && a(2) <= h + e;
  if (base == "CC|CC" || base == "C|CC|C") return a(1) <= h + e && a(0) <= a(1) + e && a(3) <= a(1) + e;
  // C|C_{pi/2}SC, CSC_{pi/2}|C, C|C_{pi/2}SC_{pi/2}|C: first and last arcs in [0, pi/2].
  return a(0) <= h + e && a(path.size() - 1) <= h + e;
}

/// The checks every returned path must pass: it reaches the goal, its amounts are >= 0 (arcs at
/// most pi), it has at most two cusps, its word is one of Figure 15.10, and the fixed arcs of
/// the words with subscripts pi/2 and beta in (15.49) are exact. Returns "" or what failed.
std::string path_defect(const CurvePath& path, const Pose& q1, double radius) {
  static const std::set<std::string> words(book_words().begin(), book_words().end());
  if (path.family() != curves::Family::reeds_shepp) return "not a Reeds-Shepp path";
  if (!(curve_test::pose_error(path.endpoint(), q1, radius) <= 1e-9 * radius)) return "misses the goal";
  for (const Segment& seg : path.segments()) {
    if (!(seg.amount >= 0.0)) return "negative amount";
    if (seg.gear != 1 && seg.gear != -1) return "bad gear";
    if (seg.letter != 'S' && !(seg.amount <= kinoplan::pi + 1e-9)) return "arc longer than pi";
  }
  if (path.cusps() > 2) return "more than two cusps";
  if (words.count(path.word()) != 1) return "not a word of Figure 15.10";
  const std::string base = base_word(path);
  if ((base == "C|CSC" || base == "C|CSC|C") && path.segment(1).amount != half_pi) return "second arc is not pi/2";
  if ((base == "CSC|C" || base == "C|CSC|C") && path.segment(path.size() - 2).amount != half_pi)
    return "arc before the last is not pi/2";
  if ((base == "CC|CC" || base == "C|CC|C") && path.segment(1).amount != path.segment(2).amount)
    return "middle arcs differ";
  return "";
}

/// path_defect as a test assertion (the message is only built when it fails: the tests check
/// millions of paths).
void check_path(const CurvePath& path, const Pose& q0, const Pose& q1, double radius) {
  const std::string defect = path_defect(path, q1, radius);
  if (defect.empty()) return;
  INFO("query " << q0.transpose() << " -> " << q1.transpose() << " radius " << radius << " word " << path.word()
                << " endpoint " << path.endpoint().transpose());
  FAIL(defect);
}

/// Configurations where closed forms are fragile, in the normalised frame (multiplied by the
/// radius later): coincident, tiny displacements, pure turns and straight lines, headings at
/// +-pi and pi/2 multiples, and goals that put a circle vector exactly on a feasibility boundary
/// (|D| = 2, 4, sqrt 8, sqrt 20: zero-length straight segments, a middle arc of pi, ...).
std::vector<Pose> degenerate_goals() {
  const double p = kinoplan::pi, h = half_pi, tiny = 1e-12;
  std::vector<Pose> out{
      {0.0, 0.0, 0.0},       {0.0, 0.0, tiny},     {0.0, 0.0, -tiny},    {tiny, 0.0, 0.0},     {-tiny, 0.0, 0.0},
      {0.0, tiny, 0.0},      {tiny, tiny, tiny},   {3.0, 0.0, 0.0},      {-3.0, 0.0, 0.0},     {1e-9, 0.0, 0.0},
      {1.0, 1.0, h},         {1.0, -1.0, -h},      {-1.0, 1.0, -h},      {-1.0, -1.0, h},      {0.0, 2.0, p},
      {0.0, 2.0, -p},        {0.0, -2.0, p},       {0.0, -2.0, -p},      {0.0, 0.0, p},        {0.0, 0.0, -p},
      {0.0, 0.0, h},         {0.0, 0.0, -h},       {0.0, 0.0, p - tiny}, {0.0, 0.0, -p + tiny}, {2.0, 0.0, p},
      {-2.0, 0.0, p},        {4.0, 0.0, 0.0},      {0.0, 4.0, 0.0},      {0.0, 2.0, 0.0},      {0.0, -2.0, 0.0},
      {2.0, 2.0, 0.0},       {2.0, 2.0, p},        {1.0, 1.0, h + tiny}, {1.0, 1.0, h - tiny}, {1e6, 0.0, 0.0},
      {-1e6, 3.0, p},        {1e3, -1e3, 2.0},     {std::sin(1.0), 1.0 - std::cos(1.0), 1.0},
      {-std::sin(1.0), 1.0 - std::cos(1.0), -1.0}, {std::sqrt(8.0), 0.0, 0.0}, {0.0, std::sqrt(20.0) - 2.0, p},
  };
  // The endpoints of words with parameters on their boundaries: arcs of 0, pi/2 and pi, straight
  // segments of length 0, the middle arcs of CC|CC at pi/3 and of C|CC|C at pi/2.
  const std::vector<std::vector<Segment>> words{
      {{'L', 1, p}, {'R', -1, p}, {'L', 1, p}},
      {{'L', 1, 0.0}, {'R', -1, p}, {'L', 1, 0.0}},
      {{'L', 1, h}, {'R', -1, h}, {'L', -1, h}},
      {{'L', 1, 1.0}, {'R', 1, p / 3}, {'L', -1, p / 3}, {'R', -1, 1.0}},
      {{'L', 1, 0.5}, {'R', -1, h}, {'L', -1, h}, {'R', 1, 0.5}},
      {{'L', 1, 0.3}, {'R', -1, h}, {'S', -1, 0.0}, {'L', -1, 0.3}},
      {{'L', 1, 0.3}, {'R', -1, h}, {'S', -1, 0.0}, {'R', -1, 0.3}},
      {{'L', 1, 0.3}, {'R', -1, h}, {'S', -1, 0.0}, {'L', -1, h}, {'R', 1, 0.4}},
      {{'L', 1, h}, {'S', 1, 0.0}, {'R', 1, h}},
      {{'L', 1, h}, {'S', 1, 1.0}, {'L', 1, h}},
      {{'R', -1, h}, {'S', -1, 2.0}, {'R', -1, h}},
  };
  for (const auto& segments : words)
    out.push_back(CurvePath::car(curves::Family::reeds_shepp, Pose::Zero(), 1.0, segments).endpoint());
  return out;
}

/// A random path of up to five segments (letters, gears and amounts all random): a competitor
/// that the shortest path must never lose to. With `tiny`, amounts are log-uniform down to 1e-12
/// as well: goals next to the boundaries between words, where the closed forms are ill-conditioned.
CurvePath random_path(std::mt19937_64& rng, double radius, bool tiny) {
  std::uniform_int_distribution<int> count(1, 5), letter(0, 2), gear(0, 1), coin(0, 2);
  std::uniform_real_distribution<double> arc(0.0, kinoplan::pi), straight(0.0, 3.0), exponent(-12.0, 0.0);
  std::vector<Segment> segments(static_cast<std::size_t>(count(rng)));
  for (Segment& seg : segments) {
    seg.letter = "LRS"[letter(rng)];
    seg.gear = gear(rng) == 0 ? 1 : -1;
    const double amount = tiny && coin(rng) == 0 ? std::pow(10.0, exponent(rng)) : (seg.letter == 'S' ? straight(rng) : arc(rng));
    seg.amount = seg.letter == 'S' ? amount * radius : amount;
  }
  return CurvePath::car(curves::Family::reeds_shepp, Pose::Zero(), radius, segments);
}

}  // namespace

TEST_CASE("Reeds-Shepp: the words are the 48 of Figure 15.10", "[reeds_shepp]") {
  std::set<std::string> ours;
  for (int i = 0; i < curves::reeds_shepp_word_count; ++i) ours.insert(curves::reeds_shepp_word(i));
  const std::set<std::string> book(book_words().begin(), book_words().end());
  CHECK(book.size() == 48);
  CHECK(ours == book);
  // The last two are the words of Sussmann and Tang.
  CHECK(is_sussmann_tang(curves::reeds_shepp_word(46)));
  CHECK(is_sussmann_tang(curves::reeds_shepp_word(47)));
  // A word never has more than two cusps (count the '|').
  for (const std::string& word : book) CHECK(std::count(word.begin(), word.end(), '|') <= 2);
  CHECK_THROWS_AS(curves::reeds_shepp_word(48), kinoplan::invalid_argument);
  CHECK_THROWS_AS(curves::reeds_shepp_word(-1), kinoplan::invalid_argument);
}

TEST_CASE("Reeds-Shepp: simple cases have their geometric lengths", "[reeds_shepp]") {
  const Pose o = Pose::Zero();
  for (const double rho : {1.0, 0.3, 4.0}) {
    INFO("radius " << rho);
    CHECK(curves::reeds_shepp_distance(o, o, rho) == 0.0);
    // Straight lines, forward and in reverse: the length is the distance.
    for (const double d : {1e-9, 0.5, 3.0, 250.0}) {
      CHECK(curves::reeds_shepp_distance(o, Pose(d * rho, 0.0, 0.0), rho) == Approx(d * rho).epsilon(1e-13));
      CHECK(curves::reeds_shepp_distance(o, Pose(-d * rho, 0.0, 0.0), rho) == Approx(d * rho).epsilon(1e-13));
      const Pose start(1.0, -2.0, 0.7), ahead = compose(start, Pose(d * rho, 0.0, 0.0));
      // (compose rounds the coordinates near the start, |start| ~ 2, to ~1e-16)
      CHECK(curves::reeds_shepp_distance(start, ahead, rho) == Approx(d * rho).epsilon(1e-12).margin(1e-14));
      // A CSC word whose arcs vanish (which one is a tie of rounding). Not for the shortest
      // lines: rounded to ~1e-16, their goals are off the start's axis by 1e-16 / d radians.
      const CurvePath line = curves::reeds_shepp(start, ahead, rho);
      if (d >= 0.5) {
        CHECK(line.segment(1).letter == 'S');
        CHECK(line.segment(1).gear == 1);
        CHECK(line.segment(0).amount + line.segment(2).amount <= 1e-12);
      }
    }
    // Pure turns by a in (0, pi] on each of the four primitives L+, L-, R+, R-: length a rho.
    for (const double a : {1e-6, 0.3, half_pi, 2.5, kinoplan::pi}) {
      for (const char letter : {'L', 'R'})
        for (const int gear : {1, -1}) {
          const std::array<Segment, 1> turn{Segment{letter, gear, a}};
          const Pose goal = CurvePath::car(curves::Family::reeds_shepp, o, rho, turn).endpoint();
          INFO("turn " << letter << gear << " by " << a);
          const CurvePath path = curves::reeds_shepp(o, goal, rho);
          check_path(path, o, goal, rho);
          CHECK(path.length() == Approx(a * rho).epsilon(1e-12).margin(1e-15 * rho));
        }
    }
    // Quarter turn then straight: L+_{pi/2} S+_2 (a tie with L+S+R+ with a zero last arc).
    const Pose goal(rho, rho + 2.0, half_pi);
    CHECK(curves::reeds_shepp_distance(o, goal, rho) == Approx(half_pi * rho + 2.0).epsilon(1e-13));
    // Unlike the Dubins car (which needs more than a half circle), the Reeds-Shepp car moves
    // sideways at a cost that vanishes with the displacement (STLC, Section 15.4): a left-right
    // S-curve of two arcs a with 2 (1 - cos a) = eps, then straight back 2 sin a, is a valid path.
    for (const double eps : {1e-2, 1e-4, 1e-8}) {
      const double a = std::acos(1.0 - eps / 2.0), bound = (2.0 * a + 2.0 * std::sin(a)) * rho;
      const double d = curves::reeds_shepp_distance(o, Pose(0.0, eps * rho, 0.0), rho);
      CHECK(d <= bound + 1e-12 * rho);
      CHECK(d >= eps * rho);
    }
  }
}

TEST_CASE("Reeds-Shepp: 10^6 random queries reach the goal and never lose to OMPL", "[reeds_shepp]") {
  // 10^6 queries: the shortest path, the OMPL distance, and every word of reeds_shepp_all (about
  // 6.8 10^6 paths); about 11 s in a Release build.
  curve_test::RandomPoses poses(20261214, 5.0);
  long total = 0, ours_shorter = 0, all_checked = 0, words_checked = 0, sussmann_tang_optimal = 0;
  double worst_excess = 0.0, worst_error = 0.0;
  std::map<std::string, long> chosen, optimal;
  for (const double rho : {1.0, 0.4, 2.5}) {
    OmplReedsShepp ompl(rho);
    const int queries = (rho == 1.0 ? 600000 : 200000) / test_scale::query_divisor;
    for (int i = 0; i < queries; ++i) {
      const Pose q0 = poses(), q1 = poses();
      const CurvePath path = curves::reeds_shepp(q0, q1, rho);
      check_path(path, q0, q1, rho);
      worst_error = std::max(worst_error, curve_test::pose_error(path.endpoint(), q1, rho) / rho);
      const double ours = path.length(), theirs = ompl.distance(q0, q1);
      REQUIRE(same_sum(curves::reeds_shepp_distance(q0, q1, rho), ours));
      // Lower bounds: the straight-line distance, and |theta'| <= |u_s| / rho (15.48).
      REQUIRE(ours >= std::hypot(q1(0) - q0(0), q1(1) - q0(1)) * (1 - 1e-12));
      REQUIRE(ours >= rho * std::fabs(wrap_angle(q1(2) - q0(2))) * (1 - 1e-12));
      worst_excess = std::max(worst_excess, (ours - theirs) / rho);
      REQUIRE(ours <= theirs + 1e-9 * rho);
      if (ours < theirs - 1e-9 * rho) ++ours_shorter;  // a valid path: check_path passed
      ++chosen[path.word()];
      ++total;
      const auto all = curves::reeds_shepp_all(q0, q1, rho);
      REQUIRE(all.size() >= 1);
      // The same minimum (a tie of rounding may put another word first) and the same word.
      REQUIRE(same_sum(all[0].length(), ours));
      REQUIRE(std::any_of(all.begin(), all.end(), [&](const CurvePath& p) { return p.word() == path.word() && same_sum(p.length(), ours); }));
      std::set<std::string> seen;
      bool in_ranges = false, non_st_optimal = false, st_optimal = false;
      for (int k = 0; k < all.size(); ++k) {
        check_path(all[k], q0, q1, rho);
        REQUIRE(seen.insert(all[k].word()).second);  // each word at most once
        if (k > 0) REQUIRE(all[k - 1].length() <= all[k].length());
        if (all[k].length() <= ours + 1e-9 * rho) {
          ++optimal[all[k].word()];
          in_ranges = in_ranges || in_figure_15_7_ranges(all[k]);
          (is_sussmann_tang(all[k].word()) ? st_optimal : non_st_optimal) = true;
        }
        ++words_checked;
      }
      // Reeds and Shepp: some shortest path has its parameters in the ranges of Figure 15.7.
      if (!in_ranges) {
        INFO("query " << q0.transpose() << " -> " << q1.transpose() << " radius " << rho << " word " << path.word());
        FAIL("no shortest path has its parameters in the ranges of Figure 15.7");
      }
      // Sussmann and Tang: where their words are optimal, one of the 46 is optimal too.
      if (st_optimal) {
        ++sussmann_tang_optimal;
        REQUIRE(non_st_optimal);
      }
      ++all_checked;
    }
  }
  std::cout << "reeds_shepp: " << total << " random queries (largest endpoint error " << worst_error
            << " rho), ours shorter than OMPL by > 1e-9 rho in " << ours_shorter << ", largest excess over OMPL "
            << worst_excess << " rho; reeds_shepp_all checked on " << all_checked << " queries (" << words_checked
            << " paths), a Sussmann-Tang word optimal (tied) in " << sussmann_tang_optimal << "\n";
  std::cout << "reeds_shepp: words chosen as shortest:";
  for (const auto& [word, count] : chosen) std::cout << ' ' << word << '=' << count;
  std::cout << "\n";
  // Coverage: each of the 46 words is the shortest somewhere; the two of Sussmann and Tang never
  // are chosen (their ties go to the 46).
  for (const std::string& word : book_words()) {
    INFO("word " << word);
    if (is_sussmann_tang(word))
      CHECK(chosen.count(word) == 0);
    else
      CHECK(chosen[word] > 0);
    CHECK(optimal.count(word) == 1);  // all 48 are optimal somewhere (with ties)
  }
  CHECK(chosen.size() == 46);
}

TEST_CASE("Reeds-Shepp: degenerate configurations", "[reeds_shepp]") {
  for (const double rho : {1.0, 0.01, 100.0}) {
    OmplReedsShepp ompl(rho);
    for (const Pose& g : degenerate_goals()) {
      const Pose goal(g(0) * rho, g(1) * rho, g(2));
      // From the origin, and from a rotated and shifted start with headings near +-pi.
      for (const Pose& q0 : {Pose(0.0, 0.0, 0.0), Pose(5.0 * rho, -2.0 * rho, 3.0), Pose(-rho, 0.5 * rho, -kinoplan::pi)}) {
        const Pose q1 = compose(q0, goal);
        const CurvePath path = curves::reeds_shepp(q0, q1, rho);
        check_path(path, q0, q1, rho);
        const auto all = curves::reeds_shepp_all(q0, q1, rho);
        for (const CurvePath& other : all) check_path(other, q0, q1, rho);
        REQUIRE(same_sum(all[0].length(), path.length()));
        REQUIRE(same_sum(curves::reeds_shepp_distance(q0, q1, rho), path.length()));
        INFO("query " << q0.transpose() << " -> " << q1.transpose() << " word " << path.word() << " length "
                      << path.length() << " OMPL " << ompl.distance(q0, q1));
        // Far away (1e6 rho) both lose digits to the coordinates: compare relative to the length.
        CHECK(path.length() <= ompl.distance(q0, q1) + 1e-9 * std::max(rho, path.length()));
      }
    }
  }
  // Exact answers. (Goals within the tolerance, ~1e-10 rho, of the start may be reached by a
  // path of length 0; the loop above checks that they are reached within 1e-9 rho.)
  const Pose o = Pose::Zero();
  CHECK(curves::reeds_shepp_distance(o, Pose(1e-12, 0.0, 0.0), 1.0) <= 1e-12);
  CHECK(curves::reeds_shepp_distance(o, Pose(1e-6, 0.0, 0.0), 1.0) == Approx(1e-6).epsilon(1e-9));
  // Turning on the spot by a costs a: C|C|C turns the heading by t + w + v, its length (15.48).
  for (const double a : {1e-6, 0.1, 1.0, 2.0, kinoplan::pi}) {
    CHECK(curves::reeds_shepp_distance(o, Pose(0.0, 0.0, a), 1.0) == Approx(a).epsilon(1e-9));
    CHECK(curves::reeds_shepp_distance(o, Pose(0.0, 0.0, -a), 1.0) == Approx(a).epsilon(1e-9));
  }
  CHECK(curves::reeds_shepp_distance(o, Pose(0.0, 2.0, kinoplan::pi), 1.0) == Approx(kinoplan::pi));
  CHECK(curves::reeds_shepp_distance(o, Pose(0.0, 2.0, -kinoplan::pi), 1.0) == Approx(kinoplan::pi));
  CHECK(curves::reeds_shepp_distance(o, Pose(1.0, 1.0, half_pi), 1.0) == Approx(half_pi));
  CHECK(curves::reeds_shepp_distance(o, Pose(-1.0, 1.0, -half_pi), 1.0) == Approx(half_pi));
}

TEST_CASE("Reeds-Shepp: no explicit path between the same configurations is shorter", "[reeds_shepp]") {
  // Random concatenations of up to five primitives: the shortest path may not be longer.
  std::mt19937_64 rng(41);
  long shorter = 0, total = 0;
  for (const double rho : {1.0, 0.5, 3.0}) {
    for (int i = 0; i < 200000; ++i) {
      const CurvePath competitor = random_path(rng, rho, i % 2 == 1);
      const Pose goal = competitor.endpoint();
      const CurvePath path = curves::reeds_shepp(Pose::Zero(), goal, rho);
      check_path(path, Pose::Zero(), goal, rho);
      if (!(path.length() <= competitor.length() + 1e-9 * rho)) {
        INFO("goal " << goal.transpose() << " radius " << rho << ": " << path.word() << " " << path.length()
                     << " but " << competitor.word() << " " << competitor.length());
        FAIL("an explicit path is shorter");
      }
      if (path.length() < competitor.length() - 1e-9 * rho) ++shorter;
      ++total;
    }
  }
  std::cout << "reeds_shepp: " << total << " random explicit paths (half with amounts down to 1e-12), shorter than the shortest: 0; longer: " << shorter << "\n";
  CHECK(shorter > 0);
}

TEST_CASE("Reeds-Shepp: symmetries keep the length", "[reeds_shepp]") {
  curve_test::RandomPoses poses(5, 4.0);
  auto swap_lr = [](std::string word) {
    for (char& ch : word) ch = ch == 'L' ? 'R' : (ch == 'R' ? 'L' : ch);
    return word;
  };
  auto flip_gears = [](std::string word) {
    for (char& ch : word) ch = ch == '+' ? '-' : (ch == '-' ? '+' : ch);
    return word;
  };
  const Pose o = Pose::Zero();
  for (int i = 0; i < 100000; ++i) {
    const Pose g = poses(), q0 = poses(), q1 = poses();
    const double rho = 0.7;
    const auto all = curves::reeds_shepp_all(o, g, rho);
    const CurvePath path = all[0];
    const bool unique = all.size() < 2 || all[1].length() > path.length() + 1e-9;
    const double tol = 1e-12 * std::max(1.0, path.length());
    // Reflection y -> -y (and theta -> -theta): L and R exchanged, same length.
    const CurvePath mirrored = curves::reeds_shepp(o, Pose(g(0), -g(1), -g(2)), rho);
    REQUIRE(mirrored.length() == Approx(path.length()).margin(tol));
    if (unique) REQUIRE(mirrored.word() == swap_lr(path.word()));
    // Time flip x -> -x (and theta -> -theta): every gear reversed, same length.
    const CurvePath flipped = curves::reeds_shepp(o, Pose(-g(0), g(1), -g(2)), rho);
    REQUIRE(flipped.length() == Approx(path.length()).margin(tol));
    if (unique) REQUIRE(flipped.word() == flip_gears(path.word()));
    // Time reversal q0 <-> q1: the metric is symmetric.
    const double forward = curves::reeds_shepp_distance(q0, q1, rho), backward = curves::reeds_shepp_distance(q1, q0, rho);
    REQUIRE(forward == Approx(backward).margin(1e-12 * std::max(1.0, forward)));
    // Triangle inequality of the metric.
    REQUIRE(forward <= curves::reeds_shepp_distance(q0, g, rho) + curves::reeds_shepp_distance(g, q1, rho) + 1e-9);
  }
}

TEST_CASE("Reeds-Shepp: the vectorised solver agrees with the scalar one", "[reeds_shepp]") {
  curve_test::RandomPoses poses(17, 6.0);
  namespace rs = curves::detail::rs;
  for (int i = 0; i < 100000; ++i) {
    const Pose g = i < 5000 ? Pose(0.0, 0.0, poses()(2)) : poses();  // also goals on the spot
    rs::Solutions a, b;
    rs::solve(g, a);
    rs::solve_scalar(g, b);
    for (std::size_t slot = 0; slot < a.length.size(); ++slot) {
      const bool feasible = a.length[slot] < HUGE_VAL;
      const bool same = feasible == (b.length[slot] < HUGE_VAL) &&
                        (!feasible || (std::fabs(a.length[slot] - b.length[slot]) <= 1e-12 && std::fabs(a.t[slot] - b.t[slot]) <= 1e-12 &&
                                       std::fabs(a.u[slot] - b.u[slot]) <= 1e-12 && std::fabs(a.v[slot] - b.v[slot]) <= 1e-12));
      if (same) continue;
      INFO("goal " << g.transpose() << " word " << curves::reeds_shepp_word(rs::word_of_slot[slot]) << ": vectorised "
                   << a.length[slot] << " (" << a.t[slot] << ", " << a.u[slot] << ", " << a.v[slot] << "), scalar "
                   << b.length[slot] << " (" << b.t[slot] << ", " << b.u[slot] << ", " << b.v[slot] << ")");
      FAIL("the solvers disagree");
    }
  }
}

TEST_CASE("Reeds-Shepp: the controls drive the simple car to the goal", "[reeds_shepp]") {
  curve_test::RandomPoses poses(99, 4.0);
  for (int i = 0; i < 200; ++i) {
    const Pose q0 = poses(), q1 = poses();
    const double rho = 0.8;
    const CurvePath path = curves::reeds_shepp(q0, q1, rho);
    const auto car = path.matching_car();
    const auto trajectory = simulate_named(car, q0, path.controls(), "rk4", 2e-3);
    INFO("word " << path.word());
    REQUIRE(curve_test::pose_error(trajectory.final_state(), q1, rho) <= 1e-9 * rho);
  }
}

TEST_CASE("Reeds-Shepp: bad input", "[reeds_shepp][errors]") {
  const Pose o = Pose::Zero();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = HUGE_VAL;
  for (const double radius : {0.0, -1.0, nan, inf}) {
    CHECK_THROWS_AS(curves::reeds_shepp(o, o, radius), kinoplan::invalid_argument);
    CHECK_THROWS_AS(curves::reeds_shepp_all(o, o, radius), kinoplan::invalid_argument);
    CHECK_THROWS_AS(curves::reeds_shepp_distance(o, o, radius), kinoplan::invalid_argument);
  }
  CHECK_THROWS_WITH(curves::reeds_shepp(o, o, 0.0), Catch::Contains("reeds_shepp: radius must be positive"));
  CHECK_THROWS_WITH(curves::reeds_shepp_distance(Pose(nan, 0, 0), o, 1.0), Catch::Contains("q0"));
  CHECK_THROWS_WITH(curves::reeds_shepp_all(o, Pose(0, inf, 0), 1.0), Catch::Contains("q1"));
  CHECK_THROWS_WITH(curves::reeds_shepp(o, Pose(0, 0, -inf), 1.0), Catch::Contains("q1"));
}
