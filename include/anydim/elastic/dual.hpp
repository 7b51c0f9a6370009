#pragma once
// Forward-mode second-order dual numbers over a small fixed number of variables (docs/design.md §1.7).
//
// A Dual<N> carries a value, its gradient with respect to N independent variables and the
// (symmetric) Hessian, stored packed (upper triangle, N(N+1)/2 entries). Stencil energies are
// written once as templates over an anydim::Scalar; instantiated with double they give the value,
// with Dual<N> the exact gradient and Hessian (no truncation error: every elementary operation
// applies the first- and second-order chain rule exactly). Dual<N> models anydim::Scalar and has
// Eigen::NumTraits, so Eigen::Matrix<Dual<N>, 3, 1> vectors work (cross, dot, norm).
#include <anydim/core/scalar.hpp>

#include <array>
#include <cmath>
#include <Eigen/Core>

namespace anydim {

template <int N>
requires(N > 0) class Dual {
public:
  static constexpr int variables = N;
  static constexpr int packed = N * (N + 1) / 2;

  /// Index of the Hessian entry (i, j) in packed storage (any order of i and j).
  static constexpr int hindex(int i, int j) {
    if (i > j) std::swap(i, j);
    return i * N - i * (i - 1) / 2 + (j - i);
  }

  Dual() { zero_derivatives(); }
  Dual(double value) : v_(value) { zero_derivatives(); } // NOLINT: implicit like a real number

  /// The independent variable number `index` with the given value.
  static Dual variable(double value, int index) {
    Dual d(value);
    d.g_[static_cast<std::size_t>(index)] = 1.0;
    return d;
  }

  /// The number with the given value, gradient and packed Hessian (upper triangle, hindex order).
  static Dual with_derivatives(double value, const std::array<double, N>& gradient,
                               const std::array<double, packed>& hessian) {
    Dual d;
    d.v_ = value;
    d.g_ = gradient;
    d.h_ = hessian;
    return d;
  }

  [[nodiscard]] double value() const { return v_; }
  [[nodiscard]] double d(int i) const { return g_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double dd(int i, int j) const { return h_[static_cast<std::size_t>(hindex(i, j))]; }
  [[nodiscard]] const std::array<double, N>& gradient_array() const { return g_; }
  [[nodiscard]] const std::array<double, packed>& hessian_packed() const { return h_; }

  [[nodiscard]] Eigen::Matrix<double, N, 1> gradient() const {
    Eigen::Matrix<double, N, 1> r;
    for (int i = 0; i < N; ++i)
      r[i] = g_[static_cast<std::size_t>(i)];
    return r;
  }
  [[nodiscard]] Eigen::Matrix<double, N, N> hessian() const {
    Eigen::Matrix<double, N, N> r;
    int k = 0;
    for (int i = 0; i < N; ++i)
      for (int j = i; j < N; ++j, ++k)
        r(i, j) = r(j, i) = h_[static_cast<std::size_t>(k)];
    return r;
  }

  // --- chain rule helpers ------------------------------------------------------------------------
  /// f(a) given f(a.v), f'(a.v), f''(a.v).
  static Dual apply(const Dual& a, double f, double f1, double f2) {
    Dual r(f);
    for (int i = 0; i < N; ++i)
      r.g_[i] = f1 * a.g_[i];
    int k = 0;
    for (int i = 0; i < N; ++i) {
      const double gi = f2 * a.g_[i];
      for (int j = i; j < N; ++j, ++k)
        r.h_[k] = f1 * a.h_[k] + gi * a.g_[j];
    }
    return r;
  }
  /// f(a, b) given the value and the partial derivatives up to second order.
  static Dual apply2(const Dual& a, const Dual& b, double f, double fa, double fb, double faa, double fab,
                     double fbb) {
    Dual r(f);
    for (int i = 0; i < N; ++i)
      r.g_[i] = fa * a.g_[i] + fb * b.g_[i];
    int k = 0;
    for (int i = 0; i < N; ++i) {
      const double ai = a.g_[i], bi = b.g_[i];
      for (int j = i; j < N; ++j, ++k) {
        const double aj = a.g_[j], bj = b.g_[j];
        r.h_[k] = fa * a.h_[k] + fb * b.h_[k] + faa * ai * aj + fbb * bi * bj + fab * (ai * bj + bi * aj);
      }
    }
    return r;
  }

  // --- arithmetic --------------------------------------------------------------------------------
  Dual& operator+=(const Dual& o) {
    v_ += o.v_;
    for (int i = 0; i < N; ++i)
      g_[i] += o.g_[i];
    for (int k = 0; k < packed; ++k)
      h_[k] += o.h_[k];
    return *this;
  }
  Dual& operator-=(const Dual& o) {
    v_ -= o.v_;
    for (int i = 0; i < N; ++i)
      g_[i] -= o.g_[i];
    for (int k = 0; k < packed; ++k)
      h_[k] -= o.h_[k];
    return *this;
  }
  Dual& operator*=(const Dual& o) {
    int k = 0;
    for (int i = 0; i < N; ++i) {
      const double ai = g_[i], bi = o.g_[i];
      for (int j = i; j < N; ++j, ++k)
        h_[k] = v_ * o.h_[k] + o.v_ * h_[k] + ai * o.g_[j] + bi * g_[j];
    }
    for (int i = 0; i < N; ++i)
      g_[i] = v_ * o.g_[i] + o.v_ * g_[i];
    v_ *= o.v_;
    return *this;
  }
  Dual& operator/=(const Dual& o) { return *this *= reciprocal(o); }
  Dual& operator+=(double s) {
    v_ += s;
    return *this;
  }
  Dual& operator-=(double s) {
    v_ -= s;
    return *this;
  }
  Dual& operator*=(double s) {
    v_ *= s;
    for (int i = 0; i < N; ++i)
      g_[i] *= s;
    for (int k = 0; k < packed; ++k)
      h_[k] *= s;
    return *this;
  }
  Dual& operator/=(double s) { return *this *= (1.0 / s); }

  friend Dual operator+(Dual a, const Dual& b) { return a += b; }
  friend Dual operator-(Dual a, const Dual& b) { return a -= b; }
  friend Dual operator*(Dual a, const Dual& b) { return a *= b; }
  friend Dual operator/(const Dual& a, const Dual& b) { return a * reciprocal(b); }
  friend Dual operator+(Dual a, double s) { return a += s; }
  friend Dual operator+(double s, Dual a) { return a += s; }
  friend Dual operator-(Dual a, double s) { return a -= s; }
  friend Dual operator-(double s, const Dual& a) {
    Dual r = -a;
    return r += s;
  }
  friend Dual operator*(Dual a, double s) { return a *= s; }
  friend Dual operator*(double s, Dual a) { return a *= s; }
  friend Dual operator/(Dual a, double s) { return a /= s; }
  friend Dual operator/(double s, const Dual& a) { return reciprocal(a) *= s; }
  Dual operator-() const {
    Dual r = *this;
    return r *= -1.0;
  }
  Dual operator+() const { return *this; }

  /// Comparisons look at the value only (branching in a stencil picks one smooth piece).
  friend bool operator==(const Dual& a, const Dual& b) { return a.v_ == b.v_; }
  friend auto operator<=>(const Dual& a, const Dual& b) { return a.v_ <=> b.v_; }
  friend bool operator==(const Dual& a, double b) { return a.v_ == b; }
  friend auto operator<=>(const Dual& a, double b) { return a.v_ <=> b; }

  static Dual reciprocal(const Dual& a) {
    const double iv = 1.0 / a.v_;
    return apply(a, iv, -iv * iv, 2.0 * iv * iv * iv);
  }

private:
  void zero_derivatives() {
    g_.fill(0.0);
    h_.fill(0.0);
  }
  double v_ = 0.0;
  std::array<double, N> g_;
  std::array<double, packed> h_;
};

// --- elementary functions (found by ADL, also from Eigen's numext) ----------------------------------
template <int N>
Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.value());
  return Dual<N>::apply(a, s, 0.5 / s, -0.25 / (s * a.value()));
}
template <int N>
Dual<N> sin(const Dual<N>& a) {
  const double s = std::sin(a.value()), c = std::cos(a.value());
  return Dual<N>::apply(a, s, c, -s);
}
template <int N>
Dual<N> cos(const Dual<N>& a) {
  const double s = std::sin(a.value()), c = std::cos(a.value());
  return Dual<N>::apply(a, c, -s, -c);
}
template <int N>
Dual<N> exp(const Dual<N>& a) {
  const double e = std::exp(a.value());
  return Dual<N>::apply(a, e, e, e);
}
template <int N>
Dual<N> log(const Dual<N>& a) {
  const double iv = 1.0 / a.value();
  return Dual<N>::apply(a, std::log(a.value()), iv, -iv * iv);
}
template <int N>
Dual<N> atan(const Dual<N>& a) {
  const double x = a.value(), q = 1.0 / (1.0 + x * x);
  return Dual<N>::apply(a, std::atan(x), q, -2.0 * x * q * q);
}
template <int N>
Dual<N> abs(const Dual<N>& a) {
  return a.value() < 0 ? -a : a;
}
/// atan2(y, x) with exact first and second partials (smooth away from the origin).
template <int N>
Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double yv = y.value(), xv = x.value(), r2 = xv * xv + yv * yv, ir4 = 1.0 / (r2 * r2);
  return Dual<N>::apply2(y, x, std::atan2(yv, xv), xv / r2, -yv / r2, -2.0 * xv * yv * ir4,
                         (yv * yv - xv * xv) * ir4, 2.0 * xv * yv * ir4);
}
template <int N>
Dual<N> pow(const Dual<N>& a, double p) {
  const double x = a.value(), f = std::pow(x, p);
  return Dual<N>::apply(a, f, p * f / x, p * (p - 1.0) * f / (x * x));
}

/// The value of a scalar whether it is a double or a dual number.
inline double value_of(double x) {
  return x;
}
template <int N>
double value_of(const Dual<N>& x) {
  return x.value();
}

/// True when T is one of anydim's dual numbers.
template <class T>
inline constexpr bool is_dual_v = false;
template <int N>
inline constexpr bool is_dual_v<Dual<N>> = true;

static_assert(Scalar<Dual<3>>);

} // namespace anydim

namespace Eigen {
/// Lets Eigen matrices hold dual numbers (cross products, dot products, norms).
template <int N>
struct NumTraits<anydim::Dual<N>> : NumTraits<double> {
  using Real = anydim::Dual<N>;
  using NonInteger = anydim::Dual<N>;
  using Nested = anydim::Dual<N>;
  using Literal = anydim::Dual<N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1 + N + N * (N + 1) / 2,
    AddCost = 1 + N + N * (N + 1) / 2,
    MulCost = 3 * (1 + N + N * (N + 1) / 2)
  };
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<anydim::Dual<N>, double, BinaryOp> {
  using ReturnType = anydim::Dual<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, anydim::Dual<N>, BinaryOp> {
  using ReturnType = anydim::Dual<N>;
};
} // namespace Eigen
