#pragma once
// SolidCurlFlowInterpolation<D, N>: CurlFlowInterpolation (fluid/curlflow_interpolation.hpp) plus the
// exact solid boundaries of thesis §11.2.3 / §12.3.2 (Algorithm 2, line 4; eq. 12.11-12.12): the
// cut-cell potential from the projected fluxes W u, then SolidCurlFlow<D, N> (curlflow/solid_ramp.hpp)
// ramping to the solid surface -- in 3D the original triangle mesh given at construction, in 2D that
// or, when none is given, the polygon of the solid level set (built once on the first step: the solid
// is static). The vertex potentials of eq. 12.11 are recomputed every step, timed as the stage
// "solid potentials" after "psi construction"; the closest-point structure and the factorization of
// eq. 12.11 are built once (first step) and shared by the fields of later steps.
#include <anydim/curlflow/solid_ramp.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>

#include <optional>

namespace anydim {

template <int D, int N = 2>
requires GridDimension<D> &&(N >= 1) class SolidCurlFlowInterpolation {
public:
  using Field = SolidCurlFlow<D, N>;

  /// solids: the surface to ramp to (required in 3D; in 2D an empty boundary means "the polygon of the
  /// context's level set").
  SolidCurlFlowInterpolation(const Lattice<D>& lat, const ExteriorBoundary<D>& walls,
                             SolidBoundary<D> solids = {}, SolidRampOptions options = {})
      : base_(lat, walls), solids_(std::move(solids)), opt_(options) {}

  /// Builds the field of the context's projected fluxes. Throws input_error in 3D without a surface.
  Field operator()(const InterpolantContext<D>& c);

  [[nodiscard]] const CurlFlowInterpolation<D, N>& base() const { return base_; }
  [[nodiscard]] const SolidBoundary<D>& solids() const { return solids_; }

private:
  CurlFlowInterpolation<D, N> base_;
  SolidBoundary<D> solids_;
  SolidRampOptions opt_;
  std::optional<SolidRampGeometry<D>> geometry_;
};

template <int D, int N>
requires GridDimension<D> &&
    (N >= 1) auto SolidCurlFlowInterpolation<D, N>::operator()(const InterpolantContext<D>& c) -> Field {
  auto flow = base_(c);
  auto sc = c.timer.scope("solid potentials");
  if (solids_.empty()) {
    if constexpr (D == 2) {
      if (c.solid) solids_ = SolidBoundary<D>::from_level_set(*c.solid);
    } else {
      if (c.solid)
        raise<input_error>(
            "SolidCurlFlowInterpolation: a 3D solid needs its triangle mesh (SolidBoundary::mesh)");
    }
  }
  // A static solid: the closest-point structure and the factorization of eq. 12.11 are built on
  // the first step and shared by every later field (only the vertex potentials change).
  if (geometry_) {
    const Lattice<D> lat = flow.lattice();
    return Field(CurlFlowPotential<D, N>{std::move(flow)}, *geometry_, lat, opt_);
  }
  Field f = with_solids(std::move(flow), solids_, opt_);
  geometry_ = f.geometry();
  return f;
}

} // namespace anydim
