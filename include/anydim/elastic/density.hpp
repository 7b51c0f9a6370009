#pragma once
// Energy densities Psi(F) of the simplex element over K (thesis §4.1-4.2, docs/design.md §1.6):
//   RodStretch        K = 1: 1/2 k_s eps^2 with eps = |F| - 1 (eq. 4.3, per unit rest length)
//   StVK<K>           K = 2, 3: mu |G|^2 + lambda/2 tr^2 G (eq. 4.10); with plane-stress constants
//                     times the thickness it is Gingold's membrane (eq. 4.11), optionally relaxed
//                     (tension field: no compressive stress, detail::RelaxedMembrane)
//   StableNeoHookean<K> K = 2, 3: mu/2 (I_C - K) + lambda'/2 (J - alpha)^2, alpha = 1 + mu/lambda'
//                     (Smith et al. 2018 without the log barrier; defined for inverted elements)
//   NeoHookean<K>     K = 2, 3: mu/2 (I_C - K) - mu log J + lambda/2 log^2 J (needs J > 0: the
//                     density that cannot handle inversion)
// RodStretch and StVK have closed-form derivatives (the hot single-type elements); the Neo-Hookean
// densities are written once over the scalar type and differentiated by Dual<3K>.
#include <anydim/core/dimension.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/elastic/density_concepts.hpp>
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/material.hpp>

#include <cmath>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace anydim {

template <int K>
using DeformationGradient = Eigen::Matrix<double, 3, K>;

/// The K-volume ratio J of a 3 x K deformation gradient: |F| (K = 1), |f1 x f2| (K = 2), det F
/// (K = 3, signed: negative for an inverted tetrahedron). The only place where K changes a formula.
template <class T, int K>
T volume_ratio(const Eigen::Matrix<T, 3, K>& F) {
  using std::sqrt;
  if constexpr (K == 1)
    return sqrt(F.col(0).squaredNorm());
  else if constexpr (K == 2)
    return sqrt(F.col(0).cross(F.col(1)).squaredNorm());
  else
    return F.determinant();
}

/// Fills DensityDerivatives from a density written generically over the scalar type
/// (`d.template psi<T>(F)`), differentiated with Dual<3K>.
template <int K, class D>
void dual_density_derivatives(const D& d, const DeformationGradient<K>& F, DensityDerivatives<K>& out) {
  using Dn = Dual<3 * K>;
  Eigen::Matrix<Dn, 3, K> Fd;
  for (int j = 0; j < K; ++j)
    for (int i = 0; i < 3; ++i)
      Fd(i, j) = Dn::variable(F(i, j), i + 3 * j);
  const Dn psi = d.template psi<Dn>(Fd);
  out.psi = psi.value();
  for (int j = 0; j < K; ++j)
    for (int i = 0; i < 3; ++i)
      out.P(i, j) = psi.d(i + 3 * j);
  out.dP = psi.hessian();
}

/// Rod stretching (eq. 4.3): Psi = 1/2 k_s (|F| - 1)^2 per unit rest length, so that the element
/// energy |e_bar| Psi equals 1/2 k_s eps^2 |e_bar| with eps = |e| / |e_bar| - 1.
struct RodStretch {
  double ks = 0.0; // stretching stiffness Y A

  [[nodiscard]] double energy(const DeformationGradient<1>& F) const {
    const double eps = F.norm() - 1.0;
    return 0.5 * ks * eps * eps;
  }
  void derivatives(const DeformationGradient<1>& F, bool hessian, DensityDerivatives<1>& out) const {
    const double l = F.norm(), eps = l - 1.0;
    const Vec3 f = F.col(0) / l;
    out.psi = 0.5 * ks * eps * eps;
    out.P = ks * eps * f;
    if (hessian) {
      const Mat3 ff = f * f.transpose();
      out.dP = ks * (ff + (eps / l) * (Mat3::Identity() - ff));
    }
  }
  /// PSD projection in closed form: the eigenvalues of dP are k_s (along F) and k_s eps/|F|
  /// (twice, across), so only the transverse part can be negative (a compressed edge).
  void project(const DeformationGradient<1>& F, HessianProjection p, DensityDerivatives<1>& out) const {
    const double l = F.norm(), eps = l - 1.0;
    if (p == HessianProjection::none || eps >= 0.0) return;
    const Vec3 f = F.col(0) / l;
    const Mat3 ff = f * f.transpose();
    out.dP = ks * (ff + (p == HessianProjection::clamp ? 0.0 : -eps / l) * (Mat3::Identity() - ff));
  }
  [[nodiscard]] bool admissible(const DeformationGradient<1>& F) const { return F.norm() > 0.0; }
};

namespace detail {
/// Pipkin's relaxed energy of a StVK membrane (tension field theory: Pipkin 1986, "The relaxed
/// energy density for isotropic elastic membranes"; docs/design.md "Tension-field membranes"). With
/// principal Green strains g1 >= g2 (directions v1, v2) and principal stresses
/// s_i = 2 mu g_i + lambda (g1 + g2) the membrane is
///   taut      s2 >= 0, g1 > 0:  Psi = mu (g1^2 + g2^2) + lambda/2 (g1 + g2)^2   (plain StVK)
///   wrinkled  s2 < 0,  g1 > 0:  Psi = kappa g1^2, kappa = 2 mu (mu + lambda) / (2 mu + lambda)
///   slack     g1 <= 0:          Psi = 0
/// The wrinkled value is min over g2' >= g2 of StVK (the wrinkles take up the excess length at
/// s2 = 0), so Psi is C^1, convex in G, and its stress S is positive semidefinite everywhere: with
/// dP = J^T (dS/dG) J + I_3 (x) S every element Hessian is PSD and needs no projection. A thin
/// cloth in compression buckles at a load ~ its bending stiffness, orders below the membrane's;
/// the plain density stores that compression as energy and makes each Newton system indefinite.
struct RelaxedMembrane {
  enum class Region { taut, wrinkled, slack } region = Region::taut;
  double g1 = 0.0, g2 = 0.0;
  Eigen::Vector2d v1 = Eigen::Vector2d::UnitX(), v2 = Eigen::Vector2d::UnitY();

  RelaxedMembrane(double mu, double lambda, const DeformationGradient<2>& F) {
    const double p = 0.5 * (F.col(0).squaredNorm() - 1.0), r = 0.5 * (F.col(1).squaredNorm() - 1.0);
    const double q = 0.5 * F.col(0).dot(F.col(1));
    const double mean = 0.5 * (p + r), half = 0.5 * (p - r), d = std::hypot(half, q);
    g1 = mean + d;
    g2 = mean - d;
    if (d > 0.0) { // tan 2 theta = 2 q / (p - r); equal strains leave any basis (then not wrinkled)
      const double theta = 0.5 * std::atan2(q, half);
      v1 = {std::cos(theta), std::sin(theta)};
      v2 = {-v1.y(), v1.x()};
    }
    if (!(g1 > 0.0))
      region = Region::slack;
    else if (2.0 * mu * g2 + lambda * (g1 + g2) < 0.0)
      region = Region::wrinkled;
  }
  [[nodiscard]] static double kappa(double mu, double lambda) {
    return 2.0 * mu * (mu + lambda) / (2.0 * mu + lambda);
  }
  /// Psi, P and (optionally) dP of the wrinkled or slack region (the taut one is plain StVK):
  ///   S = 2 kappa g1 v1 v1^T, P = F S,
  ///   dP = I_3 (x) S + 2 kappa a1 a1^T + beta/2 a12 a12^T with u_i = F v_i, a1 = vec(u1 v1^T),
  ///   a12 = vec(u1 v2^T + u2 v1^T), beta = 2 kappa g1 / (g1 - g2) (the eigenprojector's derivative;
  ///   g1 - g2 > g1 > 0 when wrinkled).
  void derivatives(double mu, double lambda, const DeformationGradient<2>& F, bool hessian,
                   DensityDerivatives<2>& out) const {
    out.P.setZero();
    out.psi = 0.0;
    if (hessian) out.dP.setZero();
    if (region == Region::slack) return;
    const double k = kappa(mu, lambda), s1 = 2.0 * k * g1;
    const Vec3 u1 = F * v1, u2 = F * v2;
    out.psi = k * g1 * g1;
    out.P = s1 * u1 * v1.transpose();
    if (!hessian) return;
    Eigen::Matrix<double, 6, 1> a1, a12;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        a1[i + 3 * j] = u1[i] * v1[j];
        a12[i + 3 * j] = u1[i] * v2[j] + u2[i] * v1[j];
      }
    const double beta = s1 / (g1 - g2);
    out.dP = 2.0 * k * a1 * a1.transpose() + 0.5 * beta * a12 * a12.transpose();
    const Eigen::Matrix2d S = s1 * v1 * v1.transpose();
    for (int l = 0; l < 2; ++l)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i)
          out.dP(i + 3 * j, i + 3 * l) += S(j, l);
  }
};
} // namespace detail

/// St. Venant-Kirchhoff (eq. 4.10): Psi = mu |G|^2 + lambda/2 tr^2 G, G = 1/2 (F^T F - I).
/// Closed form: P = F S with S = 2 mu G + lambda tr(G) I and
///   dP_ij/dF_kl = delta_ik S_jl + mu (F_il F_kj + (F F^T)_ik delta_jl) + lambda F_ij F_kl.
template <int K>
requires SimplexDimension<K>
struct StVK {
  double mu = 0.0;
  double lambda = 0.0;
  bool tension_field = false; // membranes (K = 2): Pipkin's relaxed energy, detail::RelaxedMembrane

  /// A solid from Young's modulus and Poisson's ratio (3D Lame constants).
  static StVK solid(double young, double poisson) requires(K == 3) {
    const Lame l = lame_from_young(young, poisson);
    return {l.mu, l.lambda};
  }
  /// Gingold's membrane (eq. 4.11): plane-stress constants times the thickness h, so that
  /// Psi = 1/2 Y h / (1 - nu^2) ((1 - nu) tr(G^2) + nu tr^2 G).
  /// `tension_field`: the relaxed energy (no compressive stress: a thin cloth that wrinkles).
  static StVK membrane(double young, double poisson, double thickness,
                       bool tension_field = false) requires(K == 2) {
    if (!(thickness > 0.0)) raise<input_error>("StVK::membrane: thickness must be > 0 (got ", thickness, ")");
    const Lame l = plane_stress_lame(young, poisson);
    return {l.mu * thickness, l.lambda * thickness, tension_field};
  }

  [[nodiscard]] double energy(const DeformationGradient<K>& F) const {
    if constexpr (K == 2)
      if (tension_field) {
        const detail::RelaxedMembrane m(mu, lambda, F);
        if (m.region == detail::RelaxedMembrane::Region::slack) return 0.0;
        if (m.region == detail::RelaxedMembrane::Region::wrinkled)
          return detail::RelaxedMembrane::kappa(mu, lambda) * m.g1 * m.g1;
      }
    const Eigen::Matrix<double, K, K> G = 0.5 * (F.transpose() * F - Eigen::Matrix<double, K, K>::Identity());
    const double tr = G.trace();
    return mu * G.squaredNorm() + 0.5 * lambda * tr * tr;
  }
  void derivatives(const DeformationGradient<K>& F, bool hessian, DensityDerivatives<K>& out) const {
    if constexpr (K == 2)
      if (tension_field) {
        const detail::RelaxedMembrane m(mu, lambda, F);
        if (m.region != detail::RelaxedMembrane::Region::taut)
          return m.derivatives(mu, lambda, F, hessian, out);
      }
    using MatK = Eigen::Matrix<double, K, K>;
    const MatK G = 0.5 * (F.transpose() * F - MatK::Identity());
    const double tr = G.trace();
    out.psi = mu * G.squaredNorm() + 0.5 * lambda * tr * tr;
    const MatK S = 2.0 * mu * G + lambda * tr * MatK::Identity();
    out.P = F * S;
    if (!hessian) return;
    const Mat3 FFt = F * F.transpose();
    for (int l = 0; l < K; ++l)
      for (int k = 0; k < 3; ++k) {
        const int c = k + 3 * l;
        for (int j = 0; j < K; ++j)
          for (int i = 0; i < 3; ++i) {
            const int r = i + 3 * j;
            double v = mu * F(i, l) * F(k, j) + lambda * F(i, j) * F(k, l);
            if (i == k) v += S(j, l);
            if (j == l) v += mu * FFt(i, k);
            out.dP(r, c) = v;
          }
      }
  }
  /// PSD projection by the structure of dP = J^T C J + I_3 (x) S (Psi is quadratic in G with a
  /// PSD elasticity tensor C for nu > -1, so J^T C J >= 0): the stress term's eigenvalues are those
  /// of S, and only it is projected (S -> S+ for clamp, |S| for absolute). Exact whenever the
  /// element is not in compression (S >= 0); a K x K eigenproblem instead of a 3K x 3K one. A
  /// tension-field membrane's S is PSD in every region: nothing to project.
  void project(const DeformationGradient<K>& F, HessianProjection p, DensityDerivatives<K>& out) const {
    if (p == HessianProjection::none || tension_field) return;
    using MatK = Eigen::Matrix<double, K, K>;
    const MatK G = 0.5 * (F.transpose() * F - MatK::Identity());
    const MatK S = 2.0 * mu * G + lambda * G.trace() * MatK::Identity();
    Eigen::SelfAdjointEigenSolver<MatK> es;
    es.computeDirect(S);
    if (es.eigenvalues().minCoeff() >= 0.0) return;
    Eigen::Matrix<double, K, 1> lam = es.eigenvalues();
    for (int k = 0; k < K; ++k)
      lam[k] = lam[k] >= 0.0 ? lam[k] : (p == HessianProjection::clamp ? 0.0 : -lam[k]);
    const MatK dS = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose() - S;
    for (int l = 0; l < K; ++l)
      for (int j = 0; j < K; ++j)
        for (int i = 0; i < 3; ++i)
          out.dP(i + 3 * j, i + 3 * l) += dS(j, l);
  }
  [[nodiscard]] bool admissible(const DeformationGradient<K>&) const { return true; }
};

/// Stable Neo-Hookean (Smith, de Goes, Kim 2018, the form without the log term):
/// Psi = mu/2 (I_C - K) + lambda'/2 (J - alpha)^2 with lambda' = lambda + mu and alpha = 1 + mu/lambda'
/// (rest stable, consistent with linear elasticity of Lame constants mu, lambda). Finite for every F,
/// so inverted tetrahedra are pushed back out.
template <int K>
requires(K == 2 || K == 3) struct StableNeoHookean {
  double mu = 0.0;
  double lambda = 0.0; // Lame's first parameter (plane-stress and times h for a membrane)

  static StableNeoHookean solid(double young, double poisson) requires(K == 3) {
    const Lame l = lame_from_young(young, poisson);
    return {l.mu, l.lambda};
  }
  static StableNeoHookean membrane(double young, double poisson, double thickness) requires(K == 2) {
    if (!(thickness > 0.0)) raise<input_error>("StableNeoHookean::membrane: thickness must be > 0");
    const Lame l = plane_stress_lame(young, poisson);
    return {l.mu * thickness, l.lambda * thickness};
  }

  template <class T>
  [[nodiscard]] T psi(const Eigen::Matrix<T, 3, K>& F) const {
    const double lp = lambda + mu, alpha = 1.0 + mu / lp;
    const T J = volume_ratio<T, K>(F);
    const T Jm = J - T(alpha);
    return T(0.5 * mu) * (F.squaredNorm() - T(double(K))) + T(0.5 * lp) * Jm * Jm;
  }
  [[nodiscard]] double energy(const DeformationGradient<K>& F) const { return psi<double>(F); }
  void derivatives(const DeformationGradient<K>& F, bool, DensityDerivatives<K>& out) const {
    dual_density_derivatives<K>(*this, F, out);
  }
  [[nodiscard]] bool admissible(const DeformationGradient<K>&) const { return true; }
};

/// Classic compressible Neo-Hookean: Psi = mu/2 (I_C - K) - mu log J + lambda/2 log^2 J.
/// Undefined for J <= 0: the density that cannot handle inversion (admissible() is false there).
template <int K>
requires(K == 2 || K == 3) struct NeoHookean {
  double mu = 0.0;
  double lambda = 0.0;

  static NeoHookean solid(double young, double poisson) requires(K == 3) {
    const Lame l = lame_from_young(young, poisson);
    return {l.mu, l.lambda};
  }

  template <class T>
  [[nodiscard]] T psi(const Eigen::Matrix<T, 3, K>& F) const {
    using std::log;
    const T lj = log(volume_ratio<T, K>(F));
    return T(0.5 * mu) * (F.squaredNorm() - T(double(K))) - T(mu) * lj + T(0.5 * lambda) * lj * lj;
  }
  [[nodiscard]] double energy(const DeformationGradient<K>& F) const { return psi<double>(F); }
  void derivatives(const DeformationGradient<K>& F, bool, DensityDerivatives<K>& out) const {
    dual_density_derivatives<K>(*this, F, out);
  }
  [[nodiscard]] bool admissible(const DeformationGradient<K>& F) const {
    return volume_ratio<double, K>(F) > 1e-12;
  }
};

static_assert(HyperelasticDensity<RodStretch, 1>);
static_assert(HyperelasticDensity<StVK<2>, 2> && HyperelasticDensity<StVK<3>, 3>);
static_assert(HyperelasticDensity<StableNeoHookean<3>, 3> && HyperelasticDensity<NeoHookean<3>, 3>);

} // namespace anydim
