#pragma once
// Extrapolation of face velocities into solids (thesis §11.2: "to approximate free-slip near solids
// for the direct case, we extrapolate fluid velocities to grid samples inside the solid", Houston
// et al. 2003, Rasmussen et al. 2004). Layer by layer: a face with weight 0 gets the mean of its
// known axis neighbours (same component), then counts as known. Faces with weight > 0 never change,
// so the fluxes W u (and the cut-cell divergence) are untouched. One code path over D.
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/grid/mac.hpp>

#include <vector>

namespace anydim {

/// Extrapolates u into the faces where weights == 0, `layers` faces deep. Returns the number of
/// faces filled.
template <int D>
std::int64_t extrapolate_velocity(FaceField<D>& u, const FaceField<D>& weights, int layers) {
  std::int64_t filled = 0;
  for (int c = 0; c < FaceField<D>::components; ++c) {
    auto& f = u[c];
    const auto& w = weights[c];
    Field<D> known(f.lattice(), f.orientation(), 0, 0.0);
    f.for_each([&](const IVec<D>& i) { known(i) = w(i) > 0.0 ? 1.0 : 0.0; });
    for (int layer = 0; layer < layers; ++layer) {
      Field<D> next = known;
      Field<D> val = f;
      std::int64_t n = 0;
      f.for_each([&](const IVec<D>& i) {
        if (known(i) != 0.0) return;
        double s = 0.0;
        int k = 0;
        for (int a = 0; a < D; ++a)
          for (int d = -1; d <= 1; d += 2) {
            IVec<D> j = i;
            j[a] += d;
            if (j[a] < 0 || j[a] >= f.extent(a) || known(j) == 0.0) continue;
            s += f(j);
            ++k;
          }
        if (k == 0) return;
        val(i) = s / k;
        next(i) = 1.0;
        ++n;
      });
      f = std::move(val);
      known = std::move(next);
      filled += n;
      if (n == 0) break;
    }
  }
  return filled;
}

} // namespace anydim
