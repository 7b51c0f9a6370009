// Convergence of Curl-Flow interpolation (thesis §13.5, Table 13.5): an analytically divergence-free
// field is sampled on faces, projected, reconstructed and interpolated at fine points; the L-inf
// error must fall at second order for both direct multilinear and Curl-Flow N = 2 at EVERY
// refinement (the thesis's Curl-Flow dips to 1.17 there), with Curl-Flow within 1.1x of multilinear.
#include "support.hpp"

#include <cstdio>

using namespace anydim;
using namespace cftest;

namespace {
/// 2D: the field of §13.5; 3D: a Taylor-Green-type field, closed (u.n = 0) on the walls of [0,1]^3.
template <int D>
Vec<D> analytic_field(const Vec<D>& x) {
  const double p = 2 * M_PI;
  Vec<D> u;
  if constexpr (D == 2) {
    u << std::sin(p * x[0]) * std::cos(p * x[1]), -std::cos(p * x[0]) * std::sin(p * x[1]);
  } else {
    u << std::sin(p * x[0]) * std::cos(p * x[1]) * std::cos(p * x[2]),
        std::cos(p * x[0]) * std::sin(p * x[1]) * std::cos(p * x[2]),
        -2 * std::cos(p * x[0]) * std::cos(p * x[1]) * std::sin(p * x[2]);
  }
  return u;
}

struct Errors {
  double multilinear = 0, curlflow = 0;
};

template <int D>
Errors errors_at(int n) {
  IVec<D> c{};
  c.fill(n);
  const Lattice<D> lat(c, 1.0 / n);
  FaceField<D> u(lat);
  for (int a = 0; a < D; ++a) {
    auto& f = normal_component(u, a);
    f.for_each([&](const IVec<D>& i) { f(i) = analytic_field<D>(f.center(i))[a]; });
  }
  ProjectionOptions po;
  po.solver.tolerance = 1e-12;
  const auto bc = ExteriorBoundary<D>::closed_box();
  project_divergence_free(u, bc, po);
  const CurlFlow<D, 2> cf(reconstruct<D>(u, bc, 1e-12));
  const MacMultilinear<D> ml(u);
  // Fine points: s^D per cell at the same relative positions for every n (corners, edge midpoints,
  // centres), walls included -- the multilinear error peaks at the cell-centre midpoints.
  const int s = 2;
  IVec<D> pc{};
  pc.fill(n * s + 1);
  Errors e;
  for_each_index<D>(pc, [&](const IVec<D>& k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = double(k[a]) / (n * s);
    const Vec<D> ue = analytic_field<D>(x);
    e.multilinear = std::max(e.multilinear, (ml.velocity(x) - ue).template lpNorm<Eigen::Infinity>());
    e.curlflow = std::max(e.curlflow, (cf.velocity(x) - ue).template lpNorm<Eigen::Infinity>());
  });
  return e;
}

template <int D>
void convergence(const std::vector<int>& sizes) {
  Errors prev{};
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const Errors e = errors_at<D>(sizes[k]);
    MESSAGE(D, "D n = ", sizes[k], ": multilinear ", e.multilinear, ", Curl-Flow N=2 ", e.curlflow,
            " (ratio ", e.curlflow / e.multilinear, ")");
    // Curl-Flow's quadratic B-spline smooths with the same h^2 constant as linear interpolation
    // (pi^2 h^2 for this field); 1.1x is the bound.
    CHECK(e.curlflow <= 1.1 * e.multilinear);
    if (k > 0) {
      const double om = std::log2(prev.multilinear / e.multilinear),
                   oc = std::log2(prev.curlflow / e.curlflow);
      MESSAGE("  observed orders: multilinear ", om, ", Curl-Flow ", oc);
      CHECK(om >= 1.9);
      CHECK(oc >= 1.9);
    }
    prev = e;
  }
}
} // namespace

TEST_CASE("convergence 2D (Table 13.5 field): second order at every refinement, 16^2 .. 512^2") {
  convergence<2>({16, 32, 64, 128, 256, 512});
}

TEST_CASE("convergence 3D (Taylor-Green-type field): second order, 16^3 and 32^3") {
  convergence<3>({16, 32});
}
