#pragma once
// The discrete Poincare lemma on a box as a recursion on dimension (docs/design.md §1.2, thesis §11.1.1,
// §12.1.1, Fig. 11.2, 12.2): given a closed K-cochain f on a DV-dimensional index box, find a
// (K-1)-cochain p with d p = c .* f (c a per-component scale). Users never name this; they call
// sweep_potential() (curlflow/sweep.hpp) or the boundary fix of the gauge (curlflow/gauge.hpp).
//
// With s = DV - 1 the sweep axis:
//   1. p_T = 0 for every T containing s                       (3D: psi_z = 0)
//   2. on the first slab i_s = 0 solve the same problem one dimension lower for the components
//      not containing s (3D: the z = zmin plane from the normal fluxes w; 2D: the y = 0 row)
//      -- when K = DV there is nothing to match on the slab and p there is 0;
//   3. integrate the independent lines along s:  p_T(i + e_s) = p_T(i) + s(s, T+s) c f_{T+s}(i),
//      since (d p)_{T+s} = s(s, T+s) (p_T(i + e_s) - p_T(i)) once every p containing s vanishes.
// Closedness of f makes (d p)_F = f_F on the remaining faces (F not containing s) on every slab.
#include <anydim/core/parallel.hpp>
#include <anydim/grid/orientation.hpp>

#include <array>
#include <bit>
#include <cstdint>

namespace anydim::detail::cf {

/// A strided view of one cochain component on (up to) 3 axes; unused axes have extent 1.
template <class T>
struct CochainView {
  T* ptr = nullptr; ///< address of index (0, 0, 0)
  std::array<std::int64_t, 3> stride{};
  std::array<int, 3> extent{1, 1, 1};
  [[nodiscard]] T& at(int i, int j, int k) const {
    return ptr[i * stride[0] + j * stride[1] + k * stride[2]];
  }
};

/// Sets p_T = c_T f_{T + s} line integrals for one dimension level (step 3) over every T not
/// containing s, parallel over rows of the slab.
template <int DV, int K, class T>
void integrate_lines(const std::array<CochainView<const T>, 8>& f, const std::array<T, 8>& c,
                     const std::array<CochainView<T>, 8>& p) {
  constexpr int s = DV - 1;
  for (OrientationSet S = 0; S < (1u << DV); ++S) {
    if (std::popcount(S) != K - 1 || contains(S, s)) continue;
    const OrientationSet F = S | (1u << s);
    const T coef = T(coboundary_sign(F, s)) * c[F];
    const CochainView<T> pv = p[S];
    const CochainView<const T> fv = f[F];
    // Other axes: 0 and 1 when they exist below s; the rest have extent 1.
    const int n0 = s > 0 ? pv.extent[0] : 1;
    const int n1 = s > 1 ? pv.extent[1] : 1;
    const std::int64_t ps0 = s > 0 ? pv.stride[0] : 0, ps1 = s > 1 ? pv.stride[1] : 0, pss = pv.stride[s];
    const std::int64_t fs0 = s > 0 ? fv.stride[0] : 0, fs1 = s > 1 ? fv.stride[1] : 0, fss = fv.stride[s];
    const int ns = fv.extent[s];
    constexpr int chunk = 512;
    const int nchunks = (n0 + chunk - 1) / chunk;
    parallel_for(
        0, static_cast<std::int64_t>(n1) * nchunks,
        [&](std::int64_t task) {
          const int j = static_cast<int>(task / nchunks);
          const int i0 = static_cast<int>(task % nchunks) * chunk;
          const int i1 = std::min(n0, i0 + chunk);
          T* prow = pv.ptr + j * ps1;
          const T* frow = fv.ptr + j * fs1;
          for (int k = 0; k < ns; ++k) {
            T* __restrict q = prow + k * pss;
            T* __restrict qn = q + pss;
            const T* __restrict g = frow + k * fss;
            if (ps0 == 1 && fs0 == 1) {
              for (int i = i0; i < i1; ++i)
                qn[i] = q[i] + coef * g[i];
            } else {
              for (int i = i0; i < i1; ++i)
                qn[i * ps0] = q[i * ps0] + coef * g[i * fs0];
            }
          }
        },
        1);
  }
}

/// d p = c .* f on a DV-dimensional view (see the file comment). f and p are indexed by
/// orientation-set bitmask over the first DV axes (|F| = K, |T| = K - 1).
template <int DV, int K, class T>
void poincare_sweep(const std::array<CochainView<const T>, 8>& f, const std::array<T, 8>& c,
                    const std::array<CochainView<T>, 8>& p) {
  static_assert(DV >= 1 && DV <= 3 && K >= 1 && K <= DV, "poincare_sweep: need 1 <= K <= DV <= 3");
  constexpr int s = DV - 1;
  // 1. Components containing the sweep axis vanish.
  for (OrientationSet S = 0; S < (1u << DV); ++S) {
    if (std::popcount(S) != K - 1 || !contains(S, s)) continue;
    const auto& v = p[S];
    parallel_for(
        0, static_cast<std::int64_t>(v.extent[1]) * v.extent[2],
        [&](std::int64_t jk) {
          const int j = static_cast<int>(jk % v.extent[1]), k = static_cast<int>(jk / v.extent[1]);
          for (int i = 0; i < v.extent[0]; ++i)
            v.at(i, j, k) = T(0);
        },
        16);
  }
  // 2. The first slab i_s = 0: the same problem one dimension lower.
  std::array<CochainView<T>, 8> ps{};
  std::array<CochainView<const T>, 8> fs{};
  for (OrientationSet S = 0; S < (1u << DV); ++S) {
    if (contains(S, s)) continue;
    ps[S] = p[S];
    ps[S].extent[s] = 1;
    fs[S] = f[S];
    fs[S].extent[s] = 1;
  }
  if constexpr (K <= DV - 1) {
    poincare_sweep<DV - 1, K, T>(fs, c, ps);
  } else {
    // K = DV: no slab equation; the slab's p components (|T| = DV - 1 = all but s) start at 0.
    for (OrientationSet S = 0; S < (1u << DV); ++S) {
      if (std::popcount(S) != K - 1 || contains(S, s)) continue;
      const auto& v = ps[S];
      for (int j = 0; j < v.extent[1]; ++j)
        for (int i = 0; i < v.extent[0]; ++i)
          v.at(i, j, 0) = T(0);
    }
  }
  // 3. Independent lines along s.
  integrate_lines<DV, K, T>(f, c, p);
}

} // namespace anydim::detail::cf
