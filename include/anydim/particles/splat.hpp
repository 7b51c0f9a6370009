#pragma once
// Splatting particles to a grid density for rendering (thesis §13.3: "the smoke particles are
// splatted to a grid for rendering"): density_i = sum_p m N_i(x_p) / h^D with the tensor B-spline
// kernel of degree N (eq. 9.22-9.23; N = 1 is cloud-in-cell), on cell centres. Mass is conserved:
// the weights of one particle sum to 1 over the cells it touches (partition of unity), except for
// the part of its kernel outside the box, which is dropped. Active and frozen particles are
// splatted, removed ones are not. One code path over D.
#include <anydim/grid/mac.hpp>
#include <anydim/kernel/bspline.hpp>
#include <anydim/particles/tracing.hpp>

#include <array>
#include <cmath>

namespace anydim {

template <int N = 1, int D>
requires GridDimension<D> CellField<D> splat_density(const ParticleSet<D>& p, const Lattice<D>& lat,
                                                     double mass = 1.0) {
  using K = BSpline<N>;
  CellField<D> out(lat);
  auto& f = out[0];
  const double inv_vol = mass / std::pow(lat.h(), D);
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.state[k] == ParticleState::removed) continue;
    std::array<int, D> base{};
    std::array<typename K::Weights, D> w{};
    bool finite = true;
    for (int a = 0; a < D; ++a) {
      const double xi = (p.position[k][a] - lat.origin()[a]) / lat.h() - 0.5; // cell-centre coordinate
      finite = finite && std::isfinite(xi);
      if (!finite) break;
      base[a] = K::base(xi);
      w[a] = K::template weights<0>(K::local(xi, base[a]));
    }
    if (!finite) continue;
    IVec<D> span{};
    span.fill(N + 1);
    for_each_index<D>(span, [&](const IVec<D>& s) {
      IVec<D> j{};
      double wt = inv_vol;
      for (int a = 0; a < D; ++a) {
        j[a] = base[a] + s[a];
        if (j[a] < 0 || j[a] >= lat.cells(a)) return;
        wt *= w[a][s[a]];
      }
      f(j) += wt;
    });
  }
  return out;
}

} // namespace anydim
