#pragma once
// Tensor-product B-spline stencil with a (compile-time) degree per axis (docs/design.md §1.4).
//
// Samples of a Field with orientation set S sit at origin + (i + 1/2 * 1_S) h, so the sample
// coordinate of a point x along axis a is xi_a = (x_a - o_a)/h - 1/2 [a in S]. The stencil
// contracts one axis at a time (separably): cost sum_a prod_{b>=a} (N_b + 1) instead of
// D * prod_b (N_b + 1), and returns value, gradient and (Order = 2) Hessian. Curl-Flow uses
// degree N-1 along a potential component's own axes and N along the others (§12.1.3).
#include <anydim/core/errors.hpp>
#include <anydim/grid/field.hpp>
#include <anydim/kernel/bspline.hpp>

#include <algorithm>
#include <array>
#include <utility>

namespace anydim {

template <int D>
struct StencilResult {
  double value = 0.0;
  Vec<D> gradient = Vec<D>::Zero();
  Eigen::Matrix<double, D, D> hessian = Eigen::Matrix<double, D, D>::Zero();
};

template <int D, IVec<D> Degrees>
requires GridDimension<D>
struct TensorStencil {
  static constexpr IVec<D> degrees = Degrees;
  static constexpr int max_support = [] {
    int m = 0;
    for (int a = 0; a < D; ++a)
      m = std::max(m, Degrees[a] + 1);
    return m;
  }();
  static_assert(
      [] {
        for (int a = 0; a < D; ++a)
          if (Degrees[a] < 1) return false;
        return true;
      }(),
      "anydim: TensorStencil degrees must be >= 1 on every axis");

  /// Per-axis base index and weights for derivative orders 0..2.
  struct Axis {
    int base = 0;
    std::array<std::array<double, max_support>, 3> w{};
  };
  using Axes = std::array<Axis, D>;

  template <int Order>
  static void axis_weights(Axis& ax, double xi, int a) {
    dispatch_axis<Order>(ax, xi, a, std::make_index_sequence<D>{});
  }

  /// Sample coordinate of x along each axis for a field with orientation set S.
  static Vec<D> sample_coords(const Lattice<D>& lat, OrientationSet S, const Vec<D>& x) {
    Vec<D> xi;
    for (int a = 0; a < D; ++a)
      xi[a] = (x[a] - lat.origin()[a]) / lat.h() - (contains(S, a) ? 0.5 : 0.0);
    return xi;
  }

  /// True when every sample the stencil reads at x exists in f (ghost layers included).
  static bool covers(const Field<D>& f, const Vec<D>& x) {
    const Vec<D> xi = sample_coords(f.lattice(), f.orientation(), x);
    for (int a = 0; a < D; ++a) {
      const int b = static_cast<int>(std::floor(xi[a] - 0.5 * (Degrees[a] - 1)));
      if (b < -f.ghost() || b + Degrees[a] >= f.extent(a) + f.ghost()) return false;
    }
    return true;
  }

  /// Prepares per-axis weights for point x (shared by every field with the same orientation set).
  template <int Order>
  static Axes prepare(const Lattice<D>& lat, OrientationSet S, const Vec<D>& x) {
    Axes ax;
    const Vec<D> xi = sample_coords(lat, S, x);
    for (int a = 0; a < D; ++a)
      axis_weights<Order>(ax[a], xi[a], a);
    return ax;
  }

  /// Per-axis weights with x clamped into the region where the stencil stays inside f's samples
  /// (ghost layers included): constant extrapolation beyond it, with zero derivative along every
  /// clamped axis, so value and gradient stay consistent. Used by semi-Lagrangian advection and
  /// direct interpolants whose queries may leave the domain.
  template <int Order>
  static Axes prepare_clamped(const Field<D>& f, const Vec<D>& x) {
    Axes ax;
    const Vec<D> xi = sample_coords(f.lattice(), f.orientation(), x);
    for (int a = 0; a < D; ++a) {
      const double half = 0.5 * (Degrees[a] - 1);
      const double lo = -f.ghost() + half;
      const double hi = f.extent(a) + f.ghost() - 1 - Degrees[a] + half + 1.0; // u = 1 of the last span
      const bool below = xi[a]<lo, above = xi[a]> hi;
      axis_weights<Order>(ax[a], below ? lo : (above ? hi : xi[a]), a);
      const int last = f.extent(a) + f.ghost() - 1 - Degrees[a];
      if (ax[a].base > last) { // xi == hi exactly: evaluate the last span at u = 1
        ax[a].base = last;
        axis_weights_at<Order>(ax[a], 1.0, a);
      }
      if (below || above)
        for (int r = 1; r <= std::min(Order, 2); ++r)
          ax[a].w[r].fill(0.0);
    }
    return ax;
  }

  /// Clamped evaluation (see prepare_clamped); never reads outside f.
  template <int Order = 1>
  static StencilResult<D> evaluate_clamped(const Field<D>& f, const Vec<D>& x) {
    return evaluate_prepared<Order>(f, prepare_clamped<Order>(f, x));
  }

  /// Evaluates f and its derivatives up to Order (0, 1, 2) at x. Precondition: covers(f, x).
  template <int Order = 1>
  static StencilResult<D> evaluate(const Field<D>& f, const Vec<D>& x) {
    return evaluate_prepared<Order>(f, prepare<Order>(f.lattice(), f.orientation(), x));
  }

  /// Checked evaluation: throws input_error when the stencil leaves the field's samples.
  template <int Order = 1>
  static StencilResult<D> evaluate_checked(const Field<D>& f, const Vec<D>& x) {
    if (!covers(f, x))
      raise<input_error>("TensorStencil: point outside the field's sample range (add ghost layers)");
    return evaluate<Order>(f, x);
  }

  template <int Order>
  static StencilResult<D> evaluate_prepared(const Field<D>& f, const Axes& ax) {
    static_assert(Order >= 0 && Order <= 2, "stencil derivative order must be 0, 1 or 2");
    IVec<D> b{};
    for (int a = 0; a < D; ++a)
      b[a] = ax[a].base;
    const double* p = f.data() + f.offset(b);
    std::array<std::int64_t, D> st{};
    for (int a = 0; a < D; ++a)
      st[a] = f.stride(a);
    const auto C = contract<D - 1, Order>(p, st, ax);
    constexpr int R = Order + 1;
    StencilResult<D> r;
    const double ih = 1.0 / f.lattice().h();
    r.value = C[0];
    if constexpr (Order >= 1) {
      for (int a = 0; a < D; ++a)
        r.gradient[a] = C[pow_int(R, a)] * ih;
    }
    if constexpr (Order >= 2) {
      for (int a = 0; a < D; ++a)
        for (int c = 0; c < D; ++c)
          r.hessian(a, c) = C[pow_int(R, a) + pow_int(R, c)] * ih * ih;
    }
    return r;
  }

  static constexpr int pow_int(int b, int e) { return e == 0 ? 1 : b * pow_int(b, e - 1); }

private:
  template <int Order, std::size_t... A>
  static void dispatch_axis(Axis& ax, double xi, int a, std::index_sequence<A...>) {
    ((a == static_cast<int>(A) ? fill_axis<Degrees[A], Order>(ax, xi) : void()), ...);
  }
  template <int Order, std::size_t... A>
  static void dispatch_local(Axis& ax, double u, int a, std::index_sequence<A...>) {
    ((a == static_cast<int>(A) ? fill_local<Degrees[A], Order>(ax, u) : void()), ...);
  }
  template <int Order>
  static void axis_weights_at(Axis& ax, double u, int a) {
    dispatch_local<Order>(ax, u, a, std::make_index_sequence<D>{});
  }
  template <int N, int Order>
  static void fill_axis(Axis& ax, double xi) {
    using K = BSpline<N>;
    ax.base = K::base(xi);
    fill_local<N, Order>(ax, K::local(xi, ax.base));
  }
  template <int N, int Order>
  static void fill_local(Axis& ax, double u) {
    using K = BSpline<N>;
    const auto w0 = K::template weights<0>(u);
    std::copy(w0.begin(), w0.end(), ax.w[0].begin());
    if constexpr (Order >= 1) {
      const auto w1 = K::template weights<1>(u);
      std::copy(w1.begin(), w1.end(), ax.w[1].begin());
    }
    if constexpr (Order >= 2) {
      const auto w2 = K::template weights<2>(u);
      std::copy(w2.begin(), w2.end(), ax.w[2].begin());
    }
  }

  // C[r_0 + R r_1 + ... + R^a r_a] = sum_k prod_{b<=a} w_b^{(r_b)}[k_b] * f(base + k)
  template <int a, int Order>
  static std::array<double, pow_int(Order + 1, a + 1)>
  contract(const double* p, const std::array<std::int64_t, D>& st, const Axes& ax) {
    constexpr int R = Order + 1;
    constexpr int S = Degrees[a] + 1;
    std::array<double, pow_int(R, a + 1)> C{};
    if constexpr (a == 0) {
      for (int k = 0; k < S; ++k) {
        const double v = p[k * st[0]];
        for (int r = 0; r < R; ++r)
          C[r] += ax[0].w[r][k] * v;
      }
    } else {
      constexpr int P = pow_int(R, a);
      for (int k = 0; k < S; ++k) {
        const auto sub = contract<a - 1, Order>(p + k * st[a], st, ax);
        for (int r = 0; r < R; ++r) {
          const double w = ax[a].w[r][k];
          for (int j = 0; j < P; ++j)
            C[j + P * r] += w * sub[j];
        }
      }
    }
    return C;
  }
};

/// {N, ..., N}: the degrees of a uniform stencil.
template <int D>
constexpr IVec<D> uniform_degrees(int N) {
  IVec<D> d{};
  for (auto& v : d)
    v = N;
  return d;
}

/// The same degree N on every axis. (A named constexpr function, not a lambda, as the template
/// argument: g++ 12 cannot use an alias whose argument is a lambda inside another class template.)
template <int D, int N>
using UniformStencil = TensorStencil<D, uniform_degrees<D>(N)>;

} // namespace anydim
