// Discrete exterior derivative on the cubical complex, 2D and 3D from one body (docs/design.md §1.1).
#include <anydim/grid.hpp>

#include <doctest/doctest.h>

#include "../support/dim.hpp"
#include <random>

using namespace anydim;
using anydim::test::Dim;

namespace {
template <int D, int K>
Form<D, K> random_form(const Lattice<D>& lat, unsigned seed) {
  Form<D, K> w(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int c = 0; c < Form<D, K>::components; ++c)
    w[c].for_each([&](const IVec<D>& i) { w[c](i) = U(rng); });
  return w;
}

template <int D>
Lattice<D> test_lattice() {
  IVec<D> n{};
  for (int a = 0; a < D; ++a)
    n[a] = 5 + 2 * a;
  Vec<D> o = Vec<D>::Constant(-0.3);
  return Lattice<D>(n, 0.1, o);
}
} // namespace

TEST_CASE_TEMPLATE("d o d = 0 exactly on random cochains", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>();
  // Each (a, b) pair of axes contributes w(i+ea+eb) - ... twice with opposite signs; the sums are
  // formed from identical floating-point operands, so the result is 0 to round-off of |w| ~ 1.
  auto check = [&]<int K>() {
    const auto w = random_form<D, K>(lat, 7 + K);
    const auto ddw = d(d(w));
    CHECK(ddw.max_abs() <= 8 * std::numeric_limits<double>::epsilon());
  };
  check.template operator()<0>();
  check.template operator()<D - 2>();
}

TEST_CASE_TEMPLATE("d on 0-cochains is the finite-difference gradient", T, Dim<2>, Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>();
  NodeField<D> phi(lat);
  // A linear function: its edge differences are exactly g_a * h (up to round-off).
  Vec<D> g;
  for (int a = 0; a < D; ++a)
    g[a] = 1.0 + a;
  phi[0].for_each([&](const IVec<D>& i) { phi[0](i) = g.dot(lat.center(0, i)); });
  const auto dphi = d(phi);
  for (int a = 0; a < D; ++a) {
    const auto& e = dphi.by_set(edge_set(a));
    e.for_each([&](const IVec<D>& i) { CHECK(e(i) == doctest::Approx(g[a] * lat.h()).epsilon(1e-12)); });
  }
}

TEST_CASE_TEMPLATE("divergence of face velocities matches eq. 9.8 and curl is divergence free", T, Dim<2>,
                   Dim<3>) {
  constexpr int D = T::value;
  const auto lat = test_lattice<D>();
  FaceField<D> u(lat);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = U(rng); });
  }
  const auto div = divergence(u);
  div[0].for_each([&](const IVec<D>& i) {
    double ref = 0;
    for (int a = 0; a < D; ++a) {
      IVec<D> j = i;
      ++j[a];
      ref += (normal_component(u, a)(j) - normal_component(u, a)(i)) / lat.h();
    }
    CHECK(div[0](i) == doctest::Approx(ref).epsilon(1e-13));
  });
  const auto psi = random_form<D, D - 2>(lat, 11);
  const auto v = discrete_curl(psi);
  // |div| <= few ulps * |psi| / h^2: 1e-12 leaves 3 orders of magnitude for accumulation.
  CHECK(max_divergence(v).max_abs <= 1e-12 * v.max_abs() / lat.h());
  CHECK(max_divergence(u).max_abs > 1.0); // random fluxes are not divergence free: the check can fail
}

TEST_CASE("2D discrete curl is (dpsi/dy, -dpsi/dx) (eq. 11.3)") {
  Lattice<2> lat({3, 4}, 0.5);
  PotentialField<2> psi(lat);
  psi[0].for_each([&](const IVec<2>& i) {
    const auto x = lat.center(0, i);
    psi[0](i) = 2.0 * x[0] - 3.0 * x[1];
  });
  const auto u = discrete_curl(psi);
  normal_component(u, 0).for_each(
      [&](const IVec<2>& i) { CHECK(normal_component(u, 0)(i) == doctest::Approx(-3.0)); });
  normal_component(u, 1).for_each(
      [&](const IVec<2>& i) { CHECK(normal_component(u, 1)(i) == doctest::Approx(-2.0)); });
}

TEST_CASE("3D discrete curl of psi = (0, 0, x*y-ish linear) matches the analytic curl (eq. 12.3)") {
  Lattice<3> lat({3, 3, 3}, 0.25);
  PotentialField<3> psi(lat);
  // psi = (0, 0, 2x - y): curl = (dpsi_z/dy, -dpsi_z/dx, 0) = (-1, -2, 0)
  auto& pz = psi[2];
  pz.for_each([&](const IVec<3>& i) {
    const auto x = pz.center(i);
    pz(i) = 2 * x[0] - x[1];
  });
  const auto u = discrete_curl(psi);
  normal_component(u, 0).for_each(
      [&](const IVec<3>& i) { CHECK(normal_component(u, 0)(i) == doctest::Approx(-1.0)); });
  normal_component(u, 1).for_each(
      [&](const IVec<3>& i) { CHECK(normal_component(u, 1)(i) == doctest::Approx(-2.0)); });
  normal_component(u, 2).for_each(
      [&](const IVec<3>& i) { CHECK(normal_component(u, 2)(i) == doctest::Approx(0.0)); });
}

TEST_CASE("Lattice index spaces, centres and bad input") {
  Lattice<3> lat({2, 3, 4}, 0.5, Vec3(1, 2, 3));
  CHECK(lat.count(0) == 3 * 4 * 5);
  CHECK(lat.count(all_axes<3>) == 24);
  CHECK(lat.count(face_set<3>(0)) == 3 * 3 * 4);
  const IVec<3> i{1, 2, 3};
  CHECK(lat.index(edge_set(1), lat.offset(edge_set(1), i)) == i);
  const auto c = lat.center(face_set<3>(2), i);
  CHECK(c[0] == doctest::Approx(1 + 1.5 * 0.5));
  CHECK(c[2] == doctest::Approx(3 + 3 * 0.5));
  CHECK(lat.on_boundary(0, IVec<3>{0, 1, 1}));
  CHECK_FALSE(lat.on_boundary(all_axes<3>, IVec<3>{0, 1, 1}));
  CHECK_THROWS_AS(Lattice<2>({0, 3}, 1.0), input_error);
  CHECK_THROWS_AS(Lattice<2>({2, 3}, -1.0), input_error);
  CHECK_THROWS_AS(Lattice<2>({2, 3}, std::nan("")), input_error);
  Field<3> f(lat, 0, 2);
  CHECK(f.in_range(IVec<3>{-2, -2, -2}));
  CHECK_FALSE(f.in_range(IVec<3>{-3, 0, 0}));
  CHECK_THROWS_AS((void)f.at(IVec<3>{7, 0, 0}), input_error);
}
