#pragma once
// Orthonormal frames at a connection and the angles measured between two of them (thesis §5.1-5.2).
//
// Every connection compares two frames {m1, m2, m3} and {n1, n2, n3}, one per side, at the shared
// vertex (point connection) or edge (curve connection). m3 / n3 are the twisting axes (the rod
// centreline, a shell's bisector or vertex normal, a solid's inward normal, or the shared edge).
// All functions are templates over the scalar type so that the energies built from them are
// differentiated exactly by Dual<N> (docs/design.md §1.7).
//
//   Frame<T>                         {m1, m2, m3}
//   oriented(f, s)                   {m1, s m2, s m3}: the same frame with the axis reversed (s = -1)
//   transported_twist(m, n, r)       eq. 5.2-5.3: the angle of P_{m3->n3} R_{m3}(-r) m1 in n's frame
//   curve_angle(m, n, r)             eq. 5.9: the angle of n1 in m's frame rotated by r about m3
//   axis_in_frame(m, n3)             eq. 5.4: d = (n3.m1, n3.m2, n3.m3)
//   angle_squared_from_chord(s)      omega^2 for the chord s = |d - d_bar|^2 (eq. 5.5), smooth at 0
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>
#include <cmath>
#include <numbers>

namespace anydim {

/// An orthonormal frame {m1, m2, m3} (m3 the twisting axis, m2 = m3 x m1).
template <class T>
using Frame = std::array<Vec3T<T>, 3>;

/// The frame with its axis reversed when s = -1 ({m1, -m2, -m3} stays right-handed); s = +1: unchanged.
template <class T>
Frame<T> oriented(const Frame<T>& f, int s) {
  if (s > 0) return f;
  return {f[0], Vec3T<T>(-f[1]), Vec3T<T>(-f[2])};
}

/// Unit vector of v (NaN for v = 0: callers check admissibility on the double values first).
template <class T>
Vec3T<T> unit(const Vec3T<T>& v) {
  using std::sqrt;
  return v / sqrt(v.squaredNorm());
}

/// A frame from an axis and a first-director candidate: m3 = unit(axis), m1 = unit(u - (u.m3) m3).
template <class T>
Frame<T> frame_from_axis(const Vec3T<T>& axis, const Vec3T<T>& u) {
  const Vec3T<T> m3 = unit<T>(axis);
  const Vec3T<T> m1 = unit<T>(Vec3T<T>(u - m3 * u.dot(m3)));
  return {m1, m3.cross(m1), m3};
}

/// True when every director of f is finite (a degenerate side produces NaN).
template <class T>
bool finite_frame(const Frame<T>& f) {
  for (const auto& v : f)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(value_of(v[k]))) return false;
  return true;
}

/// Point-connection twist measure (eq. 5.2, with the pre-rotation of Incremental II, eq. 5.3):
/// m1 is first rotated by -r about m3, then parallel transported from m3 to n3 (the minimal rotation
/// about m3 x n3, Fig. 5.3), and its angle in n's frame is returned:
///   atan2(m1'^PT . n2, m1'^PT . n1),   m1' = cos(r) m1 - sin(r) m2.
/// With r = 0 this is the direct angle delta; with r = delta_old it is the increment delta - delta_old.
/// Smooth wherever m3 . n3 > -1.
template <class T>
T transported_twist(const Frame<T>& m, const Frame<T>& n, double r) {
  using std::atan2;
  const Vec3T<T> m1r = m[0] * std::cos(r) - m[1] * std::sin(r);
  const Vec3T<T> p = parallel_transport<T>(m1r, m[2], n[2]);
  return atan2(p.dot(n[1]), p.dot(n[0]));
}

/// Curve-connection angle (eq. 5.9) about the shared axis m3 = n3: the angle of n1 in m's frame,
/// with m's directors first rotated by r about m3 (Incremental II):
///   atan2(n1 . m2', n1 . m1'),   m1' = cos(r) m1 + sin(r) m2,  m2' = cos(r) m2 - sin(r) m1.
/// No parallel transport is needed: both axes are the shared edge.
template <class T>
T curve_angle(const Frame<T>& m, const Frame<T>& n, double r) {
  using std::atan2;
  const double c = std::cos(r), s = std::sin(r);
  const Vec3T<T> m1r = m[0] * c + m[1] * s;
  const Vec3T<T> m2r = m[1] * c - m[0] * s;
  return atan2(n[0].dot(m2r), n[0].dot(m1r));
}

/// eq. 5.4: the second frame's axis n3 expressed in the first frame, d = (n3.m1, n3.m2, n3.m3).
template <class T>
Vec3T<T> axis_in_frame(const Frame<T>& m, const Vec3T<T>& n3) {
  return Vec3T<T>(n3.dot(m[0]), n3.dot(m[1]), n3.dot(m[2]));
}

namespace detail {
/// g(s) = omega^2 with omega the angle between two unit vectors at chord s = |a - b|^2
/// (omega = 2 asin(sqrt(s)/2)), and g', g''. The series 2 sum_n s^n / (n^2 C(2n, n)) is used for
/// s < 1/2 (ratio < 1/8 per term: 20 terms reach round-off), the closed form above it, where its
/// cancellation is harmless. g is analytic on [0, 4); the caller keeps s away from 4 (omega = pi).
inline void chord_angle_squared(double s, double& g, double& g1, double& g2) {
  if (s < 0.5) {
    g = g1 = g2 = 0.0;
    double c = 1.0;  // C(2n, n)
    double sp = 1.0; // s^(n-2)
    for (int n = 1; n <= 24; ++n) {
      c = (n == 1) ? 2.0 : c * (2.0 * n) * (2.0 * n - 1.0) / (static_cast<double>(n) * n);
      const double a = 2.0 / (static_cast<double>(n) * n * c); // coefficient of s^n
      // s^n = s^2 * sp for n >= 2
      if (n == 1) {
        g += a * s;
        g1 += a;
      } else {
        g += a * s * s * sp;
        g1 += a * n * s * sp;
        g2 += a * n * (n - 1) * sp;
        sp *= s;
      }
    }
    return;
  }
  const double w = 2.0 * std::asin(std::sqrt(s) / 2.0), q = s * (4.0 - s), sq = std::sqrt(q);
  g = w * w;
  g1 = 2.0 * w / sq;
  g2 = 2.0 / q - w * (4.0 - 2.0 * s) / (q * sq);
}
} // namespace detail

/// omega^2 from the chord s = |d - d_bar|^2 of two unit vectors (eq. 5.5's bending angle), smooth at
/// s = 0 (no square root of the chord), exact first and second derivatives for Dual<N>.
template <class T>
T angle_squared_from_chord(const T& s) {
  double g, g1, g2;
  detail::chord_angle_squared(value_of(s), g, g1, g2);
  if constexpr (is_dual_v<T>)
    return T::apply(s, g, g1, g2);
  else
    return g;
}

/// Angle tracking policies for twist (point) and rotation (curve) angles (§5.1.1). A policy turns a
/// measure -- measure(r) = the direct angle with the reference director pre-rotated by r, i.e.
/// (delta - r) up to a multiple of 2 pi -- and the angle delta_old of the last accepted step into
/// the current angle. delta_old is a constant during a step (updated in end_step), so the result is
/// a smooth function of the DOFs.
///
///   DirectAngle    delta = measure(0): wraps to (-pi, pi] and forgets accumulated turns (Fig. 5.10)
///   IncrementalI   delta = measure(0) + 2 pi k, k the integer bringing it nearest to delta_old
///   IncrementalII  delta = delta_old + measure(delta_old)                            (eq. 5.3)
/// Both incremental schemes give the same value as long as an increment stays below pi per step.
struct DirectAngle {
  static constexpr const char* name = "direct";
  template <class T, class Measure>
  static T angle(const Measure& measure, double /*old*/) {
    return measure(0.0);
  }
};
struct IncrementalI {
  static constexpr const char* name = "incremental I";
  template <class T, class Measure>
  static T angle(const Measure& measure, double old) {
    constexpr double two_pi = 2.0 * std::numbers::pi;
    const T phi = measure(0.0);
    return phi + T(two_pi * std::round((old - value_of(phi)) / two_pi));
  }
};
struct IncrementalII {
  static constexpr const char* name = "incremental II";
  template <class T, class Measure>
  static T angle(const Measure& measure, double old) {
    return T(old) + measure(old);
  }
};

/// A type usable as the angle policy of a connection.
template <class P>
concept AnglePolicy = requires(double old) {
  { P::name } -> std::convertible_to<const char*>;
  {
    P::template angle<double>([](double r) { return -r; }, old)
    } -> std::same_as<double>;
  {
    P::template angle<Dual<1>>([](double r) { return Dual<1>(-r); }, old)
    } -> std::same_as<Dual<1>>;
};

static_assert(AnglePolicy<DirectAngle> && AnglePolicy<IncrementalI> && AnglePolicy<IncrementalII>);

} // namespace anydim
