#pragma once
// Exact solid boundaries by additive ramping (thesis eq. 11.8, 12.12-12.13, §11.2.3, §12.3.2;
// docs/design.md §1.5), one code path over D, for ANY ambient potential: Curl-Flow's interpolated potential
// (SolidCurlFlow<D, N>, which keeps Curl-Flow's own exact exterior walls) or a procedural Curl-Noise
// potential (baseline/curl_noise.hpp).
//
//   psi''(x) = psi(x) - beta(x) g(cp(x)),   g = psi - psi_t,   beta = 1 - alpha,  alpha = Ramp(d(x) / d0)
//
// with cp the closest point on the SolidBoundary (curlflow/solid_boundary.hpp), d = |x - cp(x)| and
// psi_t the barycentric interpolant of the solid-vertex potentials y of eq. 12.11
// (curlflow/solid_potential.hpp: constant per polygon in 2D, zero normal curl per triangle in 3D),
// computed once from the ambient potential at the vertices. On the surface beta = 1 and psi'' = psi_t,
// so the normal velocity there is the normal curl of psi_t: exactly zero.
//
// Analytic derivatives (eq. 12.13 generalized to the Jacobian). Within one closest-feature region
// cp is affine with symmetric Jacobian P (solid_boundary.hpp), so with G the ambient jet at cp
//   grad (g o cp) = P^T grad psi(cp) - grad (psi_t o cp),  Hess (g o cp) = P Hess psi(cp) P
// (psi_t o cp is affine), grad d = n = (x - cp) / d,  Hess d = (I - P - n n^T) / d,
//   grad beta = -Ramp'(r) n / d0,  Hess beta = -Ramp''(r) n n^T / d0^2 - Ramp'(r) Hess d / d0,
// and the product rule gives the Hessian of psi'' -- symmetric by construction (and symmetrized), so
// the analytic divergence trace(J) of u = curl psi'' vanishes to round-off everywhere, ramp zones and
// sharp corners included. Across region switches (the medial planes of edges and corners, and where
// the closest simplex changes) the velocity may jump, as the thesis notes; it stays divergence free
// on either side. For d below 1e-14 d0 (a query ON the surface) n is the simplex normal and Hess d = 0.
//
// Cost: a query whose bucket lists no simplex, or whose closest point is farther than d0, costs one
// ambient evaluation (docs/design.md §1.9); a query in the ramp zone costs two ambient evaluations (x, cp)
// and the closest-point search. Queries are clamped to the domain box (as CurlFlow does).
//
// Near a box wall that a solid touches, the wall and the solid ramps overlap. The plain correction
// beta (g o cp) would make the wall leak inside the solid's ramp zone by its tangential derivative
// (measured before the fix: 2.5% of max|u| for a cut-cell flow past a disk centred on a wall, 17-21%
// for a random ambient potential that ignores the solid). So within d0 of a wall that the ambient
// potential ramps exactly (P::ramped_wall: CurlFlowPotential forwards CurlFlow::ramped) the weight
// beta becomes beta m, m = a / (a + b - a b) with a the wall ramp product (0 on the wall) and
// b = 1 - beta (0 on the solid): m = 0 on the wall (psi'' = psi there: the wall is exact), m = 1 on
// the solid surface (psi'' = psi_t there: the solid is exact), m = 1 wherever no such wall is within
// d0 (eq. 12.12 unchanged). Both conditions then hold to round-off (tests/curlflow/test_solid_wall:
// wall leak 0 at 1e4 wall points, from 0.6 % (2D cut-cell flow) and 11-32 % (random ambient) with the
// plain ramp). The price: grad m grows like 1 / dist near the contact line (a = b = 0), so the
// velocity there grows like |g| / dist, g the mismatch of the two targets at the contact. For a
// projected flow past the solid g is small there (2D cut-cell ball on the wall: max|u| unchanged,
// 1.321 with and without the blend); for a random ambient potential that ignores the solid, max|u|
// rose from 42 to 101 (2D) and from 47 to 1198 (3D) within 0.006 d0 of the wall.
// SolidRampOptions::exact_walls = false restores the plain correction.
//
// Smoothness: the ramp composes the ambient gradient at cp along every axis (the P grad psi(cp) term
// of eq. 12.13). CurlFlow<3, N>'s psi_a is degree N - 1 along its own axis a, so for N = 2 the
// derivative d psi_a / dx_a is piecewise constant with jumps on the planes x_a = (i + 1/2) h (the
// edge-centre samples), and the ramped 3D velocity jumps by beta P_ba [d psi_a / dx_a] where cp
// crosses such a plane inside the ramp zone. This is inherent to eq. 12.13 with the N = 2 kernel, not
// a defect of the evaluation: the plain curl never uses d psi_a / dx_a, the correction must (P mixes
// axes on a tilted face). Measured (16^3 grid, smooth analytic potential, 5120-triangle sphere of
// radius 0.2, d0 = h, 881 crossings of the closest point through those planes inside triangle
// regions): max jump 2.9 % of max|u| (1.8 % of h max|J|) at 16 cells per wavelength, 15 % (6.6 %)
// at 5.3 cells per wavelength; no jump on the other knot planes, and none at all for N = 3 (below
// 1e-8 max|u| across 2e-9, i.e. continuous). 2D potentials are degree N on both axes: no such
// jumps. Divergence free on either side.
// Marker for the docs/design.md §1.9 compile check (tests/compile/test_curlflow_concepts.cpp).
#define ANYDIM_CURLFLOW_SOLID_RAMP_INCLUDED 1
#include <anydim/baseline/curl_noise_concepts.hpp>
#include <anydim/baseline/curl_noise_ramp.hpp>
#include <anydim/baseline/ramp.hpp>
#include <anydim/core/velocity_field.hpp>
#include <anydim/curlflow/interpolant.hpp>
#include <anydim/curlflow/solid_boundary.hpp>
#include <anydim/curlflow/solid_potential.hpp>

#include <memory>
#include <utility>

namespace anydim {

/// Curl-Flow's continuous (wall-ramped) potential as a PotentialFunction.
template <int D, int N, RampFunction Ramp = DefaultRamp<D>>
struct CurlFlowPotential {
  static constexpr int dimension = D;
  CurlFlow<D, N, Ramp> flow;
  [[nodiscard]] PotentialJet<D> potential(const Vec<D>& x) const { return flow.potential_jet(x); }
  /// Optional fast paths AdditiveSolidRamp::velocity uses: no Hessian, and the plain curl.
  [[nodiscard]] PotentialJet<D> potential_gradient(const Vec<D>& x) const {
    return flow.potential_gradient(x);
  }
  [[nodiscard]] Vec<D> velocity(const Vec<D>& x) const { return flow.velocity(x); }
  /// The walls CurlFlow ramps exactly (the solid ramp keeps them exact, see AdditiveSolidRamp).
  [[nodiscard]] bool ramped_wall(int axis, int side) const { return flow.ramped(axis, side); }
};

/// What a static solid's ramps share across time steps: the surface, its closest-point structure
/// and the factorization of eq. 12.11 (AdditiveSolidRamp::geometry()).
template <int D>
struct SolidRampGeometry {
  std::shared_ptr<const SolidBoundary<D>> boundary;
  std::shared_ptr<const SolidProximity<D>> proximity;
  std::shared_ptr<const SolidPotentialSolver<D>> kkt;
};

struct SolidRampOptions {
  double influence_radius = 0.0; ///< d0; 0 means one cell width of the domain lattice (the thesis's h)
  SolidPotentialOptions kkt{};
  ProximityOptions proximity{}; ///< closest-point structure (sub-buckets, backend)
  /// Keep the walls the ambient potential ramps exactly exact inside the solid's ramp zone (the wall
  /// blend of the file comment); false: the plain eq. 12.12 correction everywhere.
  bool exact_walls = true;
};

/// u = curl psi'' of an ambient potential P with exact solid boundaries (see the file comment).
/// Models VelocityFieldWithJacobian and PotentialFunction.
template <PotentialFunction P, RampFunction Ramp = DefaultRamp<P::dimension>>
class AdditiveSolidRamp {
public:
  static constexpr int dimension = P::dimension;
  static constexpr int D = dimension;
  static constexpr int C = potential_components<D>;
  using Jacobian = Eigen::Matrix<double, D, D>;
  using ramp_type = Ramp;
  struct Sample {
    Vec<D> velocity;
    Jacobian jacobian;
  };

  /// Solves eq. 12.11 for the vertex potentials from the ambient potential. domain: the box queries
  /// are clamped to and the lattice of the closest-point buckets. Throws input_error for a
  /// non-positive d0 or non-finite ambient values at the vertices.
  AdditiveSolidRamp(P ambient, SolidBoundary<D> solids, const Lattice<D>& domain,
                    SolidRampOptions options = {})
      : amb_(std::move(ambient)), solids_(std::make_shared<const SolidBoundary<D>>(std::move(solids))),
        lat_(domain), opt_(options) {
    d0_ = opt_.influence_radius > 0.0 ? opt_.influence_radius : lat_.h();
    if (!(d0_ > 0.0) || !std::isfinite(d0_))
      raise<input_error>("AdditiveSolidRamp: influence radius ", d0_, " must be positive and finite");
    prox_ = std::make_shared<const SolidProximity<D>>(solids_, lat_, d0_, opt_.proximity);
    kkt_ = std::make_shared<const SolidPotentialSolver<D>>(*solids_, opt_.kkt);
    solve_vertex_potentials();
  }

  /// Around a new ambient potential with the geometry of an earlier ramp (the next time step of a
  /// static solid): the closest-point structure and the factorization of eq. 12.11 are shared, only
  /// the vertex potentials are solved anew. Throws input_error for an incomplete geometry, a
  /// proximity radius below d0 or non-finite ambient values.
  AdditiveSolidRamp(P ambient, SolidRampGeometry<D> g, const Lattice<D>& domain,
                    SolidRampOptions options = {})
      : amb_(std::move(ambient)), solids_(std::move(g.boundary)), lat_(domain), opt_(options),
        prox_(std::move(g.proximity)), kkt_(std::move(g.kkt)) {
    d0_ = opt_.influence_radius > 0.0 ? opt_.influence_radius : lat_.h();
    if (!(d0_ > 0.0) || !std::isfinite(d0_))
      raise<input_error>("AdditiveSolidRamp: influence radius ", d0_, " must be positive and finite");
    if (!solids_ || !prox_ || !kkt_) raise<input_error>("AdditiveSolidRamp: incomplete SolidRampGeometry");
    if (&prox_->boundary() != solids_.get() || prox_->radius() < d0_)
      raise<input_error>("AdditiveSolidRamp: the geometry's proximity (radius ", prox_->radius(),
                         ") does not serve this boundary with d0 = ", d0_);
    solve_vertex_potentials();
  }

  /// The shared parts (see the constructor above).
  [[nodiscard]] SolidRampGeometry<D> geometry() const { return {solids_, prox_, kkt_}; }

  /// The ramped potential psi'' and its derivatives.
  [[nodiscard]] PotentialJet<D> potential(const Vec<D>& x0) const {
    const Vec<D> x = clamp(x0);
    PotentialJet<D> a = amb_.potential(x);
    if (!prox_->near(x)) return a;
    const ClosestPoint<D> cp = prox_->closest(x);
    if (!cp.found() || !(cp.distance < d0_)) return a;
    correct<true>(x, cp, a);
    return a;
  }
  /// The velocity alone (what particle tracing asks for): no Hessians anywhere -- the ambient
  /// field's own velocity away from the solids, value + gradient jets at x and cp(x) in ramp zones.
  /// Equal to curl_of(potential(x)) to round-off.
  [[nodiscard]] Vec<D> velocity(const Vec<D>& x0) const {
    const Vec<D> x = clamp(x0);
    if (prox_->near(x)) {
      const ClosestPoint<D> cp = prox_->closest(x);
      if (cp.found() && cp.distance < d0_) {
        PotentialJet<D> a = first_order(x);
        correct<false>(x, cp, a);
        return curl_of<D>(a);
      }
    }
    if constexpr (requires { amb_.velocity(x); })
      return amb_.velocity(x);
    else
      return curl_of<D>(amb_.potential(x));
  }
  [[nodiscard]] Jacobian jacobian(const Vec<D>& x) const { return curl_jacobian_of<D>(potential(x)); }
  [[nodiscard]] Sample sample(const Vec<D>& x) const {
    const PotentialJet<D> j = potential(x);
    return Sample{curl_of<D>(j), curl_jacobian_of<D>(j)};
  }
  /// The unramped (ambient) field's velocity, for comparisons.
  [[nodiscard]] Vec<D> ambient_velocity(const Vec<D>& x) const {
    return curl_of<D>(amb_.potential(clamp(x)));
  }

  /// True when x is closer than d0 to a solid (the query pays for the correction).
  [[nodiscard]] bool in_ramp_zone(const Vec<D>& x0) const {
    const Vec<D> x = clamp(x0);
    if (!prox_->near(x)) return false;
    const ClosestPoint<D> cp = prox_->closest(x);
    return cp.found() && cp.distance < d0_;
  }
  /// psi_t at the closest point (for tests and plots).
  [[nodiscard]] Vec<C> target(const ClosestPoint<D>& cp) const {
    Vec<C> t = Vec<C>::Zero();
    const auto& S = solids_->simplex(static_cast<std::size_t>(cp.simplex));
    for (int k = 0; k < D; ++k)
      for (int c = 0; c < C; ++c)
        t[c] += cp.mu[static_cast<std::size_t>(k)] *
                y_[static_cast<Eigen::Index>(S[static_cast<std::size_t>(k)]) * C + c];
    return t;
  }

  [[nodiscard]] const P& ambient() const { return amb_; }
  [[nodiscard]] const SolidBoundary<D>& boundary() const { return *solids_; }
  [[nodiscard]] const SolidProximity<D>& proximity() const { return *prox_; }
  [[nodiscard]] const Eigen::VectorXd& vertex_potentials() const { return y_; }
  [[nodiscard]] const SolidPotentialReport& report() const { return report_; }
  [[nodiscard]] double influence_radius() const { return d0_; }
  [[nodiscard]] const Lattice<D>& domain() const { return lat_; }

private:
  /// y of eq. 12.11 from the ambient potential at the (clamped) vertices; the walls the ambient
  /// potential ramps exactly (P::ramped_wall, when it has one).
  void solve_vertex_potentials() {
    if constexpr (requires { amb_.ramped_wall(0, 0); })
      for (int a = 0; a < D && opt_.exact_walls; ++a)
        for (int side = 0; side < 2; ++side)
          walls_[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)] = amb_.ramped_wall(a, side);
    Eigen::VectorXd amb(static_cast<Eigen::Index>(solids_->vertex_count()) * C);
    for (std::size_t v = 0; v < solids_->vertex_count(); ++v) {
      const PotentialJet<D> j = amb_.potential(clamp(solids_->vertex(v)));
      for (int c = 0; c < C; ++c)
        amb[static_cast<Eigen::Index>(v) * C + c] = j.value[c];
    }
    y_ = kkt_->solve(amb, &report_);
  }

  [[nodiscard]] Vec<D> clamp(const Vec<D>& x) const {
    Vec<D> y = x;
    const Vec<D> lo = lat_.origin(), hi = lat_.upper();
    for (int a = 0; a < D; ++a)
      y[a] = std::clamp(x[a], lo[a], hi[a]);
    return y;
  }

  /// The ambient potential's value and gradient (the Hessian too when P has no cheaper path).
  [[nodiscard]] PotentialJet<D> first_order(const Vec<D>& x) const {
    if constexpr (requires { amb_.potential_gradient(x); })
      return amb_.potential_gradient(x);
    else
      return amb_.potential(x);
  }

  /// a <- the jet of psi'' = psi - beta (g o cp) from the ambient jet a at x (eq. 12.12 / 12.13);
  /// Hessian: also the second derivatives (for the velocity Jacobian), else value and gradient only.
  template <bool Hessian>
  void correct(const Vec<D>& x, const ClosestPoint<D>& cp, PotentialJet<D>& a) const {
    using Mat = Eigen::Matrix<double, D, D>;
    const Mat& Pm = cp.projector;
    const PotentialJet<D> G = Hessian ? amb_.potential(cp.point) : first_order(cp.point);
    // Target psi_t o cp: value and (constant) gradient within the region.
    const auto& S = solids_->simplex(static_cast<std::size_t>(cp.simplex));
    Vec<C> tv = Vec<C>::Zero();
    Eigen::Matrix<double, C, D> tg = Eigen::Matrix<double, C, D>::Zero();
    for (int k = 0; k < D; ++k) {
      const auto v = static_cast<Eigen::Index>(S[static_cast<std::size_t>(k)]);
      for (int c = 0; c < C; ++c) {
        const double yv = y_[v * C + c];
        tv[c] += cp.mu[static_cast<std::size_t>(k)] * yv;
        tg.row(c) += yv * cp.mu_gradient[static_cast<std::size_t>(k)].transpose();
      }
    }
    // Distance jet.
    const double d = cp.distance;
    Vec<D> n;
    Mat Hd = Mat::Zero();
    if (d > 1e-14 * d0_) {
      n = (x - cp.point) / d;
      Hd = (Mat::Identity() - Pm - n * n.transpose()) / d;
    } else {
      n = solids_->normal(static_cast<std::size_t>(cp.simplex));
    }
    const double r = d / d0_;
    double beta = 1.0 - Ramp::value(r);
    const double r1 = Ramp::derivative(r) / d0_, r2 = Ramp::second_derivative(r) / (d0_ * d0_);
    Vec<D> gb = -r1 * n;
    Mat Hb = -r2 * (n * n.transpose()) - r1 * Hd;
    blend_walls<Hessian>(x, beta, gb, Hb);
    for (int c = 0; c < C; ++c) {
      const double g = G.value[c] - tv[c];
      const Vec<D> gg = Pm * G.gradient.row(c).transpose() - tg.row(c).transpose();
      a.value[c] -= beta * g;
      a.gradient.row(c) -= (g * gb + beta * gg).transpose();
      if constexpr (Hessian) {
        const Mat Hg = Pm * G.hessian[static_cast<std::size_t>(c)] * Pm;
        Mat H = a.hessian[static_cast<std::size_t>(c)] -
                (g * Hb + gg * gb.transpose() + gb * gg.transpose() + beta * Hg);
        a.hessian[static_cast<std::size_t>(c)] = 0.5 * (H + H.transpose());
      }
    }
  }

  /// Near a wall the ambient field ramps exactly (walls_), the solid weight beta becomes beta m with
  /// m = a / (a + b - a b), a = prod_w Ramp(d_w / d0) over those walls (0 on them, 1 beyond d0) and
  /// b = 1 - beta (0 on the solid): m = 0 on a wall away from the solid (psi'' = the ambient
  /// potential there: the wall stays exact), m = 1 on the solid surface away from the wall and
  /// wherever no wall is within d0 (the plain ramp of eq. 12.12). Value, gradient and (Hessian) second
  /// derivatives of beta m by the chain and product rules; m := 1 at a contact point (a = b = 0).
  template <bool Hessian>
  void blend_walls(const Vec<D>& x, double& beta, Vec<D>& gb, Eigen::Matrix<double, D, D>& Hb) const {
    using Mat = Eigen::Matrix<double, D, D>;
    double A = 1.0;
    Vec<D> gA = Vec<D>::Zero();
    Mat HA = Mat::Zero();
    bool any = false;
    const Vec<D> lo = lat_.origin(), hi = lat_.upper();
    for (int a = 0; a < D; ++a)
      for (int side = 0; side < 2; ++side) {
        if (!walls_[static_cast<std::size_t>(a)][static_cast<std::size_t>(side)]) continue;
        const double dw = side == 0 ? x[a] - lo[a] : hi[a] - x[a];
        if (!(dw < d0_)) continue;
        any = true;
        const double t = std::max(dw, 0.0) / d0_, sg = side == 0 ? 1.0 : -1.0;
        const double v = Ramp::value(t), v1 = sg * Ramp::derivative(t) / d0_,
                     v2 = Ramp::second_derivative(t) / (d0_ * d0_);
        Vec<D> e = Vec<D>::Zero();
        e[a] = 1.0;
        if constexpr (Hessian)
          HA = v * HA + v1 * (gA * e.transpose() + e * gA.transpose()) + A * v2 * (e * e.transpose());
        gA = v * gA + A * v1 * e;
        A *= v;
      }
    if (!any) return;
    const double b = 1.0 - beta;
    const Vec<D> gB = -gb;
    const double den = A + b - A * b;
    if (!(den > 1e-300)) return; // a contact point of the solid and the wall: m = 1
    const double m = A / den, fa = b / (den * den), fb = -A * (1.0 - A) / (den * den);
    const Vec<D> gm = fa * gA + fb * gB;
    if constexpr (Hessian) {
      const double d3 = den * den * den;
      const double faa = -2.0 * b * (1.0 - b) / d3, fbb = 2.0 * A * (1.0 - A) * (1.0 - A) / d3,
                   fab = (A - b + A * b) / d3;
      const Mat HB = -Hb;
      const Mat Hm = fa * HA + fb * HB + faa * (gA * gA.transpose()) + fbb * (gB * gB.transpose()) +
                     fab * (gA * gB.transpose() + gB * gA.transpose());
      Hb = m * Hb + beta * Hm + gb * gm.transpose() + gm * gb.transpose();
    }
    gb = m * gb + beta * gm;
    beta *= m;
  }

  P amb_;
  std::array<std::array<bool, 2>, D> walls_{};
  std::shared_ptr<const SolidBoundary<D>> solids_;
  Lattice<D> lat_;
  SolidRampOptions opt_;
  double d0_ = 0.0;
  std::shared_ptr<const SolidProximity<D>> prox_;
  std::shared_ptr<const SolidPotentialSolver<D>> kkt_;
  Eigen::VectorXd y_;
  SolidPotentialReport report_{};
};

/// Curl-Flow with exact solid boundaries (thesis Alg. 2 line 4 and eq. 12.12): the Bridson ramp in 2D,
/// smoothstep in 3D, for both the exterior walls and the solids by default.
template <int D, int N, RampFunction WallRamp = DefaultRamp<D>, RampFunction SolidRamp = DefaultRamp<D>>
using SolidCurlFlow = AdditiveSolidRamp<CurlFlowPotential<D, N, WallRamp>, SolidRamp>;

/// SolidCurlFlow from a CurlFlow field and the solid surface; d0 defaults to the grid's h.
template <class SolidRamp = void, int D, int N, RampFunction WallRamp>
auto with_solids(CurlFlow<D, N, WallRamp> flow, SolidBoundary<D> solids, SolidRampOptions options = {}) {
  using R = std::conditional_t<std::is_void_v<SolidRamp>, DefaultRamp<D>, SolidRamp>;
  const Lattice<D> lat = flow.lattice();
  return AdditiveSolidRamp<CurlFlowPotential<D, N, WallRamp>, R>(
      CurlFlowPotential<D, N, WallRamp>{std::move(flow)}, std::move(solids), lat, options);
}

/// Unsigned distance to a SolidBoundary as a DistanceFunction (baseline/curl_noise_ramp.hpp), capped
/// at the proximity radius (ramps are 1 beyond d0 <= radius): for the multiplicative baselines around
/// the same solids. Refers to the proximity (keep it alive).
template <int D>
struct SolidDistance {
  static constexpr int dimension = D;
  const SolidProximity<D>* proximity = nullptr;
  [[nodiscard]] DistanceJet<D> distance(const Vec<D>& x) const {
    DistanceJet<D> j;
    const ClosestPoint<D> cp = proximity->closest(x);
    if (!cp.found() || !(cp.distance < proximity->radius())) {
      j.value[0] = proximity->radius();
      return j;
    }
    j.value[0] = cp.distance;
    // On the surface (d below 1e-14 of the radius) the direction (x - cp) / d is round-off noise:
    // use the simplex normal, as AdditiveSolidRamp does (the ramps only see n up to its sign here:
    // grad d enters u . n as the tangential derivative of d, which is 0 either way).
    if (cp.distance > 1e-14 * proximity->radius()) {
      const Vec<D> n = (x - cp.point) / cp.distance;
      j.gradient.row(0) = n.transpose();
      const Eigen::Matrix<double, D, D> H =
          (Eigen::Matrix<double, D, D>::Identity() - cp.projector - n * n.transpose()) / cp.distance;
      j.hessian[0] = 0.5 * (H + H.transpose());
    } else {
      j.gradient.row(0) = proximity->boundary().normal(static_cast<std::size_t>(cp.simplex)).transpose();
    }
    return j;
  }
};

} // namespace anydim
