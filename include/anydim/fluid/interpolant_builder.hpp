#pragma once
// The InterpolantBuilder concept: how a particle interpolant plugs into the smoke solver (thesis
// Algorithm 1, lines 4-8: "if using Curl-Flow, build desired interpolant, advect particles with our
// interpolant, else advect particles using direct velocity interpolation"). After the projection the
// solver hands the builder an InterpolantContext -- the discretely divergence-free face velocities,
// the cut-cell fluxes W u, the geometry, walls, solid and the stage timer -- and advects the particles
// through whatever VelocityField it returns; the solver never knows which one.
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/core/timer.hpp>
#include <anydim/core/velocity_field.hpp>
#include <anydim/curlflow/boundary.hpp>
#include <anydim/grid/cut_cell.hpp>

#include <concepts>
#include <type_traits>

namespace anydim {

/// What an interpolant builder gets: the projected (discretely divergence-free) face velocities and
/// everything around them. Curl-Flow consumes face_fluxes() (W u: the fluxes through partial faces).
template <int D>
struct InterpolantContext {
  const FaceField<D>& velocity;     ///< projected, extrapolated into solids
  const FaceField<D>& face_weights; ///< W (floored face fractions) used by the projection
  const CutCellGeometry<D>& geometry;
  const ExteriorBoundary<D>& walls;
  const NodeLevelSet<D>* solid; ///< nullptr without a solid
  StageTimer& timer;            ///< time "psi construction" here
  double time;
  /// Cut-cell fluxes per unit full face area, W u: discretely divergence free in the uniform sense
  /// (eq. 10.1) -- the "stretched" velocities of §12.2.1.
  [[nodiscard]] FaceField<D> face_fluxes() const {
    FaceField<D> f = velocity;
    for (int c = 0; c < FaceField<D>::components; ++c)
      f[c].for_each([&](const IVec<D>& i) { f[c](i) *= face_weights[c](i); });
    return f;
  }
};

/// The direct interpolant (staggered multilinear, the thesis's baseline): builds nothing.
struct DirectInterpolation {
  template <int D>
  MacMultilinear<D> operator()(const InterpolantContext<D>& c) const {
    return MacMultilinear<D>(c.velocity);
  }
};

/// B builds a VelocityField in D dimensions from an InterpolantContext<D>: `b(context)` (b may be
/// stateful, e.g. warm-started potential solvers; it is called once per step with particles).
/// Time anything expensive as the "psi construction" stage of context.timer.
template <class B, int D>
concept InterpolantBuilder = GridDimension<D> && requires(B& b, const InterpolantContext<D>& c) {
  { b(c) } -> VelocityField;
} &&(std::remove_cvref_t<std::invoke_result_t<B&, const InterpolantContext<D>&>>::dimension == D);

static_assert(InterpolantBuilder<DirectInterpolation, 2> && InterpolantBuilder<DirectInterpolation, 3>);

} // namespace anydim
