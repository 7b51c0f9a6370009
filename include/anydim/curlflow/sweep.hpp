#pragma once
// Potential recovery by parallel sweeping (thesis §11.1.1 Fig. 11.2, §12.1.1 Fig. 12.2; docs/design.md §1.2):
// from discretely divergence-free MAC face velocities u on a box, a potential psi with
// discrete_curl(psi) = u on every face -- the 2D stream function on nodes, the 3D vector potential
// on edges with psi_z = 0 -- from ONE implementation, the discrete Poincare lemma written as a
// recursion on dimension (detail/poincare.hpp):
//
//   3D: psi_z = 0; on z = zmin: psi_y = 0, psi_x(j+1) = psi_x(j) - h w (the 2D problem of the
//       normal fluxes through that plane; all zero for a closed bottom wall); then along z in
//       parallel: psi_y(k+1) = psi_y(k) - h u,  psi_x(k+1) = psi_x(k) + h v         (eq. 12.3)
//   2D: psi(0) = 0; on y = ymin: psi(i+1) = psi(i) - h v; then along y in parallel:
//       psi(j+1) = psi(j) + h u                                                      (eq. 11.3)
//
// (The thesis sweeps the x = x0 column first in 2D; with the last axis as sweep axis the line
// integrals run over contiguous slabs. Both are spanning trees of the node graph, and psi is
// unique up to the constant psi(0) = 0, so both give the same field.) Every exterior wall type
// works (closed, inflow/outflow, open): sweeping only reads the face data. The sweep is exact: the
// faces along the lines and the first slab are matched by construction, the remaining faces by
// closedness -- so dpsi = u holds to the accumulated divergence of the input, which is why the
// input is checked first (validate_face_velocity) or projected (project_first).
//
// Cut cells (§11.2.1 eq. 11.6, §12.2.1 eq. 12.8-12.9): feed the stretched fluxes W u (face fractions
// times the cut-cell projected velocity, InterpolantContext::face_fluxes) -- closed in the uniform
// sense. Sweeping them yields the "stretched edge" values psi' on the conceptually uniform grid (the
// solid parts of cut edges pinned to zero, Fig. 12.5), and fully solid edges / faces carry W = 0, so
// the line sums copy psi unchanged through a solid: that IS the extrapolation into solids of §11.2.2
// ("copy along grid lines, assuming zero flux on interior solid edges"). For a static solid the 2D
// psi is one constant on every solid node and the entry and exit values of every sweep line through
// it agree (tests/curlflow/test_solid_cutcell.cpp). The 3D gauge then runs on the whole grid through
// the solid (§12.2.2); exact solid boundaries are added by curlflow/solid_ramp.hpp.
#include <anydim/curlflow/boundary.hpp>
#include <anydim/curlflow/detail/poincare.hpp>
#include <anydim/curlflow/projection.hpp>

namespace anydim {

template <int D>
struct SweepOptions {
  ExteriorBoundary<D> boundary = ExteriorBoundary<D>::closed_box();
  /// Reject input with max |div u| > divergence_tolerance * max|u| / h (input_error naming the
  /// worst cell). The default accepts an iterative projection to ~1e-6 relative residual; a
  /// negative value skips the check.
  double divergence_tolerance = 1e-5;
  /// Closed walls must have |u_n| <= wall_tolerance * max|u|.
  double wall_tolerance = 1e-12;
  /// Project u onto discretely divergence-free fields first (pressure projection with the wall
  /// types as boundary conditions) instead of rejecting divergent input.
  bool project_first = false;
  ProjectionOptions projection{};
  /// Ghost layers of the returned potential (CurlFlow<D, N> needs CurlFlow<D, N>::ghost_layers).
  int ghost = 0;
};

namespace detail::cf {
/// Views of a Form's components, indexed by orientation-set bitmask.
template <int D, int K, class T, class Ptr>
auto cochain_views(Ptr& form) {
  using V = std::conditional_t<std::is_const_v<std::remove_reference_t<Ptr>>, const T, T>;
  std::array<CochainView<V>, 8> v{};
  for (int c = 0; c < Form<D, K, T>::components; ++c) {
    const OrientationSet S = Form<D, K, T>::sets[c];
    auto& f = form[c];
    IVec<D> zero{};
    v[S].ptr = &f(zero);
    for (int a = 0; a < D; ++a) {
      v[S].stride[a] = f.stride(a);
      v[S].extent[a] = f.extent(a);
    }
  }
  return v;
}

/// psi with d(h^{D-2} psi) = flux cochain of u (the sweep without checks), written into psi.
template <int D, class T>
void sweep_into(const FaceField<D, T>& u, PotentialField<D, T>& psi) {
  const auto f = cochain_views<D, D - 1, T>(u);
  auto p = cochain_views<D, D - 2, T>(psi);
  // Physical scales: flux cochain = face_sign(a) h^{D-1} u_a, potential cochain = h^{D-2} psi,
  // so psi += s(s, F) face_sign(a) h u_a along the lines (docs/design.md §1.2 signs, checked by dpsi = u).
  std::array<T, 8> c{};
  for (int a = 0; a < D; ++a)
    c[face_set<D>(a)] = T(face_sign(a)) * T(u.lattice().h());
  if constexpr (D == 2) {
    // The 2D stream function is a 0-cochain: the (D-1, D-2) problem with K = 1.
    poincare_sweep<2, 1, T>(f, c, p);
  } else {
    poincare_sweep<3, 2, T>(f, c, p);
  }
}
} // namespace detail::cf

/// The potential of discretely divergence-free face velocities by parallel sweeping, with
/// discrete_curl(psi) = u. Throws input_error for non-finite input, flux through a closed wall, or
/// divergent input (naming the worst cell) unless options.project_first.
template <int D, class T>
PotentialField<D, T> sweep_potential(const FaceField<D, T>& u, const SweepOptions<D>& options = {}) {
  PotentialField<D, T> psi(u.lattice(), options.ghost);
  if (options.project_first) {
    FaceField<D, T> v = u;
    project_divergence_free(v, options.boundary, options.projection);
    validate_face_velocity(v, options.boundary, -1.0, options.wall_tolerance);
    detail::cf::sweep_into(v, psi);
  } else {
    validate_face_velocity(u, options.boundary, options.divergence_tolerance, options.wall_tolerance);
    detail::cf::sweep_into(u, psi);
  }
  return psi;
}

} // namespace anydim
