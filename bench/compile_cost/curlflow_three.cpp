// Compile-cost consumer TU: three Curl-Flow interpolants in one file -- CurlFlow<2, 4>, CurlFlow<3, 3>
// and CurlFlow<3, 4> (curlflow/interpolant.hpp). Each is built the way a fluid code builds it: a
// discretely divergence-free MAC face field (here the discrete curl of a smooth potential that
// vanishes tangentially on the closed box walls), potential recovery by sweeping (+ boundary fix and
// Coulomb gauge in 3D, PotentialSolver), then velocity AND Jacobian queries at random points. What a
// user pays for several (D, N) instantiations of the interpolant and its B-spline stencils.
#include <anydim/curlflow.hpp>
// With anydim::precompiled (run --precompiled) the solvers and interpolants come from the library.
#if defined(ANYDIM_PRECOMPILED) && __has_include(<anydim/precompiled/fluid.hpp>)
#include <anydim/precompiled/fluid.hpp>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace {
using namespace anydim;

/// A smooth potential on the unit box: component S is prod_{a not in S} sin(pi x_a) (times a
/// component-dependent wobble along its own axes), so every tangential component vanishes on the
/// closed walls and the discrete curl has zero flux through them.
template <int D>
PotentialField<D> smooth_potential(const Lattice<D>& lat) {
  PotentialField<D> psi(lat);
  for (int c = 0; c < PotentialField<D>::components; ++c) {
    auto& f = psi[c];
    const OrientationSet S = f.orientation();
    f.for_each([&](const IVec<D>& i) {
      const Vec<D> x = f.center(i);
      double v = 1.0 + 0.5 * c;
      for (int a = 0; a < D; ++a)
        v *= contains(S, a) ? std::cos(2.0 * x[a] + c) : std::sin(std::numbers::pi * x[a]);
      f(i) = v;
    });
  }
  return psi;
}

struct QueryStats {
  double max_speed = 0, max_trace = 0;
};

/// Builds CurlFlow<D, N> from the MAC field u and queries velocity + Jacobian at `count` points.
template <int D, int N>
QueryStats query(const FaceField<D>& u, int count, unsigned seed) {
  PotentialOptions<D> opt;
  opt.ghost = CurlFlow<D, N>::ghost_layers;
  opt.gauge.tolerance = 1e-10;
  PotentialSolver<D> solver(u.lattice(), opt);
  const CurlFlow<D, N> cf(solver.solve(u));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  QueryStats s;
  for (int k = 0; k < count; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
    const auto smp = cf.sample(x);
    s.max_speed = std::max(s.max_speed, smp.velocity.norm());
    s.max_trace = std::max(s.max_trace, std::abs(smp.jacobian.trace()));
    // the separate entry points too (velocity-only and Jacobian-only evaluation paths)
    s.max_speed = std::max(s.max_speed, cf.velocity(x).norm());
    s.max_trace = std::max(s.max_trace, std::abs(cf.jacobian(x).trace()));
  }
  return s;
}

template <int D>
FaceField<D> mac_field(int n) {
  IVec<D> cells{};
  cells.fill(n);
  const Lattice<D> lat(cells, 1.0 / n);
  return discrete_curl(smooth_potential<D>(lat));
}
} // namespace

int main() {
  const auto u2 = mac_field<2>(32);
  const auto u3 = mac_field<3>(12);
  const QueryStats a = query<2, 4>(u2, 2000, 1);
  const QueryStats b = query<3, 3>(u3, 1000, 2);
  const QueryStats c = query<3, 4>(u3, 1000, 3);
  std::printf("curlflow_three: max|u| 2D N=4 %.4f, 3D N=3 %.4f, 3D N=4 %.4f; max|tr J| %.2e %.2e %.2e\n",
              a.max_speed, b.max_speed, c.max_speed, a.max_trace, b.max_trace, c.max_trace);
  const bool ok = a.max_speed > 0 && b.max_speed > 0 && c.max_speed > 0 &&
                  std::max({a.max_trace, b.max_trace, c.max_trace}) < 1e-8;
  return ok ? 0 : 1;
}
