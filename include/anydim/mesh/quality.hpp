#pragma once
// Rest-shape quality of a K-simplex, one formula over K.
//
// quality = vol_K / vol_K(regular K-simplex with the same RMS edge length)
//         = K! vol_K / (l_rms^K sqrt((K+1) / 2^K)),   vol_K = sqrt(det(E^T E)) / K!,
// which is 1 for the regular simplex (equilateral triangle, regular tet), tends to 0 as the simplex
// degenerates, and is scale invariant. For K = 3 it is signed by det(E): negative = inverted tet
// (the orientation every solid element needs, F = Dc Dr^-1 with det Dr > 0, docs/design.md §1.6).
// For K = 1 it is 1 for any edge of non-zero length (an edge only degenerates by zero length).
#include <anydim/mesh/simplicial_complex.hpp>

#include <cmath>

namespace anydim {

/// Signed (K = 3) or unsigned (K = 1, 2) quality of K-simplex id; 0 for a zero-length-edge simplex.
template <int K>
requires SimplexDimension<K>
double simplex_quality(const SimplicialComplex& c, int id) {
  const auto& s = c.simplex<K>(id);
  double sum_l2 = 0;
  int n = 0;
  for (int a = 0; a <= K; ++a)
    for (int b = a + 1; b <= K; ++b, ++n)
      sum_l2 += (c.position(s[b]) - c.position(s[a])).squaredNorm();
  const double l_rms = std::sqrt(sum_l2 / n);
  if (!(l_rms > 0)) return 0.0;
  const auto E = c.rest_edges<K>(id);
  double kvol; // K! vol_K
  if constexpr (K == 3)
    kvol = E.determinant();
  else {
    const Eigen::Matrix<double, K, K> g = E.transpose() * E;
    kvol = std::sqrt(std::max(0.0, g.determinant()));
  }
  return kvol / (std::pow(l_rms, K) * std::sqrt((K + 1) / std::pow(2.0, K)));
}

/// Signed rest volume of tet id: det[x1-x0, x2-x0, x3-x0] / 6.
inline double signed_volume(const SimplicialComplex& c, int tet) {
  return c.rest_edges<3>(tet).determinant() / 6;
}

} // namespace anydim
