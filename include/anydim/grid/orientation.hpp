#pragma once
// Orientation sets of cubical k-cells (docs/design.md §1.1).
//
// A k-cell of a D-dimensional regular grid is an integer index plus the set S of axes it spans,
// stored as a bitmask (bit a set <=> the cell extends along axis a). Nodes S = {}, edges along a
// S = {a}, faces normal to a S = all \ {a}, cells S = all. Its centre is (i + 1/2 * 1_S) * h.
#include <anydim/core/dimension.hpp>

#include <array>
#include <bit>

namespace anydim {

using OrientationSet = unsigned;

template <int D>
requires GridDimension<D>
inline constexpr OrientationSet all_axes = (1u << D) - 1u;

constexpr bool contains(OrientationSet S, int a) {
  return (S >> a) & 1u;
}
constexpr int cell_dimension(OrientationSet S) {
  return std::popcount(S);
}

/// Faces normal to axis a: S = all \ {a}.
template <int D>
constexpr OrientationSet face_set(int a) {
  return all_axes<D> & ~(1u << a);
}
/// Edges along axis a: S = {a}.
constexpr OrientationSet edge_set(int a) {
  return 1u << a;
}

/// Cubical coboundary sign of removing axis a from T: (-1)^(number of axes in T below a).
constexpr int coboundary_sign(OrientationSet T, int a) {
  return (std::popcount(T & ((1u << a) - 1u)) % 2) ? -1 : 1;
}

/// All orientation sets of k-cells in D dimensions, in ascending bitmask order.
/// This is the component order of Form<D, K>.
template <int D, int K>
requires GridDimension<D> &&(K >= 0 && K <= D) constexpr auto orientation_sets() {
  std::array<OrientationSet, binomial(D, K)> out{};
  int n = 0;
  for (OrientationSet S = 0; S <= all_axes<D>; ++S)
    if (cell_dimension(S) == K) out[n++] = S;
  return out;
}

/// Position of S in orientation_sets<D, popcount(S)>().
template <int D>
constexpr int component_index(OrientationSet S) {
  int n = 0;
  for (OrientationSet T = 0; T < S; ++T)
    if (cell_dimension(T) == cell_dimension(S)) ++n;
  return n;
}

/// Sign relating the physical normal velocity u_a to the (D-1)-cochain on faces normal to a:
/// flux cochain = (-1)^a * h^(D-1) * u_a. With it, d(flux) is the divergence (eq. 9.7-9.8)
/// and d of the potential cochain is the curl, u = (dpsi/dy, -dpsi/dx) in 2D (eq. 9.16, 11.3)
/// and u = curl psi in 3D (eq. 12.3).
constexpr int face_sign(int a) {
  return (a % 2) ? -1 : 1;
}

} // namespace anydim
