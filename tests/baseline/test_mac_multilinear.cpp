// Direct staggered multilinear interpolation: reproduces affine fields, clamps outside, and is
// pointwise divergent for discretely divergence-free data (eq. 9.25-9.26) -- the defect Curl-Flow fixes.
#include <anydim/baseline/mac_multilinear.hpp>

#include <doctest/doctest.h>

#include "../support/dim.hpp"
#include <random>

using namespace anydim;
using anydim::test::Dim;

TEST_CASE_TEMPLATE("MacMultilinear reproduces affine fields and clamps outside the samples", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  static_assert(VelocityFieldWithJacobian<MacMultilinear<D>>);
  IVec<D> n{};
  n.fill(6);
  Lattice<D> lat(n, 0.125);
  Eigen::Matrix<double, D, D> A = Eigen::Matrix<double, D, D>::Random();
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = A.row(a).dot(f.center(i)) + a; });
  }
  MacMultilinear<D> I(u);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(0.1, 0.65); // interior of every component's sample range
  for (int s = 0; s < 200; ++s) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
    const Vec<D> v = I.velocity(x);
    const auto J = I.jacobian(x);
    for (int a = 0; a < D; ++a) {
      CHECK(v[a] == doctest::Approx(A.row(a).dot(x) + a).epsilon(1e-12)); // linear reproduction
      for (int b = 0; b < D; ++b)
        CHECK(J(a, b) == doctest::Approx(A(a, b)).epsilon(1e-10));
    }
  }
  // Far outside: each component is the value at its clamped sample position, with zero derivative.
  Vec<D> far = Vec<D>::Constant(5.0);
  const Vec<D> vf = I.velocity(far);
  CHECK(std::isfinite(vf.norm()));
  CHECK(I.jacobian(far).norm() == 0.0);
}

TEST_CASE("multilinear interpolation of a discretely divergence-free field is pointwise divergent") {
  Lattice<2> lat({8, 8}, 1.0 / 8);
  PotentialField<2> psi(lat);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  psi[0].for_each([&](const IVec<2>& i) { psi[0](i) = U(rng); });
  const auto u = discrete_curl(psi);
  REQUIRE(max_divergence(u).max_abs <= 1e-12 * u.max_abs() / lat.h());
  MacMultilinear<2> I(u);
  double worst = 0;
  for (int s = 0; s < 500; ++s) {
    Vec2 x(0.1 + 0.8 * (s % 23) / 23.0, 0.1 + 0.8 * (s % 17) / 17.0);
    worst = std::max(worst, std::abs(I.jacobian(x).trace()));
  }
  // Analytic divergence du/dx + dv/dy = O(max|u|/h) for random data (eq. 9.26): at least 0.1 of it.
  CHECK(worst > 0.1 * u.max_abs() / lat.h());
}
