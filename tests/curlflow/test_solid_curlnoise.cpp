// Curl-Noise (Bridson et al. 2007, thesis §9.3.1) around solids with the three ramps: Bridson's
// multiplicative one (eq. 9.17), the target-corrected one (eq. 9.18) and the additive one of
// Curl-Flow (eq. 11.8 / 12.12), 2D and 3D from one code path.
#include "test_solid_support.hpp"

#include <string>

#include <anydim/baseline/curl_noise.hpp>

using namespace anydim;
using namespace cftest;

TEST_CASE_TEMPLATE("curl noise: multiplicative, target-corrected and additive ramps all stop penetration", C,
                   Case<2>, Case<3>) {
  constexpr int D = C::D;
  IVec<D> cells{};
  cells.fill(16);
  const Lattice<D> lat(cells, 1.0 / 16.0, Vec<D>::Zero());
  CurlNoiseOptions no;
  no.wavelength = 0.4;
  no.seed = 5;
  const CurlNoisePotential<D> noise(no);
  for (int shape = 0; shape < 2; ++shape) {
    const Vec<D> c = Vec<D>::Constant(0.5);
    const SolidBoundary<D> solid = shape == 0 ? round_surface<D>(c, 0.2, D == 2 ? 64 : 32)
                                              : box_surface<D>(c, Vec<D>::Constant(0.18), 0.3);
    SolidRampOptions ro;
    ro.influence_radius = 0.08;
    const AdditiveSolidRamp<CurlNoisePotential<D>> add(noise, solid, lat, ro);
    const double d0 = add.influence_radius();
    const SolidDistance<D> dist{&add.proximity()};
    const auto mult = multiplicative_ramp<DefaultRamp<D>>(noise, dist, d0);
    AffinePotential<D> target; // eq. 9.18 with a constant target: the mean solid-vertex potential
    for (int k = 0; k < potential_components<D>; ++k) {
      double s = 0;
      for (std::size_t v = 0; v < solid.vertex_count(); ++v)
        s += add.vertex_potentials()[static_cast<Eigen::Index>(v) * potential_components<D> + k];
      target.constant[k] = s / double(solid.vertex_count());
    }
    const auto corr = target_corrected_ramp<DefaultRamp<D>>(noise, dist, target, d0);
    // Normal velocity on the surface (round-off, as in test_solid_ramp.cpp) and divergence in the band.
    double un_add = 0, un_mult = 0, un_corr = 0, un_amb = 0, umax = 0, div = 0;
    double dev_add = 0, dev_mult = 0, dev_corr = 0;
    int band = 0;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0.02, 1.0);
    for (const auto& [p, t] : surface_points(solid, lat, 4000, 11)) {
      const Vec<D> n = solid.normal(static_cast<std::size_t>(t));
      const Vec<D> ua = curl_of<D>(noise.potential(p));
      umax = std::max(umax, ua.norm());
      un_amb = std::max(un_amb, std::abs(ua.dot(n)));
      un_add = std::max(un_add, std::abs(add.velocity(p).dot(n)));
      un_mult = std::max(un_mult, std::abs(mult.velocity(p).dot(n)));
      un_corr = std::max(un_corr, std::abs(corr.velocity(p).dot(n)));
      // Band points on the fluid side of the (convex) solids, outside every face's plane.
      const Vec<D> q = p + U(rng) * d0 * n;
      const auto cp = add.proximity().closest(q);
      if (!cp.found() || std::abs(cp.distance - (q - p).norm()) > 1e-12) continue;
      ++band;
      const auto s = add.sample(q);
      div = std::max({div, std::abs(s.jacobian.trace()), std::abs(mult.jacobian(q).trace()),
                      std::abs(corr.jacobian(q).trace())});
      const Vec<D> u0 = curl_of<D>(noise.potential(q));
      const Eigen::Matrix<double, D, D> T = Eigen::Matrix<double, D, D>::Identity() - n * n.transpose();
      dev_add = std::max(dev_add, (T * (s.velocity - u0)).norm());
      dev_mult = std::max(dev_mult, (T * (mult.velocity(q) - u0)).norm());
      dev_corr = std::max(dev_corr, (T * (corr.velocity(q) - u0)).norm());
    }
    MESSAGE("D=" << D << std::string(shape == 0 ? " ball" : " box") << ": max|u.n|/max|u| ambient "
                 << un_amb / umax << ", additive " << un_add / umax << ", multiplicative " << un_mult / umax
                 << ", corrected " << un_corr / umax << "; band tangential deviation / max|u|: additive "
                 << dev_add / umax << ", multiplicative " << dev_mult / umax << ", corrected "
                 << dev_corr / umax << "; max|div| d0/max|u| " << div * d0 / umax);
    CHECK(band > 1000);
    CHECK(un_amb / umax > 0.1); // the raw noise penetrates the solid
    CHECK(un_add <= 1e-12 * umax);
    CHECK(un_mult <= 1e-12 * umax);
    CHECK(un_corr <= 1e-12 * umax);
    CHECK(div * d0 <= 1e-12 * umax);
    // Reported, not asserted: for noise that penetrates the solid (u.n ~ max|u| above) every ramp
    // must change psi along the surface by O(psi) within d0, so all three change the slip velocity by
    // O(max|u| h / d0); the additive ramp's advantage (no damping of d psi / dn, Fig. 11.6) shows where
    // the ambient field is nearly tangential already -- Curl-Flow's case, test_solid_comparison.cpp.
  }
}
