// B-spline kernels of any degree and the tensor-product stencil (docs/design.md §1.4, eq. 9.23).
#include <anydim/kernel.hpp>

#include <doctest/doctest.h>

#include <random>

using namespace anydim;

namespace {
template <int N>
struct Deg {
  static constexpr int value = N;
};
// Closed forms of eq. 9.23 for reference.
double closed_form(int N, double t) {
  const double x = std::abs(t);
  switch (N) {
  case 1:
    return x < 1 ? 1 - x : 0;
  case 2:
    return x < 0.5 ? 0.75 - x * x : (x < 1.5 ? 0.5 * (1.5 - x) * (1.5 - x) : 0);
  case 3:
    return x < 1 ? 0.5 * x * x * x - x * x + 2.0 / 3.0 : (x < 2 ? (2 - x) * (2 - x) * (2 - x) / 6.0 : 0);
  default:
    return NAN;
  }
}
} // namespace

TEST_CASE_TEMPLATE("B-spline weights: partition of unity, linear reproduction, closed forms", T, Deg<1>,
                   Deg<2>, Deg<3>, Deg<4>, Deg<5>) {
  constexpr int N = T::value;
  using K = BSpline<N>;
  static_assert(Kernel1D<K>);
  std::mt19937 rng(N);
  std::uniform_real_distribution<double> U(-3.0, 7.0);
  for (int s = 0; s < 200; ++s) {
    const double x = U(rng);
    const int b = K::base(x);
    const double u = K::local(x, b);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    const auto w = K::template weights<0>(u);
    const auto dw = K::template weights<1>(u);
    double sum = 0, first = 0, dsum = 0, dfirst = 0;
    for (int k = 0; k <= N; ++k) {
      sum += w[k];
      first += w[k] * (b + k);
      dsum += dw[k];
      dfirst += dw[k] * (b + k);
      if (N <= 3) CHECK(w[k] == doctest::Approx(closed_form(N, x - (b + k))).epsilon(1e-13));
    }
    // Round-off bounds: sums of N+1 O(1) terms.
    CHECK(sum == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(first == doctest::Approx(x).epsilon(1e-13)); // reproduces linear functions exactly
    CHECK(std::abs(dsum) <= 1e-13);
    CHECK(dfirst == doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE_TEMPLATE("B-spline derivative weights match central finite differences", T, Deg<1>, Deg<2>, Deg<3>,
                   Deg<4>) {
  constexpr int N = T::value;
  using K = BSpline<N>;
  // Central differences of a degree-N polynomial: truncation O(eps^2 |w'''|), round-off
  // O(1e-16/eps); eps = 1e-5 gives ~1e-9 total, so 1e-7 is a safe bound.
  const double eps = 1e-5;
  for (double u : {0.1, 0.37, 0.5, 0.83}) {
    const auto wp = K::template weights<0>(u + eps), wm = K::template weights<0>(u - eps);
    const auto dw = K::template weights<1>(u);
    const auto dp = K::template weights<1>(u + eps), dm = K::template weights<1>(u - eps);
    const auto ddw = K::template weights<2>(u);
    for (int k = 0; k <= N; ++k) {
      CHECK(dw[k] == doctest::Approx((wp[k] - wm[k]) / (2 * eps)).epsilon(1e-7));
      if (N >= 2) CHECK(ddw[k] == doctest::Approx((dp[k] - dm[k]) / (2 * eps)).epsilon(1e-6));
    }
  }
}

TEST_CASE_TEMPLATE("B-spline of degree N is C^{N-1} across knots", T, Deg<2>, Deg<3>, Deg<4>) {
  constexpr int N = T::value;
  using K = BSpline<N>;
  // At u -> 1 of one span and u = 0 of the next, sample b+k+1 of the first equals sample b+k of the
  // next: value and derivatives up to N-1 agree; derivative N jumps.
  const auto w1 = K::template weights<0>(1.0), w0 = K::template weights<0>(0.0);
  const auto d1 = K::template weights<1>(1.0), d0 = K::template weights<1>(0.0);
  for (int k = 0; k < N; ++k) {
    CHECK(w1[k + 1] == doctest::Approx(w0[k]).epsilon(1e-14));
    CHECK(d1[k + 1] == doctest::Approx(d0[k]).epsilon(1e-14));
  }
  if constexpr (N >= 3) {
    const auto s1 = K::template weights<2>(1.0), s0 = K::template weights<2>(0.0);
    for (int k = 0; k < N; ++k)
      CHECK(s1[k + 1] == doctest::Approx(s0[k]).epsilon(1e-13));
  }
  // The N-th derivative jumps somewhere (otherwise the kernel would be a polynomial).
  const auto j1 = K::template weights<N>(0.999999999), j0 = K::template weights<N>(0.0);
  double jump = 0;
  for (int k = 0; k < N; ++k)
    jump = std::max(jump, std::abs(j1[k + 1] - j0[k]));
  CHECK(jump > 0.5);
}

TEST_CASE("Tensor stencil with a different degree per axis reproduces polynomials and their derivatives") {
  Lattice<3> lat({6, 7, 8}, 0.2, Vec3(0.1, -0.2, 0.3));
  const OrientationSet S = edge_set(0); // a psi_x-like component: staggered in x
  Field<3> f(lat, S, 2);
  // Degree (1,2,2) reproduces affine functions exactly (B-splines of any degree do).
  auto g = [](const Vec3& x) { return 0.5 + 1.5 * x[0] - 2.0 * x[1] + 0.25 * x[2]; };
  for_each_index<3>(IVec<3>{-2, -2, -2}, IVec<3>{f.extent(0) + 2, f.extent(1) + 2, f.extent(2) + 2},
                    [&](const IVec<3>& i) { f(i) = g(f.center(i)); });
  using St = TensorStencil<3, IVec<3>{1, 2, 2}>;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int s = 0; s < 100; ++s) {
    Vec3 x;
    for (int a = 0; a < 3; ++a)
      x[a] = lat.origin()[a] + U(rng) * lat.cells(a) * lat.h();
    REQUIRE(St::covers(f, x));
    const auto r = St::evaluate<2>(f, x);
    CHECK(r.value == doctest::Approx(g(x)).epsilon(1e-12));
    CHECK(r.gradient[0] == doctest::Approx(1.5).epsilon(1e-11));
    CHECK(r.gradient[1] == doctest::Approx(-2.0).epsilon(1e-11));
    CHECK(r.gradient[2] == doctest::Approx(0.25).epsilon(1e-11));
    CHECK(r.hessian.norm() <= 1e-9);
  }
  Field<3> tiny(lat, S, 0);
  CHECK_THROWS_AS((void)St::evaluate_checked<1>(tiny, lat.origin()), input_error);
}

TEST_CASE_TEMPLATE("Stencil gradient and Hessian match finite differences of the stencil value", T, Deg<1>,
                   Deg<2>, Deg<3>) {
  constexpr int N = T::value;
  Lattice<2> lat({5, 5}, 0.3);
  Field<2> f(lat, 0, 3);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1, 1);
  for (auto& v : f.storage())
    v = U(rng);
  using St = UniformStencil<2, N>;
  const Vec2 x(0.77, 0.61);
  const auto r = St::template evaluate<2>(f, x);
  // Step 1e-6 * h stays inside one knot span; central differences of a C^{N-1} piecewise polynomial.
  const double eps = 1e-6;
  for (int a = 0; a < 2; ++a) {
    Vec2 e = Vec2::Zero();
    e[a] = eps;
    const auto p = St::template evaluate<1>(f, x + e), m = St::template evaluate<1>(f, x - e);
    CHECK(r.gradient[a] == doctest::Approx((p.value - m.value) / (2 * eps)).epsilon(1e-6));
    if (N >= 2)
      for (int b = 0; b < 2; ++b)
        CHECK(r.hessian(a, b) == doctest::Approx((p.gradient[b] - m.gradient[b]) / (2 * eps)).epsilon(1e-5));
  }
}
