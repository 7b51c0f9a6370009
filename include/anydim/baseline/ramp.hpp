#pragma once
// Ramp functions for boundary ramping of potentials: alpha = ramp(d(x) / d0), with d the distance
// to the boundary and d0 the influence radius (thesis §9.3.1, §11.2.3, §12.3). A ramp is a small
// static policy: value, first and second derivative of a function of r = d / d0 that is 0 at the
// boundary (r = 0) and 1 from the edge of the influence region on (r >= 1).
//
//  * BridsonRamp (Bridson et al. 2007, §9.3.1): ramp(r) = 15/8 r - 10/8 r^3 + 3/8 r^5 on (-1, 1),
//    +-1 outside; odd, C^2, ramp'(0) = 15/8 (so a multiplicatively ramped potential keeps a
//    tangential velocity at the wall: free slip). The thesis uses it in 2D.
//  * SmoothstepRamp (§12.3.2 "a standard smoothstep"): 3 r^2 - 2 r^3 on [0, 1], 0 below, 1 above;
//    C^1, ramp'(0) = 0. Meant for *additive* ramping (eq. 11.8, 12.12); as a multiplicative ramp
//    it gives zero velocity at the wall (no slip).
//
// Curl-Flow's additive ramp (curlflow/) and the Curl-Noise baselines (curl_noise_ramp.hpp) share
// these policies.
#include <cmath>
#include <concepts>

namespace anydim {

/// A ramp policy: R::value(r), R::derivative(r), R::second_derivative(r) for r = d / d0.
template <class R>
concept RampFunction = requires(double r) {
  { R::value(r) } -> std::convertible_to<double>;
  { R::derivative(r) } -> std::convertible_to<double>;
  { R::second_derivative(r) } -> std::convertible_to<double>;
};

/// Bridson's smooth ramp (thesis §9.3.1).
struct BridsonRamp {
  static double value(double r) {
    if (r >= 1.0) return 1.0;
    if (r <= -1.0) return -1.0;
    const double r2 = r * r;
    return r * (15.0 / 8.0 - r2 * (10.0 / 8.0 - r2 * (3.0 / 8.0)));
  }
  static double derivative(double r) {
    if (std::abs(r) >= 1.0) return 0.0;
    const double s = 1.0 - r * r;
    return 15.0 / 8.0 * s * s;
  }
  static double second_derivative(double r) {
    if (std::abs(r) >= 1.0) return 0.0;
    return -7.5 * r * (1.0 - r * r);
  }
};

/// The standard cubic smoothstep on [0, 1] (thesis §12.3.2).
struct SmoothstepRamp {
  static double value(double r) {
    if (r >= 1.0) return 1.0;
    if (r <= 0.0) return 0.0;
    return r * r * (3.0 - 2.0 * r);
  }
  static double derivative(double r) {
    if (r >= 1.0 || r <= 0.0) return 0.0;
    return 6.0 * r * (1.0 - r);
  }
  static double second_derivative(double r) {
    if (r >= 1.0 || r <= 0.0) return 0.0;
    return 6.0 - 12.0 * r;
  }
};

} // namespace anydim
