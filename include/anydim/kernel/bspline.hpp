#pragma once
// Uniform (cardinal) B-spline kernels of any degree N >= 1 (eq. 9.23 gives N = 1, 2, 3).
//
// The kernel centred on sample j is B_N(x - j), supported on |x - j| < (N+1)/2 and C^{N-1}.
// For a sample coordinate x the N+1 samples with non-zero weight are base .. base+N with
//   base = floor(x - (N-1)/2)     (the staggered base-index rule of MPM codes)
// and local parameter u = x - (N-1)/2 - base in [0, 1). Weights come from the triangular
// Cox-de Boor recursion on uniform knots (O(N^2), exact for every N):
//   b^0 = [1],  b^d_k = ((u + d - k) b^{d-1}_{k-1} + (k + 1 - u) b^{d-1}_k) / d,
// and derivatives from d/du b^N_k = b^{N-1}_{k-1} - b^{N-1}_k applied r times.
#include <array>
#include <cmath>

namespace anydim {

template <int N>
  requires(N >= 1)
struct BSpline {
  static constexpr int degree = N;
  static constexpr int support = N + 1;       ///< number of samples with non-zero weight
  static constexpr double radius = 0.5 * (N + 1); ///< half-width of the support
  using Weights = std::array<double, N + 1>;

  /// First sample index of the stencil for sample coordinate x.
  static int base(double x) { return static_cast<int>(std::floor(x - 0.5 * (N - 1))); }
  /// Local parameter in [0, 1) for coordinate x and its base.
  static double local(double x, int b) { return x - 0.5 * (N - 1) - b; }

  /// R-th derivative (with respect to x) of the weights of samples base..base+N at local parameter u.
  template <int R = 0>
  static Weights weights(double u) {
    static_assert(R >= 0, "derivative order must be non-negative");
    Weights w{};
    if constexpr (R > N) {
      return w; // piecewise polynomial of degree N: higher derivatives vanish inside a knot span
    } else {
      // Degree N-R basis, then R difference passes.
      std::array<double, N + 1> b{};
      b[0] = 1.0;
      for (int d = 1; d <= N - R; ++d) {
        std::array<double, N + 1> nb{};
        for (int k = 0; k <= d; ++k) {
          const double left = k > 0 ? (u + d - k) * b[k - 1] : 0.0;
          const double right = k < d ? (k + 1 - u) * b[k] : 0.0;
          nb[k] = (left + right) / d;
        }
        b = nb;
      }
      for (int r = 0; r < R; ++r) {
        const int d = N - R + r + 1; // degree after this pass; previous length d
        std::array<double, N + 1> nb{};
        for (int k = 0; k <= d; ++k) nb[k] = (k > 0 ? b[k - 1] : 0.0) - (k < d ? b[k] : 0.0);
        b = nb;
      }
      return b;
    }
  }

  /// Value of the centred kernel B_N(t) (reference implementation for tests; not used in stencils).
  static double value(double t) {
    const double x = t; // sample at 0
    const int b = base(x);
    const int k = -b;
    if (k < 0 || k > N) return 0.0;
    return weights<0>(local(x, b))[k];
  }
};

} // namespace anydim
