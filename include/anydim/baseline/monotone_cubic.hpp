#pragma once
// Monotone cubic interpolation of MAC face velocities, componentwise (thesis §9.4 and ch. 10, the
// "monotonic cubic" of Fig. 7.1 / 10.2; Fritsch and Carlson 1980, as used by Fedkiw et al. 2001).
//
// 1D: on the interval [f_k, f_{k+1}] (unit spacing in sample coordinates) the cubic Hermite
//   p(t) = h00(t) f_k + h10(t) m_k + h01(t) f_{k+1} + h11(t) m_{k+1}
// with node slopes m_k from the three samples around node k:
//   m_k = 0                                          if (f_k - f_{k-1}) (f_{k+1} - f_k) <= 0
//   m_k = sign * min(|c_k|, 3 |f_k - f_{k-1}|, 3 |f_{k+1} - f_k|)   otherwise,  c_k = (f_{k+1} - f_{k-1})
//   / 2.
// This is Fritsch-Carlson's construction with the square [0, 3]^2 as the admissible region for
// (alpha, beta) = (m_k, m_{k+1}) / delta_k (their sufficient monotonicity condition): every interval
// is monotone and stays within [min, max] of its end samples for ANY data, the node slope is shared
// by the two intervals (C^1 along a line), linear data is reproduced exactly (c_k = delta), and the
// slope is a *continuous* function of the data (it tends to 0 as a secant tends to 0).
//
// D dimensions: the 1D rule is applied axis by axis (axis 0 first, then axis 1 on the four
// intermediate values, ...) on a 4^D stencil. Because each 1D step interpolates its samples at the
// nodes and its slopes depend continuously on the data, the result is continuous everywhere --
// unlike a Catmull-Rom slope that is zeroed when it disagrees with the cell's secant sign (Jet's
// "monotonic Catmull-Rom"): along the second axis that secant is built from first-axis results and
// changes sign *inside* a cell, so the zeroing switches on and off there and the value jumps.
// Along every axis the value stays within [min, max] of the cell's 2^D corner samples (no overshoot).
// Monotonicity: data that vary along one axis only, or monotone *separable* data (sums, positive
// products of per-axis monotone sequences), give an interpolant monotone along every axis. General
// non-separable monotone data can give small non-monotone wiggles along the earlier axes (inside the
// corner-sample bounds): no scheme whose slopes depend on the data can be order-preserving in its
// outer samples, so the sequential tensor product cannot be; exact monotone bicubic interpolation is
// the separate Carlson-Fritsch (1985) construction, not what the thesis's baseline uses.
//
// Boundary: the stencil uses every stored sample, ghost layers included. An end node of the
// sample range gets its missing outer neighbour by linear extrapolation (slope = the end secant,
// still monotone), and queries beyond the first / last sample are clamped to it (constant
// extrapolation, zero derivative along that axis) -- the same clamping as MacMultilinear. For a
// face component u_a this means: along a the samples reach the walls; along the other axes the
// value is constant within h/2 of the walls.
//
// Pointwise this interpolant is NOT divergence free (like every componentwise direct interpolant).
#include <anydim/core/velocity_field.hpp>
#include <anydim/grid/mac.hpp>
#include <anydim/kernel/stencil.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

namespace anydim {

namespace detail {

/// Value plus the gradient with respect to the query point (G = D), or value only (G = 0).
template <int G>
struct HermiteDual {
  double v = 0.0;
  std::array<double, G> g{};
};
template <int G>
HermiteDual<G> operator+(const HermiteDual<G>& a, const HermiteDual<G>& b) {
  HermiteDual<G> r{a.v + b.v, {}};
  for (int i = 0; i < G; ++i)
    r.g[i] = a.g[i] + b.g[i];
  return r;
}
template <int G>
HermiteDual<G> operator-(const HermiteDual<G>& a, const HermiteDual<G>& b) {
  HermiteDual<G> r{a.v - b.v, {}};
  for (int i = 0; i < G; ++i)
    r.g[i] = a.g[i] - b.g[i];
  return r;
}
template <int G>
HermiteDual<G> operator*(double s, const HermiteDual<G>& a) {
  HermiteDual<G> r{s * a.v, {}};
  for (int i = 0; i < G; ++i)
    r.g[i] = s * a.g[i];
  return r;
}

/// Fritsch-Carlson node slopes with the [0, 3]^2 region (see the header comment). Returns the
/// slopes at both ends of the interval [f0, f1] from the samples fm, f0, f1, f2.
struct FritschCarlsonSlopes {
  template <class T>
  static T node(const T& l, const T& c, const T& r) {
    const T dl = c - l, dr = r - c;
    if (dl.v * dr.v <= 0.0) return T{};
    const T mid = 0.5 * (dl + dr);
    const T a = 3.0 * dl, b = 3.0 * dr;
    const double am = std::abs(mid.v), aa = std::abs(a.v), ab = std::abs(b.v);
    if (am <= aa && am <= ab) return mid;
    return aa <= ab ? a : b;
  }
  /// Value-only version without branches (the limiter's branch is data dependent and unpredictable).
  static HermiteDual<0> node(const HermiteDual<0>& l, const HermiteDual<0>& c, const HermiteDual<0>& r) {
    const double dl = c.v - l.v, dr = r.v - c.v, mid = 0.5 * (dl + dr);
    const double m = std::min(std::abs(mid), 3.0 * std::min(std::abs(dl), std::abs(dr)));
    return HermiteDual<0>{dl * dr > 0.0 ? std::copysign(m, mid) : 0.0, {}};
  }
  template <class T>
  static std::pair<T, T> slopes(const T& fm, const T& f0, const T& f1, const T& f2) {
    return {node(fm, f0, f1), node(f0, f1, f2)};
  }
};

/// Axis-by-axis cubic Hermite interpolation on a 4^D stencil with a slope rule (FritschCarlsonSlopes
/// for MonotoneCubic; tests plug in other rules to show why this one is continuous).
template <int D, class Slopes>
struct TensorHermite {
  struct Axis {
    std::array<int, 4> idx{}; // sample indices base-1 .. base+2, clamped into the stored range
    bool lo_missing = false, hi_missing = false, single = false;
    std::array<double, 4> w{};  // Hermite weights h00, h10, h01, h11 at t (shared by every line)
    std::array<double, 4> dw{}; // their t-derivatives / h (0 along a clamped axis)
  };

  template <bool Gradient>
  static StencilResult<D> evaluate(const Field<D>& f, const Vec<D>& x) {
    constexpr int G = Gradient ? D : 0;
    std::array<Axis, D> ax{};
    const auto& lat = f.lattice();
    for (int a = 0; a < D; ++a) {
      const double xi = (x[a] - lat.origin()[a]) / lat.h() - (contains(f.orientation(), a) ? 0.5 : 0.0);
      const int lo = -f.ghost(), hi = f.extent(a) + f.ghost() - 1;
      Axis& A = ax[a];
      double c = xi;
      bool clamped = false;
      if (!(c >= lo)) c = lo, clamped = true; // also catches NaN: constant, never reads outside
      if (c > hi) c = hi, clamped = true;
      int base = static_cast<int>(std::floor(c));
      base = std::clamp(base, lo, std::max(lo, hi - 1));
      const double t = hi > lo ? c - base : 0.0;
      for (int m = 0; m < 4; ++m)
        A.idx[m] = std::clamp(base - 1 + m, lo, hi);
      A.lo_missing = base - 1 < lo;
      A.hi_missing = base + 2 > hi;
      A.single = hi == lo;
      const double t2 = t * t, t3 = t2 * t;
      A.w = {2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2};
      if (!clamped) {
        const double ih = 1.0 / lat.h(), d00 = (6 * t2 - 6 * t) * ih;
        A.dw = {d00, (3 * t2 - 4 * t + 1) * ih, -d00, (3 * t2 - 2 * t) * ih};
      }
    }
    std::array<std::int64_t, D> st{};
    for (int a = 0; a < D; ++a)
      st[a] = f.stride(a);
    IVec<D> zero{};
    const double* p = f.data() + f.offset(zero);
    const auto r = contract<D - 1, G>(p, st, ax);
    StencilResult<D> out;
    out.value = r.v;
    if constexpr (Gradient)
      for (int a = 0; a < D; ++a)
        out.gradient[a] = r.g[a];
    return out;
  }

private:
  template <int a, int G>
  static HermiteDual<G> contract(const double* p, const std::array<std::int64_t, D>& st,
                                 const std::array<Axis, D>& ax) {
    const Axis& A = ax[a];
    std::array<HermiteDual<G>, 4> f{};
    if constexpr (a == 0) {
      for (int m = 0; m < 4; ++m)
        f[m].v = p[A.idx[m] * st[0]];
    } else {
      f[1] = contract<a - 1, G>(p + A.idx[1] * st[a], st, ax);
      f[2] = A.single ? f[1] : contract<a - 1, G>(p + A.idx[2] * st[a], st, ax);
      if (!A.lo_missing) f[0] = contract<a - 1, G>(p + A.idx[0] * st[a], st, ax);
      if (!A.hi_missing) f[3] = contract<a - 1, G>(p + A.idx[3] * st[a], st, ax);
    }
    if (A.single) f[2] = f[1];                  // a single sample along this axis: constant
    if (A.lo_missing) f[0] = 2.0 * f[1] - f[2]; // linear extrapolation at the low end
    if (A.hi_missing) f[3] = 2.0 * f[2] - f[1]; // ... and at the high end
    const auto [m0, m1] = Slopes::slopes(f[0], f[1], f[2], f[3]);
    HermiteDual<G> r = A.w[0] * f[1] + A.w[1] * m0 + A.w[2] * f[2] + A.w[3] * m1;
    if constexpr (G > 0) r.g[a] = A.dw[0] * f[1].v + A.dw[1] * m0.v + A.dw[2] * f[2].v + A.dw[3] * m1.v;
    return r;
  }
};

} // namespace detail

/// Monotone cubic (Fritsch-Carlson) interpolation of one sampled component at x (see above).
template <int D>
requires GridDimension<D>
double monotone_cubic_sample(const Field<D>& f, const Vec<D>& x) {
  return detail::TensorHermite<D, detail::FritschCarlsonSlopes>::template evaluate<false>(f, x).value;
}
/// Value and gradient of the monotone cubic interpolant (gradient exact wherever the slope limiter
/// does not switch branch; zero along clamped axes).
template <int D>
requires GridDimension<D> StencilResult<D> monotone_cubic_sample_gradient(const Field<D>& f,
                                                                          const Vec<D>& x) {
  return detail::TensorHermite<D, detail::FritschCarlsonSlopes>::template evaluate<true>(f, x);
}

/// Componentwise monotone cubic interpolation of MAC face velocities. Models VelocityFieldWithJacobian.
/// Holds a reference to the face field.
template <int D>
requires GridDimension<D>
class MonotoneCubic {
public:
  static constexpr int dimension = D;

  explicit MonotoneCubic(const FaceField<D>& u) : u_(&u) {}

  [[nodiscard]] Vec<D> velocity(const Vec<D>& x) const {
    Vec<D> v;
    for (int a = 0; a < D; ++a)
      v[a] = monotone_cubic_sample<D>(normal_component(*u_, a), x);
    return v;
  }
  /// J_ab = d u_a / d x_b of the interpolant.
  [[nodiscard]] Eigen::Matrix<double, D, D> jacobian(const Vec<D>& x) const {
    Eigen::Matrix<double, D, D> J;
    for (int a = 0; a < D; ++a)
      J.row(a) = monotone_cubic_sample_gradient<D>(normal_component(*u_, a), x).gradient.transpose();
    return J;
  }
  [[nodiscard]] const FaceField<D>& faces() const { return *u_; }

private:
  const FaceField<D>* u_;
};

} // namespace anydim
