#pragma once
// CurlFlowInterpolation<D, N>: the interpolant builder that plugs Curl-Flow into the smoke solver
// (thesis Algorithm 1, lines 4-6): from the projected cut-cell fluxes W u (InterpolantContext::
// face_fluxes(), discretely divergence free in the uniform sense, eq. 10.1) it recovers the
// potential with curlflow's PotentialSolver (sweeping; in 3D boundary fix and Coulomb gauge,
// warm-started across steps) and returns CurlFlow<D, N>, timed as "psi construction".
//
// With solids this is the "stretched" cut-cell potential of §12.2.1 (fluxes through partial faces
// spread over whole faces) with the approximate gauge of §12.2.2; the exact solid boundary ramp of
// §11.2.3 / §12.3 (eq. 12.10-12.12) is not applied by CurlFlowInterpolation -- exterior walls are
// ramped exactly. SolidCurlFlowInterpolation<D, N> (fluid/solid_curlflow_interpolation.hpp) adds the
// exact solid boundaries; this header stays free of solid-boundary code (docs/design.md §1.9).
#include <anydim/curlflow/gauge.hpp>
#include <anydim/curlflow/interpolant.hpp>
#include <anydim/fluid/smoke_solver.hpp>

namespace anydim {

template <int D, int N = 2>
requires GridDimension<D> &&(N >= 1) class CurlFlowInterpolation {
public:
  using Field = CurlFlow<D, N>;

  CurlFlowInterpolation(const Lattice<D>& lat, const ExteriorBoundary<D>& walls)
      : potential_(lat, potential_options(walls)), options_(flow_options(walls)) {}
  CurlFlowInterpolation(const Lattice<D>& lat, PotentialOptions<D> po, CurlFlowOptions<D> co)
      : potential_(lat, std::move(po)), options_(std::move(co)) {}

  /// Builds the Curl-Flow field of the context's projected fluxes (InterpolantContext builder).
  Field operator()(const InterpolantContext<D>& c) {
    auto sc = c.timer.scope("psi construction");
    return Field(potential_.solve(c.face_fluxes()), options_);
  }

  [[nodiscard]] const PotentialSolver<D>& potential() const { return potential_; }
  [[nodiscard]] const CurlFlowOptions<D>& options() const { return options_; }

private:
  static PotentialOptions<D> potential_options(const ExteriorBoundary<D>& walls) {
    PotentialOptions<D> o;
    o.boundary = walls;
    return o;
  }
  static CurlFlowOptions<D> flow_options(const ExteriorBoundary<D>& walls) {
    CurlFlowOptions<D> o;
    o.boundary = walls;
    return o;
  }
  PotentialSolver<D> potential_;
  CurlFlowOptions<D> options_;
};

} // namespace anydim
