#pragma once
// The PotentialReconstruction concept: anything that turns MAC face velocities into a potential
// psi with discrete_curl(psi) = u (the divergence-free part of u) on a fixed lattice -- Curl-Flow's
// PotentialSolver (sweep + boundary fix + gauge, §12.1) and the alternatives of Table 13.3
// (baseline/vector_poisson.hpp: dimensionally coupled and componentwise vector Poisson;
// baseline/silberman.hpp: serial cell-by-cell construction + gauge). The ψ-construction benchmark
// and the "identical results" test (Fig. 13.8) are written once over it.
#include <anydim/core/timer.hpp>
#include <anydim/grid/mac.hpp>

#include <concepts>

namespace anydim {

/// R::dimension (a GridDimension), r.solve(u) returning the potential (a reference to storage the
/// reconstruction owns), r.timer() with its per-stage times.
/// Models: PotentialSolver<D>, CoupledVectorPoisson<D>, ComponentwiseVectorPoisson<D>,
/// SilbermanReconstruction<D>.
template <class R>
concept PotentialReconstruction = requires {
  { R::dimension } -> std::convertible_to<int>;
}
&&GridDimension<R::dimension>&& requires(R& r, const FaceField<R::dimension>& u) {
  { r.solve(u) } -> std::convertible_to<const PotentialField<R::dimension>&>;
  { r.timer() } -> std::convertible_to<const StageTimer&>;
};

} // namespace anydim
