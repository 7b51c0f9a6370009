// Seeding: jittered k^D per cell and Bridson's Poisson-disk sampling (exact minimum distance, coverage
// without holes of radius 2r, solids rejected).
#include <anydim/particles/metrics.hpp>
#include <anydim/particles/seeding.hpp>

#include "../support/dim.hpp"
#include <doctest/doctest.h>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
double nearest(const std::vector<Vec<D>>& s, const Vec<D>& y) {
  double best = 1e300;
  for (const auto& p : s)
    best = std::min(best, (p - y).squaredNorm());
  return std::sqrt(best);
}
template <int D>
struct Ball {
  Vec<D> c;
  double R;
  bool operator()(const Vec<D>& x) const { return (x - c).norm() < R; }
};
} // namespace

TEST_CASE_TEMPLATE("jittered seeding puts k^D particles in every cell, none in solids", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  IVec<D> n{};
  n.fill(4);
  n[0] = 6;
  const Lattice<D> grid(n, 0.25, Vec<D>::Constant(-1.0));
  const auto x = seed_jittered<D>(grid, JitterOptions{2, 1.0, 3});
  CHECK(x.size() == std::size_t(6 * std::pow(4, D - 1) * std::pow(2, D)));
  // One per sub-cell of width h/2 (stratified), hence variance/mean 0 at s = 2.
  const auto s = distribution_statistics<D>(grid, std::span<const Vec<D>>(x), 2);
  CHECK(s.max_count == 1);
  CHECK(s.empty == 0);
  const Ball<D> solid{Vec<D>::Constant(-0.5), 0.3};
  const auto y = seed_jittered<D>(grid, JitterOptions{3, 1.0, 3}, solid);
  int inside = 0;
  for (const auto& p : y)
    inside += solid(p);
  CHECK(inside == 0);
  CHECK(y.size() < std::size_t(6 * std::pow(4, D - 1) * std::pow(3, D)));
  CHECK_THROWS_AS(seed_jittered<D>(grid, JitterOptions{0, 1.0, 1}), input_error);
  CHECK_THROWS_AS(seed_jittered<D>(grid, JitterOptions{2, 1.5, 1}), input_error);
}

TEST_CASE_TEMPLATE("Poisson-disk samples keep distance r and leave no empty disk of radius 2r", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const double r = D == 2 ? 0.025 : 0.06;
  const Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Ones();
  const auto s = seed_poisson_disk<D>(lo, hi, PoissonDiskOptions{r, 30, 7});
  REQUIRE(s.size() > 500);
  double dmin = 1e300;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j)
      dmin = std::min(dmin, (s[i] - s[j]).norm());
  CHECK(dmin >= r); // exact: candidates closer than r are rejected by the comparison itself
  for (const auto& p : s) {
    CHECK(((p - lo).minCoeff() >= 0 && (hi - p).minCoeff() >= 0));
  }
  // Coverage: every y with B(y, r) inside the box has a sample within 2r (a guarantee, see the header).
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(r, 1 - r);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    Vec<D> y;
    for (int a = 0; a < D; ++a)
      y[a] = U(rng);
    worst = std::max(worst, nearest<D>(s, y));
  }
  CHECK(worst < 2 * r);
  CHECK(worst > 0.5 * r); // ... and the samples are not denser than they need to be
  // Blue noise is more uniform than random: counts in cells of width ~3r (about 10 samples each) have
  // variance/mean well below the Poisson value 1, whose sampling std over these >= 125 cells is <= 0.13
  // (measured: 0.18 in 2D, 0.30 in 3D).
  IVec<D> c{};
  c.fill(static_cast<int>(1.0 / (3 * r)));
  const auto st = distribution_statistics<D>(Lattice<D>(c, 1.0 / c[0]), std::span<const Vec<D>>(s), 1);
  CHECK(st.variance_to_mean < 0.5);
}

TEST_CASE("Poisson-disk sampling rejects solids and reaches regions cut off by them") {
  // A wall of solid across the middle of the box (x in [0.45, 0.55]) separates two fluid halves.
  const double r = 0.03;
  auto wall = [](const Vec2& x) { return x[0] > 0.45 && x[0] < 0.55; };
  const auto s = seed_poisson_disk<2>(Vec2::Zero(), Vec2::Ones(), PoissonDiskOptions{r, 30, 2}, wall);
  int in_wall = 0, left = 0, right = 0;
  for (const auto& p : s)
    in_wall += wall(p), left += p[0]<0.45, right += p[0]> 0.55;
  CHECK(in_wall == 0);
  CHECK(left > 100);
  CHECK(right > 100);
  double worst = 0;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) {
      const Vec2 y(r + (1 - 2 * r) * i / 100.0, r + (1 - 2 * r) * j / 100.0);
      if (std::abs(y[0] - 0.5) < 0.05 + r) continue; // B(y, r) must be outside the solid
      worst = std::max(worst, nearest<2>(s, y));
    }
  CHECK(worst < 2 * r);
  CHECK_THROWS_AS(seed_poisson_disk<2>(Vec2::Zero(), Vec2::Ones(), PoissonDiskOptions{0.0, 30, 1}),
                  input_error);
  CHECK_THROWS_AS(seed_poisson_disk<2>(Vec2::Zero(), Vec2(1, 0), PoissonDiskOptions{0.1, 30, 1}),
                  input_error);
}
