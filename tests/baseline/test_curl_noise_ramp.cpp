// Curl-Noise ramps (eq. 9.16-9.18): the curl of a ramped potential is divergence free, does not
// penetrate the walls, and the target-corrected ramp keeps the target's normal flow (Fig. 9.5).
#include <anydim/baseline/curl_noise_ramp.hpp>

#include <doctest/doctest.h>

#include <random>

using namespace anydim;

namespace {
template <int D, class R>
struct Case {
  static constexpr int value = D;
  using Ramp = R;
};

// psi_p(x) = sum_k A_pk sin(w_pk . x + phi_pk): a smooth "noise" potential with analytic jets.
template <int D>
struct FourierPotential {
  static constexpr int dimension = D;
  static constexpr int C = potential_components<D>;
  struct Mode {
    int p;
    double A, phi;
    Vec<D> w;
  };
  std::vector<Mode> modes;
  explicit FourierPotential(unsigned seed, int count = 6) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int k = 0; k < count * C; ++k) {
      Mode m{k % C, 0.3 * U(rng), 3.0 * U(rng), Vec<D>::Zero()};
      for (int a = 0; a < D; ++a)
        m.w[a] = 2.0 * M_PI * 1.5 * U(rng);
      modes.push_back(m);
    }
  }
  PotentialJet<D> potential(const Vec<D>& x) const {
    PotentialJet<D> j;
    for (const auto& m : modes) {
      const double s = std::sin(m.w.dot(x) + m.phi), c = std::cos(m.w.dot(x) + m.phi);
      j.value[m.p] += m.A * s;
      j.gradient.row(m.p) += m.A * c * m.w.transpose();
      j.hessian[m.p] -= m.A * s * m.w * m.w.transpose();
    }
    return j;
  }
};

// psi + psi_t, for the target-corrected test.
template <int D>
struct SumPotential {
  static constexpr int dimension = D;
  FourierPotential<D> a;
  AffinePotential<D> b;
  PotentialJet<D> potential(const Vec<D>& x) const {
    auto j = a.potential(x);
    const auto k = b.potential(x);
    j.value += k.value;
    j.gradient += k.gradient;
    return j;
  }
};

// The potential component p with eps(0, 1, S_p) = +1: psi_p = U y gives the uniform flow u = (U, 0, ..)
// (2D: the stream function; 3D: psi_z).
template <int D>
int uniform_flow_component() {
  for (int p = 0; p < potential_components<D>; ++p)
    if (detail::curl_sign<D>(0, 1, p) == 1) return p;
  return -1;
}
template <int D>
AffinePotential<D> uniform_flow(double U) {
  AffinePotential<D> t;
  t.slope(uniform_flow_component<D>(), 1) = U;
  return t;
}

// Which wall of the unit box is nearest, and whether r = d / d0 is on one side of 1: the FD stencil
// must not straddle the medial axis of the box (grad d jumps) or the end of the ramp.
template <int D>
int regime(const Vec<D>& x, double d0) {
  int best = 0;
  double bd = 1e300;
  for (int a = 0; a < D; ++a) {
    if (x[a] < bd) bd = x[a], best = 2 * a;
    if (1 - x[a] < bd) bd = 1 - x[a], best = 2 * a + 1;
  }
  return best + (bd >= d0 ? 100 : 0);
}

template <int D>
Vec<D> random_point(std::mt19937& rng, double lo = 0.0, double hi = 1.0) {
  std::uniform_real_distribution<double> U(lo, hi);
  Vec<D> x;
  for (int a = 0; a < D; ++a)
    x[a] = U(rng);
  return x;
}
} // namespace

TEST_CASE_TEMPLATE("curl of a ramped potential is divergence free (analytic and finite differences)", T,
                   Case<2, BridsonRamp>, Case<3, BridsonRamp>, Case<2, SmoothstepRamp>,
                   Case<3, SmoothstepRamp>) {
  constexpr int D = T::value;
  const double d0 = 0.125;
  BoxDistance<D> box;
  const auto mult = multiplicative_ramp<typename T::Ramp>(FourierPotential<D>(3), box, d0);
  const auto corr =
      target_corrected_ramp<typename T::Ramp>(FourierPotential<D>(4), box, uniform_flow<D>(0.7), d0);
  static_assert(VelocityFieldWithJacobian<decltype(mult)> && VelocityFieldWithJacobian<decltype(corr)>);
  std::mt19937 rng(7);
  double tr_mult = 0, tr_corr = 0, jscale = 0, fd_trace = 0, fd_err = 0;
  int fd_points = 0, in_ramp = 0;
  for (int s = 0; s < 10000; ++s) {
    // Half the points in the ramp zone (within d0 of a wall), half anywhere.
    Vec<D> x = random_point<D>(rng);
    if (s % 2) {
      std::uniform_int_distribution<int> W(0, 2 * D - 1);
      const int w = W(rng);
      x[w / 2] = (w % 2) ? 1.0 - d0 * x[w / 2] : d0 * x[w / 2];
    }
    const auto Jm = mult.jacobian(x), Jc = corr.jacobian(x);
    jscale = std::max({jscale, Jm.cwiseAbs().maxCoeff(), Jc.cwiseAbs().maxCoeff()});
    tr_mult = std::max(tr_mult, std::abs(Jm.trace()));
    tr_corr = std::max(tr_corr, std::abs(Jc.trace()));
    if (regime<D>(x, d0) < 100) ++in_ramp;
    if (s % 10) continue;
    // Finite differences of the *velocity* (not the Jacobian formula): delta = 1e-5, central error
    // delta^2/6 |u'''| with |u'''| <= ~|psi| (w^4 + 1/d0^4) ~ 1e4..1e5 -> <= 2e-6; round-off
    // |u| 1e-16 / delta ~ 1e-10. Points whose stencil crosses the box's medial axis or r = 1 are skipped.
    const double dl = 1e-5;
    bool smooth = true;
    for (int b = 0; b < D; ++b)
      for (const double sg : {-1.0, 1.0}) {
        Vec<D> y = x;
        y[b] += sg * dl;
        smooth = smooth && regime<D>(y, d0) == regime<D>(x, d0);
      }
    if (!smooth) continue;
    ++fd_points;
    for (const auto* F : {&mult}) {
      double tr = 0;
      for (int b = 0; b < D; ++b) {
        Vec<D> xp = x, xm = x;
        xp[b] += dl;
        xm[b] -= dl;
        const Vec<D> col = (F->velocity(xp) - F->velocity(xm)) / (2 * dl);
        tr += col[b];
        fd_err = std::max(fd_err, (col - Jm.col(b)).cwiseAbs().maxCoeff());
      }
      fd_trace = std::max(fd_trace, std::abs(tr));
    }
  }
  CHECK(in_ramp > 4000);
  CHECK(fd_points > 900);
  CHECK(jscale > 10.0); // the field is far from trivial
  // The Hessians are symmetric by construction, so the trace cancels pairwise (eps antisymmetric):
  // round-off only, a few ulps of the largest Jacobian entry.
  CHECK(tr_mult <= 1e-13 * jscale);
  CHECK(tr_corr <= 1e-13 * jscale);
  CHECK(fd_err <= 1e-5);   // the analytic Jacobian is the Jacobian of the velocity (estimate 2e-6, above)
  CHECK(fd_trace <= 1e-5); // vs O(jscale) = O(100) for a divergent field
}

TEST_CASE_TEMPLATE("multiplicative ramp: zero normal velocity on the walls, tangential flow kept", T,
                   Case<2, BridsonRamp>, Case<3, BridsonRamp>) {
  constexpr int D = T::value;
  const auto F = multiplicative_ramp(FourierPotential<D>(5), BoxDistance<D>{}, 0.1);
  std::mt19937 rng(2);
  double normal = 0, tangential = 0, umax = 0;
  for (int s = 0; s < 4000; ++s) {
    Vec<D> x = random_point<D>(rng);
    const int a = s % D;
    x[a] = (s / D) % 2 ? 1.0 : 0.0;
    const Vec<D> u = F.velocity(x);
    normal = std::max(normal, std::abs(u[a]));
    tangential = std::max(tangential, u.norm());
    umax = std::max(umax, F.velocity(random_point<D>(rng)).norm());
  }
  // alpha = 0 and grad alpha = alpha'(0)/d0 n exactly on a wall: u.n = psi (n x n) terms = 0 exactly.
  CHECK(normal <= 1e-14 * umax);
  // Bridson's ramp has alpha'(0) = 15/8: psi grad(alpha) x ... keeps a free-slip tangential velocity.
  CHECK(tangential > 0.1 * umax);
}

TEST_CASE_TEMPLATE("target-corrected ramp (eq. 9.18) keeps the target's boundary flow; eq. 9.17 distorts it",
                   T, Case<2, BridsonRamp>, Case<3, BridsonRamp>) {
  constexpr int D = T::value;
  const double U = 0.5, d0 = 0.1;
  const auto target = uniform_flow<D>(U); // Fig. 9.5: psi from 0 to U along y, a rightward flow
  BoxDistance<D> box;
  SumPotential<D> noisy{FourierPotential<D>(6), target};
  const auto corr = target_corrected_ramp(noisy, box, target, d0);
  std::mt19937 rng(3);
  double psi_err = 0, normal_err = 0, far_err = 0;
  for (int s = 0; s < 4000; ++s) {
    Vec<D> x = random_point<D>(rng);
    const int a = s % D;
    x[a] = (s / D) % 2 ? 1.0 : 0.0;
    // On the boundary psi' = psi_t (alpha = 0) ...
    psi_err =
        std::max(psi_err, (corr.ramped_potential(x).value - target.potential(x).value).cwiseAbs().maxCoeff());
    // ... so the normal velocity is the target's: U through the x-walls (inflow / outflow), 0 elsewhere.
    normal_err = std::max(normal_err, std::abs(corr.velocity(x)[a] - (a == 0 ? U : 0.0)));
    // Beyond the influence radius the field is the unramped curl of psi.
    const Vec<D> y = random_point<D>(rng, d0, 1.0 - d0);
    far_err = std::max(far_err, (corr.velocity(y) - curl_of<D>(noisy.potential(y))).cwiseAbs().maxCoeff());
  }
  CHECK(psi_err <= 1e-15);
  CHECK(normal_err <= 1e-14);
  CHECK(far_err == 0.0); // alpha = 1, grad alpha = 0 exactly for r >= 1

  // The uniform flow itself: eq. 9.18 with the correct target reproduces it exactly; eq. 9.17 (target 0)
  // reverses it at the top wall: u_x(x, y = 1) = U + U y d(alpha)/dy = -U * 15/8 / d0 (Fig. 9.5(b)).
  const auto exact = target_corrected_ramp(target, box, target, d0);
  const auto naive = multiplicative_ramp(target, box, d0);
  double exact_err = 0;
  for (int s = 0; s < 1000; ++s) {
    const Vec<D> x = random_point<D>(rng);
    Vec<D> expect = Vec<D>::Zero();
    expect[0] = U;
    exact_err = std::max(exact_err, (exact.velocity(x) - expect).cwiseAbs().maxCoeff());
  }
  CHECK(exact_err <= 1e-15);
  Vec<D> top = Vec<D>::Constant(0.5);
  top[1] = 1.0;
  CHECK(naive.velocity(top)[0] == doctest::Approx(-U * 15.0 / 8.0 / d0).epsilon(1e-14));
}

TEST_CASE_TEMPLATE("curl_of matches discrete_curl for a piecewise-linear sampled potential", T,
                   Case<2, BridsonRamp>, Case<3, BridsonRamp>) {
  // With N = 1 the face-normal derivative of the multilinear potential at a face centre is the
  // difference quotient of its two samples: the same signs and scales as the discrete curl (eq. 11.3,
  // 12.3). This pins the Levi-Civita convention to the grid's.
  constexpr int D = T::value;
  IVec<D> n{};
  n.fill(5);
  Lattice<D> lat(n, 0.2);
  PotentialField<D> psi(lat);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> Ud(-1, 1);
  for (int p = 0; p < PotentialField<D>::components; ++p)
    psi[p].for_each([&](const IVec<D>& i) { psi[p](i) = Ud(rng); });
  const auto u = discrete_curl(psi);
  SampledPotential<D, 1> sp(psi);
  double err = 0;
  for (int a = 0; a < D; ++a) {
    const auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) {
      err = std::max(err, std::abs(curl_of<D>(sp.potential(f.center(i)))[a] - f(i)));
    });
  }
  CHECK(err <= 1e-13); // |u| <= 2 / h = 10: a few ulps
  CHECK(u.max_abs() > 1.0);
}

TEST_CASE("CurlNoiseRamp rejects a non-positive influence radius") {
  CHECK_THROWS_AS(multiplicative_ramp(AffinePotential<2>{}, BoxDistance<2>{}, 0.0), input_error);
  CHECK_THROWS_AS(multiplicative_ramp(AffinePotential<3>{}, BoxDistance<3>{}, std::nan("")), input_error);
}
