// kinoplan::math::sin / cos / sincos against long-double libm (64-bit mantissa: its own error is
// ~2^-11 of a double ulp, negligible here).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include <kinoplan/core/trig.hpp>

namespace {

/// |got - exact| in units of the double ulp at exact.
double ulps(double got, long double exact) {
  const double rounded = static_cast<double>(exact);
  const double magnitude = std::fabs(rounded);
  const double ulp = std::nextafter(magnitude, std::numeric_limits<double>::infinity()) - magnitude;
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / ulp);
}

struct WorstError {
  double sin = 0.0;
  double cos = 0.0;
  void add(double x) {
    double s = 0.0, c = 0.0;
    kinoplan::math::sincos(x, s, c);
    const long double exact_sin = std::sin(static_cast<long double>(x));
    const long double exact_cos = std::cos(static_cast<long double>(x));
    sin = std::max({sin, ulps(s, exact_sin), ulps(kinoplan::math::sin(x), exact_sin)});
    cos = std::max({cos, ulps(c, exact_cos), ulps(kinoplan::math::cos(x), exact_cos)});
  }
};

// The documented bounds of trig.hpp, which depend on whether the reduction can use FMA.
#if defined(__FMA__) || defined(__ARM_FEATURE_FMA)
constexpr double max_ulps = 1.5;
#else
constexpr double max_ulps = 2.5;
#endif

}  // namespace

TEST_CASE("math sin and cos are within the documented ulps on random arguments", "[trig]") {
  std::mt19937_64 rng(7);
  for (const double range : {0.7, 3.2, 40.0, 0.99 * kinoplan::math::reduction_limit}) {
    std::uniform_real_distribution<double> uniform(-range, range);
    WorstError worst;
    for (int i = 0; i < 200000; ++i) worst.add(uniform(rng));
    INFO("range " << range);
    CHECK(worst.sin < max_ulps);
    CHECK(worst.cos < max_ulps);
  }
}

TEST_CASE("math sin and cos keep relative accuracy next to multiples of pi over 2", "[trig]") {
  // There sin or cos is tiny and an inexact reduction would show as a large relative error.
  WorstError worst;
  const double half_pi = 1.5707963267948966;
  for (int k = -60000; k <= 60000; k += 7) {
    double x = k * half_pi;
    worst.add(x);
    for (int j = 0; j < 3; ++j) {
      x = std::nextafter(x, 1e6);
      worst.add(x);
    }
  }
  CHECK(worst.sin < max_ulps);
  CHECK(worst.cos < max_ulps);
}

TEST_CASE("math sin and cos handle special and large arguments like libm", "[trig]") {
  namespace m = kinoplan::math;
  CHECK(m::sin(0.0) == 0.0);
  CHECK(m::sin(-0.0) == 0.0);  // +0, not -0: documented in trig.hpp
  CHECK(m::cos(0.0) == 1.0);
  CHECK(std::isnan(m::sin(std::nan(""))));
  CHECK(std::isnan(m::cos(std::numeric_limits<double>::infinity())));
  double s = 0.0, c = 0.0;
  m::sincos(-std::numeric_limits<double>::infinity(), s, c);
  CHECK((std::isnan(s) && std::isnan(c)));
  for (const double x : {1e5, -3.3e7, 1e300}) {  // beyond the inline range: libm itself
    CHECK(m::sin(x) == std::sin(x));
    CHECK(m::cos(x) == std::cos(x));
  }
  // Odd and even symmetry hold exactly: the reduction and the polynomials are odd/even in x.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(0.0, 100.0);
  for (int i = 0; i < 10000; ++i) {
    const double x = uniform(rng);
    REQUIRE(m::sin(-x) == -m::sin(x));
    REQUIRE(m::cos(-x) == m::cos(x));
  }
}

TEST_CASE("batched sincos agrees with long double lane by lane", "[trig]") {
  std::mt19937_64 rng(9);
  for (const double range : {0.7, 3.2, 0.99 * kinoplan::math::reduction_limit}) {
    std::uniform_real_distribution<double> uniform(-range, range);
    double worst = 0.0;
    for (int trial = 0; trial < 50000; ++trial) {
      double x[7], s[7], c[7];
      for (double& v : x) v = uniform(rng);
      kinoplan::math::sincos_n(x, s, c, 7);  // one full batch and a padded tail of three
      for (int i = 0; i < 7; ++i) {
        worst = std::max({worst, ulps(s[i], std::sin(static_cast<long double>(x[i]))),
                          ulps(c[i], std::cos(static_cast<long double>(x[i])))});
      }
    }
    INFO("range " << range);
    CHECK(worst < 2.5);  // the reduction without FMA, documented in trig.hpp
  }
  // A lane beyond the inline range sends the batch to the scalar path, which defers to libm.
  const double x[4] = {0.1, 2e6, -0.3, 5.0};
  double s[4], c[4];
  kinoplan::math::sincos4(x, s, c);
  CHECK(s[1] == std::sin(2e6));
  CHECK(c[3] == Approx(std::cos(5.0)).epsilon(1e-15));
}
