// Distribution metrics (§13.1, Fig. 13.4): sub-cell counts, histogram, empty sub-cells, variance/mean,
// and the per-particle local density estimate.
#include <anydim/particles/metrics.hpp>
#include <anydim/particles/seeding.hpp>

#include <doctest/doctest.h>

#include "../support/dim.hpp"
#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
Lattice<D> box_grid(int n) {
  IVec<D> c{};
  c.fill(n);
  return Lattice<D>(c, 1.0 / n);
}
template <int D>
std::vector<Vec<D>> uniform_random(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Vec<D>> x(n);
  for (auto& p : x)
    for (int a = 0; a < D; ++a)
      p[a] = U(rng);
  return x;
}
} // namespace

TEST_CASE_TEMPLATE("a lattice with one particle per sub-cell has variance/mean 0 and no empty sub-cells", T,
                   Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto grid = box_grid<D>(D == 2 ? 10 : 5);
  for (const double jitter : {0.0, 1.0}) { // regular lattice, and stratified: still one per sub-cell
    const auto x = seed_jittered<D>(grid, JitterOptions{3, jitter, 4});
    const auto s = distribution_statistics<D>(grid, std::span<const Vec<D>>(x), 3);
    const std::int64_t M = D == 2 ? 900 : 3375;
    CHECK(s.subcells == M);
    CHECK(s.particles == M);
    CHECK(s.empty == 0);
    CHECK(s.max_count == 1);
    CHECK(s.variance == 0.0);
    CHECK(s.variance_to_mean == 0.0);
    CHECK(s.histogram == std::vector<std::int64_t>{0, M});
  }
}

TEST_CASE_TEMPLATE("uniformly random particles have variance/mean close to 1 (Poisson)", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  // 2D: 32^2 cells x 9 = 9216 sub-cells at 4 per sub-cell; 3D: 12^3 x 27 = 46656 at 2 per sub-cell.
  // For Poisson counts of mean L over M sub-cells the sample variance has relative standard deviation
  // sqrt((2 + 1/L) / M): 0.015 (2D) and 0.0073 (3D), so 0.9 .. 1.1 is > 6 standard deviations.
  const auto grid = box_grid<D>(D == 2 ? 32 : 12);
  const double L = D == 2 ? 4 : 2;
  const auto cs = subcell_counts<D>(
      grid, std::span<const Vec<D>>(uniform_random<D>(std::size_t(L * (D == 2 ? 9216 : 46656)), 5)), 3);
  const auto s = count_statistics(cs);
  CHECK(s.mean == doctest::Approx(L).epsilon(1e-12));
  CHECK(s.variance_to_mean >= 0.9);
  CHECK(s.variance_to_mean <= 1.1);
  // The histogram sums to the number of sub-cells and its first moment to the number of particles.
  std::int64_t cells = 0, parts = 0;
  for (std::size_t c = 0; c < s.histogram.size(); ++c)
    cells += s.histogram[c], parts += std::int64_t(c) * s.histogram[c];
  CHECK(cells == s.subcells);
  CHECK(parts == s.particles);
  CHECK(s.histogram[0] == s.empty);
  CHECK(s.histogram.back() > 0);
  // Poisson: the empty fraction is about exp(-L) (0.018 in 2D, 0.135 in 3D), within 20 %.
  CHECK(double(s.empty) / s.subcells == doctest::Approx(std::exp(-L)).epsilon(0.2));
  CHECK(cs.outside == 0);
}

TEST_CASE("clustered particles have variance/mean well above 1") {
  // All particles in the left half: half the sub-cells are empty, the others hold twice the mean.
  const auto grid = box_grid<2>(16);
  auto x = uniform_random<2>(20000, 8);
  for (auto& p : x)
    p[0] *= 0.5;
  const auto s = distribution_statistics<2>(grid, std::span<const Vec2>(x), 3);
  // counts ~ 2L on half the cells, 0 on the rest: variance ~ L^2 + 2L / 2 -> variance/mean ~ L + 1 ~ 10.
  CHECK(s.variance_to_mean > 5.0);
  CHECK(s.empty >= s.subcells / 2);
}

TEST_CASE("particles outside the box and on its upper faces") {
  const auto grid = box_grid<2>(2);
  std::vector<Vec2> x{Vec2(1.0, 1.0), Vec2(0.0, 0.0), Vec2(1.2, 0.5), Vec2(-0.1, 0.5)};
  const auto c = subcell_counts<2>(grid, std::span<const Vec2>(x), 3);
  CHECK(c.outside == 2);
  CHECK(c.counted() == 2);
  CHECK(c.count.back() == 1); // the upper corner belongs to the last sub-cell
  CHECK(c.count.front() == 1);
  CHECK_THROWS_AS(subcell_counts<2>(grid, std::span<const Vec2>(x), 0), input_error);
  x.push_back(Vec2(std::nan(""), 0.5));
  CHECK_THROWS_AS(subcell_counts<2>(grid, std::span<const Vec2>(x), 3), input_error);
}

TEST_CASE_TEMPLATE("local density is 1 on average for uniform particles, walls included", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const std::size_t n = D == 2 ? 20000 : 40000;
  const double R = D == 2 ? 0.05 : 0.1;
  const auto x = uniform_random<D>(n, 12);
  const auto rho = local_density<D>(std::span<const Vec<D>>(x), Vec<D>::Zero(), Vec<D>::Ones(), R);
  // E[rho_i] = 1 exactly (wall-corrected kernel mass). Each rho_i averages ~ n R^D (50 / 40) weighted
  // neighbours, std ~ 0.1-0.15; the means below are over >= 2000 particles with neighbourhoods
  // overlapping ~50-fold, std ~ 0.02.
  double wall = 0, inner = 0;
  int nw = 0, ni = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::min(x[i].minCoeff(), 1.0 - x[i].maxCoeff());
    if (d < 0.5 * R)
      wall += rho[i], ++nw;
    else if (d > R)
      inner += rho[i], ++ni;
  }
  CHECK(nw > 1000);
  CHECK(wall / nw == doctest::Approx(1.0).epsilon(0.06));
  CHECK(inner / ni == doctest::Approx(1.0).epsilon(0.06));
}

TEST_CASE("local density follows a density contrast") {
  // 3/4 of the particles in the left half, 1/4 in the right: densities 1.5 and 0.5 of the mean.
  auto x = uniform_random<2>(24000, 13);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i][0] = (i % 4 ? 0.0 : 0.5) + 0.5 * x[i][0];
  const auto rho = local_density<2>(std::span<const Vec2>(x), Vec2::Zero(), Vec2::Ones(), 0.04);
  double left = 0, right = 0;
  int nl = 0, nr = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i][0] < 0.4) left += rho[i], ++nl;
    if (x[i][0] > 0.6) right += rho[i], ++nr;
  }
  CHECK(left / nl == doctest::Approx(1.5).epsilon(0.05));
  CHECK(right / nr == doctest::Approx(0.5).epsilon(0.08));
  CHECK_THROWS_AS(local_density<2>(std::span<const Vec2>(x), Vec2::Zero(), Vec2::Ones(), 0.0), input_error);
}
