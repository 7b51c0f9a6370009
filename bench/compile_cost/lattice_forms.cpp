// Compile-cost consumer TU: the grid cochain layer alone -- Form<D, K> cochains on Lattice<2> and
// Lattice<3> and the discrete exterior derivative d (grid/form.hpp, grid/exterior_derivative.hpp),
// every degree K = 0 .. D-1 in both dimensions. The cheapest "real" anydim TU: what a user pays
// for the DEC core without any solver, interpolant or mesh code.
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/grid/form.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>

namespace {
using namespace anydim;

/// A random K-cochain on lat.
template <int D, int K>
Form<D, K> random_form(const Lattice<D>& lat, unsigned seed) {
  Form<D, K> w(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int c = 0; c < Form<D, K>::components; ++c)
    w[c].for_each([&](const IVec<D>& i) { w[c](i) = U(rng); });
  return w;
}

/// max |d(d w)| over every degree K with K + 2 <= D (exactly 0 up to round-off), plus the full
/// chain d : C^0 -> C^1 -> ... -> C^D applied to one 0-cochain (instantiates every d of dimension D).
template <int D>
double check_dimension(const Lattice<D>& lat) {
  double worst = 0;
  [&]<int... K>(std::integer_sequence<int, K...>) {
    ((worst = std::max(worst, d(d(random_form<D, K>(lat, 17 + K))).max_abs())), ...);
  }
  (std::make_integer_sequence<int, D - 1>{});
  const auto w0 = random_form<D, 0>(lat, 3);
  const auto w1 = d(w0);
  const auto w2 = d(w1);
  if constexpr (D == 3) {
    const auto w3 = d(w2);
    worst = std::max(worst, w3.max_abs());
  } else {
    worst = std::max(worst, w2.max_abs());
  }
  return worst;
}

/// d of a linear 0-cochain phi(x) = g . x is g_a h on every edge along a: returns the largest
/// deviation from that.
template <int D>
double gradient_error(const Lattice<D>& lat) {
  Form<D, 0> phi(lat);
  Vec<D> g;
  for (int a = 0; a < D; ++a)
    g[a] = 1.0 + a;
  phi[0].for_each([&](const IVec<D>& i) { phi[0](i) = g.dot(lat.center(0, i)); });
  const auto dphi = d(phi);
  double err = 0;
  for (int a = 0; a < D; ++a) {
    const auto& e = dphi.by_set(edge_set(a));
    e.for_each([&](const IVec<D>& i) { err = std::max(err, std::abs(e(i) - g[a] * lat.h())); });
  }
  return err;
}
} // namespace

int main() {
  const Lattice<2> lat2({24, 17}, 0.05, Vec<2>(-0.3, 0.1));
  const Lattice<3> lat3({12, 9, 7}, 0.1, Vec<3>(-0.3, 0.0, 0.2));
  const double dd2 = check_dimension<2>(lat2), dd3 = check_dimension<3>(lat3);
  const double g2 = gradient_error<2>(lat2), g3 = gradient_error<3>(lat3);
  std::printf("lattice_forms: max|dd w| 2D %.2e 3D %.2e, gradient error 2D %.2e 3D %.2e\n", dd2, dd3, g2, g3);
  return dd2 < 1e-12 && dd3 < 1e-12 && g2 < 1e-12 && g3 < 1e-12 ? 0 : 1;
}
