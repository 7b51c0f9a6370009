#pragma once
// Per-axis B-spline weights (degree M >= 0: degree 0 is the box kernel that Curl-Flow's N = 1
// needs along a component's own axis, §12.1.3) and the separable tensor contraction returning
// every derivative combination r_a < R_a of a field at once. Users never name this.
#include <anydim/core/vec.hpp>
#include <anydim/kernel/bspline.hpp>

#include <array>
#include <cmath>
#include <cstdint>

namespace anydim::detail::cf {

/// Base sample and weights w[r][k] (r-th derivative in sample units) of one axis; Cap >= M + 1.
template <int Cap>
struct AxisW {
  int base; // trivial on purpose: per-query scratch, filled by axis_weights before use
  double w[3][Cap];
};

/// Fills derivative orders 0..Order of the degree-M B-spline at sample coordinate xi. With
/// left = true a coordinate on a knot takes the span to its left (u = 1 instead of u = 0): the
/// one-sided limit from inside the box at the upper wall, where a kernel with a kink (N = 1) or a
/// jump in its derivatives must not read the extrapolated span beyond the wall.
/// floor / ceil for grid coordinates (|x| < 2^31) without a libm call on baseline x86-64.
inline int fast_floor(double x) {
  const int i = static_cast<int>(x);
  return x < i ? i - 1 : i;
}
inline int fast_ceil(double x) {
  const int i = static_cast<int>(x);
  return x > i ? i + 1 : i;
}

/// Closed forms of the uniform B-spline weights (eq. 9.23) for degree M <= 3 and their derivatives
/// (local parameter u in [0, 1]); the triangular recursion of kernel/bspline.hpp beyond.
template <int M, int R>
inline void bspline_weights(double u, double* w) {
  if constexpr (R > M) {
    for (int k = 0; k <= M; ++k)
      w[k] = 0.0;
  } else if constexpr (M == 1) {
    if constexpr (R == 0) {
      w[0] = 1.0 - u;
      w[1] = u;
    } else {
      w[0] = -1.0;
      w[1] = 1.0;
    }
  } else if constexpr (M == 2) {
    if constexpr (R == 0) {
      const double v = 1.0 - u;
      w[0] = 0.5 * v * v;
      w[1] = 0.5 + u * v;
      w[2] = 0.5 * u * u;
    } else if constexpr (R == 1) {
      w[0] = u - 1.0;
      w[1] = 1.0 - 2.0 * u;
      w[2] = u;
    } else {
      w[0] = 1.0;
      w[1] = -2.0;
      w[2] = 1.0;
    }
  } else if constexpr (M == 3) {
    const double v = 1.0 - u, u2 = u * u;
    if constexpr (R == 0) {
      constexpr double s = 1.0 / 6.0;
      w[0] = s * v * v * v;
      w[1] = s * (3.0 * u2 * u - 6.0 * u2 + 4.0);
      w[2] = s * (-3.0 * u2 * u + 3.0 * u2 + 3.0 * u + 1.0);
      w[3] = s * u2 * u;
    } else if constexpr (R == 1) {
      w[0] = -0.5 * v * v;
      w[1] = 0.5 * (3.0 * u2 - 4.0 * u);
      w[2] = 0.5 * (-3.0 * u2 + 2.0 * u + 1.0);
      w[3] = 0.5 * u2;
    } else {
      w[0] = v;
      w[1] = 3.0 * u - 2.0;
      w[2] = 1.0 - 3.0 * u;
      w[3] = u;
    }
  } else {
    const auto b = BSpline<M>::template weights<R>(u);
    for (int k = 0; k <= M; ++k)
      w[k] = b[k];
  }
}

/// Fills derivative orders 0..Order of the degree-M B-spline at sample coordinate xi. With
/// left = true a coordinate on a knot takes the span to its left (u = 1 instead of u = 0): the
/// one-sided limit from inside the box at the upper wall, where a kernel with a kink (N = 1) or a
/// jump in its derivatives must not read the extrapolated span beyond the wall.
template <int M, int Order, int Cap>
inline void axis_weights(AxisW<Cap>& ax, double xi, bool left = false) {
  static_assert(M + 1 <= Cap && Order >= 0 && Order <= 2);
  const double s = xi - 0.5 * (M - 1); // knot-span coordinate
  const int base = left ? fast_ceil(s) - 1 : fast_floor(s);
  ax.base = base;
  if constexpr (M == 0) {
    ax.w[0][0] = 1.0;
    if constexpr (Order >= 1) ax.w[1][0] = 0.0;
    if constexpr (Order >= 2) ax.w[2][0] = 0.0;
  } else {
    const double u = s - base;
    bspline_weights<M, 0>(u, ax.w[0]);
    if constexpr (Order >= 1) bspline_weights<M, 1>(u, ax.w[1]);
    if constexpr (Order >= 2) bspline_weights<M, 2>(u, ax.w[2]);
  }
}

template <int D>
constexpr int product(const IVec<D>& r) {
  int p = 1;
  for (int a = 0; a < D; ++a)
    p *= r[a];
  return p;
}
template <int D>
constexpr int stride_of(const IVec<D>& r, int a) {
  int p = 1;
  for (int b = 0; b < a; ++b)
    p *= r[b];
  return p;
}

/// C[sum_a r_a stride_a] = sum_k prod_a w_a^{(r_a)}[k_a] f(base + k) for r_a < R_a (degrees M_a).
template <int D, IVec<D> M, IVec<D> R, int Cap>
struct Contraction {
  static constexpr int psize(int n) {
    int p = 1;
    for (int b = 0; b < n; ++b)
      p *= R[b];
    return p;
  }
  static constexpr int size = psize(D);
  using Result = std::array<double, size>;

  template <int a>
  static std::array<double, psize(a + 1)> level(const double* p, const std::array<std::int64_t, D>& st,
                                                const std::array<const AxisW<Cap>*, D>& ax) {
    constexpr int S = M[a] + 1;
    constexpr int Ra = R[a];
    constexpr int P = psize(a);
    std::array<double, P * Ra> C{};
    const AxisW<Cap>& w = *ax[a];
    if constexpr (a == 0) {
      for (int k = 0; k < S; ++k) {
        const double v = p[k];
        for (int r = 0; r < Ra; ++r)
          C[r] += w.w[r][k] * v;
      }
    } else {
      for (int k = 0; k < S; ++k) {
        const auto sub = level<a - 1>(p + k * st[a], st, ax);
        for (int r = 0; r < Ra; ++r) {
          const double wr = w.w[r][k];
          for (int j = 0; j < P; ++j)
            C[j + P * r] += wr * sub[j];
        }
      }
    }
    return C;
  }

  static Result run(const double* p, const std::array<std::int64_t, D>& st,
                    const std::array<const AxisW<Cap>*, D>& ax) {
    return level<D - 1>(p, st, ax);
  }
};

} // namespace anydim::detail::cf
