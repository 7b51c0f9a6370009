#pragma once
// Physical MAC-grid quantities on top of cochains (docs/design.md §1.1):
//  * FaceField<D>   velocity u_a on faces normal to a  (Form<D, D-1>, component by_set(face_set(a)))
//  * PotentialField<D>  2D stream function on nodes (Form<2,0>), 3D vector potential psi_a on edges
//  (Form<3,1>)
//  * CellField<D>   cell-centred scalars (pressure, divergence)
// divergence (eq. 9.7-9.8, 10.1) and discrete curl (eq. 11.3, 12.3) are the coboundary with the
// face-sign / h-power scales, one code path over D.
#include <anydim/grid/exterior_derivative.hpp>

#include <cmath>

namespace anydim {

template <int D, class T = double>
using FaceField = Form<D, D - 1, T>;
template <int D, class T = double>
using PotentialField = Form<D, D - 2, T>;
template <int D, class T = double>
using CellField = Form<D, D, T>;
template <int D, class T = double>
using NodeField = Form<D, 0, T>;

/// u_a: the velocity component normal to axis a.
template <int D, class T>
Field<D, T>& normal_component(FaceField<D, T>& u, int a) {
  return u.by_set(face_set<D>(a));
}
template <int D, class T>
const Field<D, T>& normal_component(const FaceField<D, T>& u, int a) {
  return u.by_set(face_set<D>(a));
}

/// Potential component with orientation set S = {a} in 3D (psi_a) or the single nodal component in 2D.
template <int D, class T>
Field<D, T>& potential_component(PotentialField<D, T>& p, int c) {
  return p[c];
}

/// Discrete divergence of face velocities: (sum_a u_a(i+e_a) - u_a(i)) / h (eq. 9.8, 10.1).
template <int D, class T>
CellField<D, T> divergence(const FaceField<D, T>& u) {
  CellField<D, T> out(u.lattice());
  std::array<T, FaceField<D, T>::components> in{};
  for (int a = 0; a < D; ++a)
    in[component_index<D>(face_set<D>(a))] = T(face_sign(a));
  coboundary(u, out, in, std::array<T, 1>{T(1) / T(u.lattice().h())});
  return out;
}

/// Discrete curl of a potential: 2D u = (dpsi/dy, -dpsi/dx) by differences on edges (eq. 11.3);
/// 3D u = curl psi by circulation around faces (Stokes, eq. 12.3). Divergence of the result is 0
/// up to round-off (d o d = 0).
template <int D, class T>
FaceField<D, T> discrete_curl(const PotentialField<D, T>& psi, int ghost = 0) {
  FaceField<D, T> out(psi.lattice(), ghost);
  const T h = T(psi.lattice().h());
  std::array<T, PotentialField<D, T>::components> in{};
  in.fill(T(std::pow(h, D - 2))); // physical psi -> cochain (edge integrals in 3D)
  std::array<T, FaceField<D, T>::components> os{};
  for (int a = 0; a < D; ++a)
    os[component_index<D>(face_set<D>(a))] = T(face_sign(a)) / T(std::pow(h, D - 1));
  coboundary(psi, out, in, os);
  return out;
}

/// Largest |divergence| over all cells, and where.
template <int D, class T>
struct DivergenceReport {
  T max_abs = T(0);
  IVec<D> cell{};
  T flux_scale = T(0); // max |u|
};
template <int D, class T>
DivergenceReport<D, T> max_divergence(const FaceField<D, T>& u) {
  DivergenceReport<D, T> r;
  auto div = divergence(u);
  div[0].for_each([&](const IVec<D>& i) {
    const T v = std::abs(div[0](i));
    if (v > r.max_abs) {
      r.max_abs = v;
      r.cell = i;
    }
  });
  r.flux_scale = u.max_abs();
  return r;
}

} // namespace anydim
