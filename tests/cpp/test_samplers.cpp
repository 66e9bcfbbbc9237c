// Samplers: the Halton sequence against its definition and its equidistribution; the random
// sampler for determinism, bounds and the moments of the uniform distributions.
#include <catch2/catch.hpp>

#include <kinoplan/core/sampler.hpp>

using namespace kinoplan;

TEST_CASE("radical inverse is the mirrored digit expansion", "[sampler]") {
  using H = HaltonSampler<Eigen::Vector2d>;
  CHECK(H::radical_inverse(1, 2) == 0.5);
  CHECK(H::radical_inverse(2, 2) == 0.25);
  CHECK(H::radical_inverse(3, 2) == 0.75);
  CHECK(H::radical_inverse(6, 2) == 0.375);  // 110 -> 0.011
  CHECK(H::radical_inverse(1, 3) == Approx(1.0 / 3));
  CHECK(H::radical_inverse(3, 3) == Approx(1.0 / 9));
  CHECK(H::radical_inverse(5, 3) == Approx(2.0 / 3 + 1.0 / 9));  // 12 -> 0.21
}

TEST_CASE("Halton points fill every cell of a grid evenly", "[sampler]") {
  // In base 2 and 3, the first 2^a 3^b points of the Halton sequence put exactly one point in each
  // of the 2^a x 3^b elementary boxes: cell (i mod 2^a, i mod 3^b) up to digit reversal, and by the
  // Chinese remainder theorem every pair occurs once. (1e-9 guards points on a cell boundary
  // computed a rounding error below it.)
  Topology t(2);
  t.set_real(0, 0, 1).set_real(1, 0, 1);
  HaltonSampler<Eigen::Vector2d> halton(t, 0);
  const int nx = 16, ny = 27, n = nx * ny;
  std::vector<int> counts(nx * ny, 0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p = halton.sample();
    const int cx = std::min(nx - 1, static_cast<int>(p(0) * nx + 1e-9));
    const int cy = std::min(ny - 1, static_cast<int>(p(1) * ny + 1e-9));
    ++counts[cy * nx + cx];
  }
  for (int c : counts) CHECK(c == 1);
}

TEST_CASE("Halton maps angles ininto the half-open interval from -pi to pi and is deterministic", "[sampler]") {
  Topology t(3);
  t.set_real(0, -2, 2).set_real(1, 0, 5).set_angle(2);
  HaltonSampler<Eigen::Vector3d> a(t), b(t);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d x = a.sample();
    CHECK(x == b.sample());
    CHECK(t.within_bounds(x));
    CHECK(x(2) > -pi);
    CHECK(x(2) <= pi);
  }
}

TEST_CASE("random sampler: same seed same sequence and uniform moments", "[sampler]") {
  Topology t(6);
  t.set_real(0, -3, 5).set_angle(1).set_quaternion(2);
  RandomSampler<Eigen::Matrix<double, 6, 1>> a(t, 42), b(t, 42), c(t, 43);
  const int n = 20000;
  double mean0 = 0, mean_w2 = 0;
  bool differs = false;
  for (int i = 0; i < n; ++i) {
    const auto x = a.sample();
    CHECK(x == b.sample());
    differs = differs || x != c.sample();
    REQUIRE(t.within_bounds(x));
    REQUIRE(x.tail<4>().norm() == Approx(1.0));
    mean0 += x(0) / n;
    mean_w2 += x(2) * x(2) / n;
  }
  CHECK(differs);
  // U[-3, 5]: mean 1, standard deviation 8/sqrt(12); allow 5 standard errors.
  CHECK(std::abs(mean0 - 1.0) < 5 * (8 / std::sqrt(12.0)) / std::sqrt(n));
  // Uniform on S^3: E[w^2] = 1/4, Var[w^2] = E[w^4] - 1/16 = 1/8 - 1/16 = 1/16.
  CHECK(std::abs(mean_w2 - 0.25) < 5 * 0.25 / std::sqrt(n));
}

TEST_CASE("samplers refuse unbounded coordinates", "[sampler]") {
  Topology t(2);
  t.set_real(0, 0, 1);
  CHECK_THROWS_AS(RandomSampler<Eigen::Vector2d>(t, 1), std::invalid_argument);
  CHECK_THROWS_AS(HaltonSampler<Eigen::Vector2d>(t), std::invalid_argument);
}
