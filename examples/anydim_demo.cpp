// anydim flagship demo (foundation stage): builds random potentials on 2D and 3D MAC grids,
// takes the discrete curl, and shows that the discrete divergence vanishes to round-off while a
// random face field does not; then samples the potential with B-spline stencils of degree 1-3.
// Later issues replace this with the Curl-Flow particle comparison.
#include <anydim/grid.hpp>
#include <anydim/kernel.hpp>

#include "harness.hpp"

#include <random>

using namespace anydim;

template <int D>
void show(bench::Results& res, bench::Table& t) {
  IVec<D> n{};
  n.fill(D == 2 ? 64 : 24);
  Lattice<D> lat(n, 1.0 / n[0]);
  PotentialField<D> psi(lat);
  std::mt19937 rng(D);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int c = 0; c < PotentialField<D>::components; ++c) psi[c].for_each([&](const IVec<D>& i) { psi[c](i) = U(rng); });
  const auto u = discrete_curl(psi);
  FaceField<D> r(lat);
  for (int a = 0; a < D; ++a) normal_component(r, a).for_each([&](const IVec<D>& i) { normal_component(r, a)(i) = U(rng); });
  const double dc = max_divergence(u).max_abs / (u.max_abs() / lat.h());
  const double dr = max_divergence(r).max_abs / (r.max_abs() / lat.h());
  t.row({std::to_string(D) + "D", "curl of random potential", bench::fmt(dc, "%.2e")});
  t.row({std::to_string(D) + "D", "random face velocities", bench::fmt(dr, "%.2e")});
  res.set(std::to_string(D) + "d_relative_divergence_curl", dc);
  res.set(std::to_string(D) + "d_relative_divergence_random", dr);
}

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "anydim_demo");
  bench::Results res(args);
  bench::Table t({"dim", "field", "max |div u| / (max|u|/h)"});
  show<2>(res, t);
  show<3>(res, t);
  t.print();
  res.write();
}
