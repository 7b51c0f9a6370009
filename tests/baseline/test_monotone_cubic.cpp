// Monotone cubic (Fritsch-Carlson) interpolation of face velocities: exact for linear data, bounded by
// the cell's corner samples, monotone where the construction guarantees it, continuous everywhere --
// including the secant-sign-change case where a Jet-style Catmull-Rom clamp jumps.
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/baseline/monotone_cubic.hpp>

#include <doctest/doctest.h>

#include "../support/dim.hpp"
#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D>
Lattice<D> test_lattice(int n = 6, double h = 0.125) {
  IVec<D> c{};
  c.fill(n);
  return Lattice<D>(c, h);
}

// Corner samples of the cell of f's sample lattice that contains x (x inside the sample range).
template <int D>
std::pair<double, double> corner_bounds(const Field<D>& f, const Vec<D>& x) {
  IVec<D> base{};
  for (int a = 0; a < D; ++a) {
    const double xi =
        (x[a] - f.lattice().origin()[a]) / f.lattice().h() - (contains(f.orientation(), a) ? 0.5 : 0.0);
    base[a] = std::clamp(static_cast<int>(std::floor(xi)), 0, f.extent(a) - 2);
  }
  double lo = 1e300, hi = -1e300;
  IVec<D> one{};
  one.fill(2);
  for_each_index<D>(one, [&](const IVec<D>& k) {
    IVec<D> i{};
    for (int a = 0; a < D; ++a)
      i[a] = base[a] + k[a];
    lo = std::min(lo, f(i));
    hi = std::max(hi, f(i));
  });
  return {lo, hi};
}

// Jet's (fluid-engine-dev) "monotonic Catmull-Rom": central slopes zeroed when their sign disagrees
// with the interval's secant -- a per-interval rule whose switch depends on the secant's sign.
struct JetCatmullRomSlopes {
  template <class T>
  static std::pair<T, T> slopes(const T& fm, const T& f0, const T& f1, const T& f2) {
    T d1 = 0.5 * (f1 - fm), d2 = 0.5 * (f2 - f0);
    const T D1 = f1 - f0;
    auto sgn = [](double v) { return (v > 0) - (v < 0); };
    if (std::abs(D1.v) < 1e-300) d1 = d2 = T{};
    if (sgn(D1.v) != sgn(d1.v)) d1 = T{};
    if (sgn(D1.v) != sgn(d2.v)) d2 = T{};
    return {d1, d2};
  }
};
} // namespace

TEST_CASE_TEMPLATE("MonotoneCubic reproduces linear data exactly, value and Jacobian", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  static_assert(VelocityFieldWithJacobian<MonotoneCubic<D>>);
  const auto lat = test_lattice<D>();
  Eigen::Matrix<double, D, D> A = Eigen::Matrix<double, D, D>::Random();
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = A.row(a).dot(f.center(i)) + 0.5 * a; });
  }
  MonotoneCubic<D> I(u);
  std::mt19937 rng(11);
  // Inside every component's sample range (cell centres 1/16 .. 11/16 along the other axes); the end
  // intervals use linearly extrapolated neighbours, so they are exact too.
  std::uniform_real_distribution<double> U(0.0626, 0.6874);
  for (int s = 0; s < 300; ++s) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
    const Vec<D> v = I.velocity(x);
    const auto J = I.jacobian(x);
    for (int a = 0; a < D; ++a) {
      // Hermite weights sum to 1 and every slope equals the secant: round-off of O(10) ulps of |u| <= 2.
      CHECK(std::abs(v[a] - (A.row(a).dot(x) + 0.5 * a)) <= 1e-13);
      for (int b = 0; b < D; ++b)
        CHECK(std::abs(J(a, b) - A(a, b)) <= 1e-11); // ulps / h
    }
  }
}

TEST_CASE_TEMPLATE("MonotoneCubic never overshoots the corner samples of its cell", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>();
  FaceField<D> u(lat);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = U(rng) * U(rng) * 3; }); // rough data: many extrema
  }
  MonotoneCubic<D> I(u);
  std::uniform_real_distribution<double> X(0.0626, 0.6874);
  double worst = 0;
  int samples = 0;
  for (int s = 0; s < 400; ++s) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = X(rng);
    for (int a = 0; a < D; ++a) {
      const auto [lo, hi] = corner_bounds<D>(normal_component(u, a), x);
      const double v = I.velocity(x)[a];
      worst = std::max({worst, lo - v, v - hi});
      ++samples;
    }
  }
  // Each 1D step is a convex-like monotone Hermite between its two samples; round-off only (|f| <= 3).
  CHECK(samples == 400 * D);
  CHECK(worst <= 1e-14);
}

TEST_CASE_TEMPLATE("MonotoneCubic is monotone along every axis for monotone separable data", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>(7, 1.0 / 7);
  // Per-axis increasing sequences with very uneven steps (the limiter is active), combined as a sum
  // plus a positive product: monotone in every index.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(0, 1);
  std::array<std::vector<double>, D> p, q;
  for (int a = 0; a < D; ++a) {
    double s = 0, r = 0.1;
    for (int k = 0; k < 9; ++k) {
      s += std::pow(U(rng), 6) * 4;
      r += std::pow(U(rng), 6);
      p[a].push_back(s);
      q[a].push_back(r);
    }
  }
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) {
      double sum = 0, prod = 1;
      for (int b = 0; b < D; ++b)
        sum += p[b][i[b]], prod *= q[b][i[b]];
      f(i) = sum + (a + 1) * prod;
    });
  }
  MonotoneCubic<D> I(u);
  double worst_decrease = 0, total_rise = 0;
  for (int line = 0; line < 60; ++line) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
    for (int axis = 0; axis < D; ++axis)
      for (int a = 0; a < D; ++a) {
        double prev = -1e300;
        for (int k = 0; k <= 300; ++k) {
          x[axis] = -0.05 + 1.1 * k / 300.0; // through the clamped ends too
          const double v = I.velocity(x)[a];
          if (k > 0) worst_decrease = std::max(worst_decrease, prev - v), total_rise += v - prev;
          prev = v;
        }
      }
  }
  CHECK(total_rise > 1.0);        // the lines do cross the data's rise
  CHECK(worst_decrease <= 1e-13); // monotone up to round-off of values <= ~40
}

TEST_CASE_TEMPLATE("MonotoneCubic is monotone for 1D data in any dimension (Fritsch-Carlson)", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>(9, 1.0 / 9);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(0, 1);
  for (int axis = 0; axis < D; ++axis) {
    std::vector<double> s(11);
    double acc = 0;
    for (auto& v : s)
      v = (acc += std::pow(U(rng), 8)); // steps from 1e-8 to 1: strongly uneven
    FaceField<D> u(lat);
    for (int a = 0; a < D; ++a) {
      auto& f = normal_component(u, a);
      f.for_each([&](const IVec<D>& i) { f(i) = s[i[axis]]; });
    }
    MonotoneCubic<D> I(u);
    double worst = 0;
    for (int line = 0; line < 40; ++line) {
      Vec<D> x;
      for (int a = 0; a < D; ++a)
        x[a] = U(rng);
      double prev = -1e300;
      for (int k = 0; k <= 2000; ++k) {
        x[axis] = k / 2000.0;
        const double v = I.velocity(x)[(axis + 1) % D];
        if (k > 0) worst = std::max(worst, prev - v);
        prev = v;
      }
    }
    CHECK(worst <= 1e-15);
  }
}

TEST_CASE_TEMPLATE(
    "MonotoneCubic is continuous across cell faces and its Jacobian matches finite differences", T, Dim<2>,
    Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>();
  const double h = lat.h();
  FaceField<D> u(lat);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = U(rng); });
  }
  MonotoneCubic<D> I(u);
  std::uniform_real_distribution<double> X(0.07, 0.68);
  std::uniform_int_distribution<int> K(1, 4);
  double jump = 0, fd_err = 0, jac_scale = 0;
  int kinks = 0;
  for (int s = 0; s < 400; ++s) {
    for (int c = 0; c < D; ++c) {
      const auto& f = normal_component(u, c);
      for (int a = 0; a < D; ++a) {
        // A point on a sample-lattice face normal to a (sample coordinate along a is an integer).
        Vec<D> x;
        for (int b = 0; b < D; ++b)
          x[b] = X(rng);
        x[a] = lat.origin()[a] + (K(rng) + (contains(f.orientation(), a) ? 0.5 : 0.0)) * h;
        Vec<D> xm = x, xp = x;
        const double eps = 4e-15;
        xm[a] -= eps;
        xp[a] += eps;
        // |grad| <= 3 * 2 / h * (a few) = O(100): the gradient contributes <= 1e-12 over 2 eps.
        jump = std::max(jump, std::abs(monotone_cubic_sample<D>(f, xp) - monotone_cubic_sample<D>(f, xm)));
      }
    }
    // Jacobian vs central differences at a random point (delta = 1e-6 h: truncation O(delta^2 |u'''|)
    // ~ 1e-12 / h^3, round-off 1e-16 / delta ~ 1e-9). The interpolant is only piecewise C^1 inside a
    // cell (the slope limiter switches branch on surfaces there); a stencil that straddles such a kink
    // shows a Jacobian jump between x - delta and x + delta and is skipped (and counted).
    Vec<D> x;
    for (int b = 0; b < D; ++b)
      x[b] = X(rng);
    const auto J = I.jacobian(x);
    for (int b = 0; b < D; ++b) {
      const double d = 1e-6 * h;
      Vec<D> xp = x, xm = x;
      xp[b] += d;
      xm[b] -= d;
      if ((I.jacobian(xp) - I.jacobian(xm)).cwiseAbs().maxCoeff() > 1e-3) {
        ++kinks;
        continue;
      }
      const Vec<D> col = (I.velocity(xp) - I.velocity(xm)) / (2 * d);
      fd_err = std::max(fd_err, (col - J.col(b)).cwiseAbs().maxCoeff());
    }
    jac_scale = std::max(jac_scale, J.cwiseAbs().maxCoeff());
  }
  CHECK(jump <= 1e-12);
  CHECK(jac_scale > 1.0); // non-trivial gradients (data O(1), h = 1/8)
  CHECK(fd_err <= 1e-6 * jac_scale);
  CHECK(kinks <= 4); // kinks are surfaces: a 2e-7 h wide stencil meets one rarely (1 in 6000 seen)
}

TEST_CASE("secant sign change inside a cell: Jet-style Catmull-Rom clamp jumps, Fritsch-Carlson does not") {
  // Nodal samples (unit spacing). Along axis 1 the cell [1, 2] sees first-axis results g_1(x0) rising
  // 0 -> 1 and g_2(x0) falling 1 -> 0 across the cell i = 1, so its secant g_2 - g_1 changes sign at
  // x0 = 1.5; the outer lines are g_0 = -1 and g_3 = 2 so both central slopes stay positive.
  Lattice<2> lat({3, 3}, 1.0);
  Field<2> f(lat, 0);
  const double rows[4][4] = {{-1, -1, -1, -1}, {0, 0, 1, 1}, {1, 1, 0, 0}, {2, 2, 2, 2}};
  f.for_each([&](const IVec<2>& i) { f(i) = rows[i[1]][i[0]]; });
  using Jet = detail::TensorHermite<2, JetCatmullRomSlopes>;
  const double step = 1e-7;
  double jet_jump = 0, fc_jump = 0;
  for (int k = -1000; k < 1000; ++k) {
    const Vec2 x0(1.5 + k * step, 1.25), x1(1.5 + (k + 1) * step, 1.25);
    jet_jump =
        std::max(jet_jump, std::abs(Jet::evaluate<false>(f, x1).value - Jet::evaluate<false>(f, x0).value));
    fc_jump = std::max(fc_jump, std::abs(monotone_cubic_sample<2>(f, x1) - monotone_cubic_sample<2>(f, x0)));
  }
  // Jet: both slopes 0.75 switch off at the sign change; at t1 = 0.25 the value drops by
  // 0.75 (h10 + h11)(0.25) = 0.75 * 0.09375 = 0.0703.
  CHECK(jet_jump == doctest::Approx(0.0703125).epsilon(1e-4));
  // Fritsch-Carlson: slopes are continuous in the data, so a step of 1e-7 moves the value by
  // |du/dx0| * 1e-7 with |du/dx0| = O(1).
  CHECK(fc_jump <= 1e-6);
  // and it still stays within the cell's corner samples [0, 1] along the line.
  for (int k = 0; k <= 100; ++k) {
    const double v = monotone_cubic_sample<2>(f, Vec2(1.0 + k / 100.0, 1.25));
    CHECK(v >= -1e-15);
    CHECK(v <= 1 + 1e-15);
  }
}

TEST_CASE_TEMPLATE("MonotoneCubic clamps outside the samples and stays finite", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>();
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = std::sin(1.0 + i[0] + 2.0 * i[1]); });
  }
  MonotoneCubic<D> I(u);
  MacMultilinear<D> L(u);
  // Far outside along every axis both interpolants return the corner sample (constant extrapolation).
  for (const double c : {-3.0, 5.0}) {
    const Vec<D> far = Vec<D>::Constant(c);
    CHECK((I.velocity(far) - L.velocity(far)).norm() <= 1e-15);
    CHECK(I.jacobian(far).norm() == 0.0);
  }
  Vec<D> nan_x = Vec<D>::Constant(0.3);
  nan_x[0] = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isfinite(I.velocity(nan_x)[1])); // a NaN coordinate is clamped, never read out of range
}
