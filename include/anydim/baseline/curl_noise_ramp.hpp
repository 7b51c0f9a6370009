#pragma once
// Curl-Noise boundary ramps (Bridson et al. 2007; thesis §9.3.1, eq. 9.16-9.18, Fig. 9.5): the
// velocity is the curl of a *ramped* potential,
//   eq. 9.17 (multiplicative):           psi'(x) = alpha(x) psi(x)
//   eq. 9.18 (target-corrected):         psi'(x) = alpha(x) psi(x) + (1 - alpha(x)) psi_t(x)
// with alpha = ramp(d(x) / d0), d the distance to the boundary and d0 the influence radius. On the
// boundary (d = 0, alpha = 0) psi' = psi_t, so the normal velocity there is the target's (zero for
// a constant target: no penetration). These are the baselines that Curl-Flow's *additive* ramp
// (eq. 11.8 / 12.12, curlflow/) is compared against: multiplication steepens / flattens psi in the
// normal direction and damps the tangential (free-slip) velocity near walls (Fig. 9.5(c), 11.6).
//
// One code path over D: the curl of a (D-2)-form potential is u_a = sum eps(a, b, S_p) d_b psi_p
// (Levi-Civita contracted with the potential component's axes S_p; docs/design.md §1.1), which is
// u = (d psi/dy, -d psi/dx) in 2D (eq. 9.16) and u = curl psi in 3D. The velocity and its Jacobian
// are analytic (product rule on the jets of psi, d and psi_t), so trace(J) = 0 to round-off wherever
// the jets are smooth.
#include <anydim/baseline/curl_noise_concepts.hpp>
#include <anydim/baseline/ramp.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/velocity_field.hpp>
#include <anydim/grid/mac.hpp>
#include <anydim/kernel/stencil.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace anydim {

namespace detail {
/// Levi-Civita symbol of a D-tuple of axes: +1 / -1 for an even / odd permutation of 0..D-1, else 0.
template <int D>
constexpr int levi_civita(std::array<int, D> t) {
  int sign = 1;
  for (int i = 0; i < D; ++i)
    for (int j = i + 1; j < D; ++j) {
      if (t[i] == t[j]) return 0;
      if (t[i] > t[j]) sign = -sign;
    }
  return sign;
}
/// eps(a, b, S_p): the coefficient of d_b psi_p in u_a.
template <int D>
constexpr int curl_sign(int a, int b, int p) {
  std::array<int, D> t{};
  t[0] = a;
  t[1] = b;
  const OrientationSet S = orientation_sets<D, D - 2>()[p];
  int k = 2;
  for (int c = 0; c < D; ++c)
    if (contains(S, c)) t[k++] = c;
  return levi_civita<D>(t);
}
} // namespace detail

/// u = curl psi from the potential's gradient (eq. 9.16 in 2D, u = curl psi in 3D).
template <int D>
Vec<D> curl_of(const PotentialJet<D>& j) {
  Vec<D> u = Vec<D>::Zero();
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b)
      for (int p = 0; p < potential_components<D>; ++p)
        if (const int s = detail::curl_sign<D>(a, b, p)) u[a] += s * j.gradient(p, b);
  return u;
}
/// Jacobian J_ae = d u_a / d x_e of u = curl psi, from the potential's Hessians.
template <int D>
Eigen::Matrix<double, D, D> curl_jacobian_of(const PotentialJet<D>& j) {
  Eigen::Matrix<double, D, D> J = Eigen::Matrix<double, D, D>::Zero();
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b)
      for (int p = 0; p < potential_components<D>; ++p)
        if (const int s = detail::curl_sign<D>(a, b, p)) J.row(a) += s * j.hessian[p].row(b);
  return J;
}

/// psi(x) = c + G x: a constant or linear potential (a uniform flow), e.g. a ramp target psi_t.
template <int D>
requires GridDimension<D>
struct AffinePotential {
  static constexpr int dimension = D;
  static constexpr int C = potential_components<D>;
  Vec<C> constant = Vec<C>::Zero();
  Eigen::Matrix<double, C, D> slope = Eigen::Matrix<double, C, D>::Zero();
  [[nodiscard]] PotentialJet<D> potential(const Vec<D>& x) const {
    PotentialJet<D> j;
    j.value = constant + slope * x;
    j.gradient = slope;
    return j;
  }
};

/// Distance to the walls of the box [lo, hi]: d = min_a min(x_a - lo_a, hi_a - x_a), positive
/// inside; gradient = inward unit normal of the nearest wall (the first one on ties), Hessian 0.
/// Outside the box d < 0 (the nearest-plane distance, not the Euclidean one at corners).
/// Non-smooth on the planes where two walls are equally near (the box's medial axis).
template <int D>
requires GridDimension<D>
struct BoxDistance {
  static constexpr int dimension = D;
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Ones();
  [[nodiscard]] DistanceJet<D> distance(const Vec<D>& x) const {
    DistanceJet<D> j;
    double best = std::numeric_limits<double>::infinity();
    int axis = 0;
    double sign = 1.0;
    for (int a = 0; a < D; ++a) {
      if (x[a] - lo[a] < best) best = x[a] - lo[a], axis = a, sign = 1.0;
      if (hi[a] - x[a] < best) best = hi[a] - x[a], axis = a, sign = -1.0;
    }
    j.value[0] = best;
    j.gradient(0, axis) = sign;
    return j;
  }
};

/// A grid potential (PotentialField<D>: 2D nodal stream function, 3D edge vector potential)
/// sampled with degree-N B-splines (clamped outside the samples, like MacMultilinear); N >= 3 gives
/// a C^2 potential whose velocity Jacobian is continuous. Holds a reference to the field.
template <int D, int N = 3>
requires GridDimension<D> &&(N >= 1) class SampledPotential {
public:
  static constexpr int dimension = D;
  using Stencil = UniformStencil<D, N>;
  explicit SampledPotential(const PotentialField<D>& psi) : psi_(&psi) {}
  [[nodiscard]] PotentialJet<D> potential(const Vec<D>& x) const {
    PotentialJet<D> j;
    for (int p = 0; p < potential_components<D>; ++p) {
      const auto r = Stencil::template evaluate_clamped<2>((*psi_)[p], x);
      j.value[p] = r.value;
      j.gradient.row(p) = r.gradient.transpose();
      j.hessian[p] = r.hessian;
    }
    return j;
  }

private:
  const PotentialField<D>* psi_;
};

/// Velocity field u = curl psi' with psi' = alpha psi + (1 - alpha) psi_t, alpha = Ramp(d / d0)
/// (eq. 9.18; eq. 9.17 for the default zero target). Models VelocityFieldWithJacobian.
template <PotentialFunction P, DistanceFunction F, RampFunction Ramp = BridsonRamp,
          PotentialFunction Target = AffinePotential<P::dimension>>
requires(F::dimension == P::dimension && Target::dimension == P::dimension) class CurlNoiseRamp {
public:
  static constexpr int dimension = P::dimension;
  static constexpr int D = dimension;
  static constexpr int C = potential_components<D>;

  /// Throws input_error unless d0 is positive and finite.
  CurlNoiseRamp(P psi, F distance, double d0, Target target = {})
      : psi_(std::move(psi)), dist_(std::move(distance)), target_(std::move(target)), d0_(d0) {
    if (!(d0 > 0.0) || !std::isfinite(d0))
      raise<input_error>("CurlNoiseRamp: influence radius d0 = ", d0, " must be positive and finite");
  }

  /// alpha = Ramp(d / d0) as a jet (value, gradient, Hessian).
  [[nodiscard]] DistanceJet<D> alpha(const Vec<D>& x) const {
    const DistanceJet<D> d = dist_.distance(x);
    const double r = d.value[0] / d0_;
    const double a1 = Ramp::derivative(r) / d0_, a2 = Ramp::second_derivative(r) / (d0_ * d0_);
    DistanceJet<D> al;
    al.value[0] = Ramp::value(r);
    al.gradient = a1 * d.gradient;
    al.hessian[0] = a2 * d.gradient.transpose() * d.gradient + a1 * d.hessian[0];
    return al;
  }

  /// The ramped potential psi' = psi_t + alpha (psi - psi_t) (eq. 9.18 rearranged) and its
  /// derivatives by the product rule.
  [[nodiscard]] PotentialJet<D> ramped_potential(const Vec<D>& x) const {
    const PotentialJet<D> s = psi_.potential(x);
    const PotentialJet<D> t = target_.potential(x);
    const DistanceJet<D> al = alpha(x);
    const double a = al.value[0];
    const Vec<D> ga = al.gradient.row(0).transpose();
    PotentialJet<D> out;
    for (int p = 0; p < C; ++p) {
      const double dv = s.value[p] - t.value[p];
      const Vec<D> dg = (s.gradient.row(p) - t.gradient.row(p)).transpose();
      out.value[p] = t.value[p] + a * dv;
      out.gradient.row(p) = (t.gradient.row(p).transpose() + a * dg + dv * ga).transpose();
      out.hessian[p] = t.hessian[p] + a * (s.hessian[p] - t.hessian[p]) + ga * dg.transpose() +
                       dg * ga.transpose() + dv * al.hessian[0];
    }
    return out;
  }

  [[nodiscard]] Vec<D> velocity(const Vec<D>& x) const { return curl_of<D>(ramped_potential(x)); }
  [[nodiscard]] Eigen::Matrix<double, D, D> jacobian(const Vec<D>& x) const {
    return curl_jacobian_of<D>(ramped_potential(x));
  }

  [[nodiscard]] double influence_radius() const { return d0_; }
  [[nodiscard]] const P& potential() const { return psi_; }
  [[nodiscard]] const F& distance() const { return dist_; }
  [[nodiscard]] const Target& target() const { return target_; }

private:
  P psi_;
  F dist_;
  Target target_;
  double d0_;
};

/// eq. 9.17: Bridson's multiplicative ramp of psi to zero at the boundary.
template <RampFunction Ramp = BridsonRamp, PotentialFunction P, DistanceFunction F>
auto multiplicative_ramp(P psi, F distance, double d0) {
  return CurlNoiseRamp<P, F, Ramp>(std::move(psi), std::move(distance), d0);
}

/// eq. 9.18: multiplicative ramp to the target potential psi_t instead of zero.
template <RampFunction Ramp = BridsonRamp, PotentialFunction P, DistanceFunction F, PotentialFunction T>
auto target_corrected_ramp(P psi, F distance, T target, double d0) {
  return CurlNoiseRamp<P, F, Ramp, T>(std::move(psi), std::move(distance), d0, std::move(target));
}

} // namespace anydim
