#pragma once
// Helpers of the solid-boundary tests: solid surfaces over D (disk/sphere, rotated box, thin plate,
// random star, torus / annulus), ambient Curl-Flow fields, random surface points and the checks.
#include "support.hpp"

#include <anydim/curlflow/solid_ramp.hpp>
#include <anydim/fluid/projection.hpp>
#include <anydim/fluid/solid_curlflow_interpolation.hpp>
#include <anydim/grid/level_set_shapes.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace cftest {
using namespace anydim;

/// A closed triangle mesh of the surface (u, v) -> f(u, v) on a periodic nu x nv grid (torus), or
/// with the v = 0 / v = 1 rows collapsed to poles (sphere-like), outward for a right-handed f.
template <class F>
SolidBoundary<3> param_surface(int nu, int nv, bool poles, F&& f) {
  std::vector<Vec<3>> x;
  std::vector<std::array<int, 3>> t;
  if (!poles) {
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        x.push_back(f(double(i) / nu, double(j) / nv));
    auto id = [&](int i, int j) { return (j % nv) * nu + (i % nu); };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  } else {
    // rows j = 1 .. nv-1, poles 0 (v = 0) and 1 (v = 1)
    x.push_back(f(0.0, 0.0));
    x.push_back(f(0.0, 1.0));
    for (int j = 1; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        x.push_back(f(double(i) / nu, double(j) / nv));
    auto id = [&](int i, int j) { return 2 + (j - 1) * nu + (i % nu); };
    for (int i = 0; i < nu; ++i) {
      t.push_back({0, id(i + 1, 1), id(i, 1)});
      t.push_back({1, id(i, nv - 1), id(i + 1, nv - 1)});
    }
    for (int j = 1; j + 1 < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  }
  return SolidBoundary<3>(std::move(x), std::move(t));
}

/// Sphere / circle of radius r about c with a random radial factor 1 + star * U(-1, 1) per vertex.
template <int D>
SolidBoundary<D> round_surface(const Vec<D>& c, double r, int n, double star = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  constexpr double pi = std::numbers::pi;
  if constexpr (D == 2) {
    std::vector<Vec<2>> p;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * pi * i / n, rr = r * (1.0 + star * U(rng));
      p.push_back(c + rr * Vec<2>(std::cos(a), std::sin(a)));
    }
    return SolidBoundary<2>::polygon(std::move(p));
  } else {
    // (u, v) -> azimuth, polar angle from the south pole: outward with this orientation.
    std::vector<double> radius;
    auto b = param_surface(n, n / 2, true, [&](double u, double v) {
      const double ph = 2 * pi * u, th = pi * v;
      return Vec<3>(c + r * Vec<3>(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th)));
    });
    if (star == 0.0) return b;
    std::vector<Vec<3>> x = b.vertices();
    for (auto& p : x)
      p = c + (p - c) * (1.0 + star * U(rng));
    return SolidBoundary<3>(std::move(x), b.simplices());
  }
}

/// A rotated box (rectangle) with half sizes `half` about c: sharp corners and edges.
template <int D>
SolidBoundary<D> box_surface(const Vec<D>& c, const Vec<D>& half, double angle) {
  Eigen::Matrix<double, D, D> R = Eigen::Matrix<double, D, D>::Identity();
  const double cs = std::cos(angle), sn = std::sin(angle);
  R(0, 0) = cs, R(0, 1) = -sn, R(1, 0) = sn, R(1, 1) = cs;
  if constexpr (D == 3) {
    Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
    Q(1, 1) = std::cos(0.7), Q(1, 2) = -std::sin(0.7), Q(2, 1) = std::sin(0.7), Q(2, 2) = std::cos(0.7);
    R = R * Q;
  }
  std::vector<Vec<D>> x;
  for (unsigned k = 0; k < (1u << D); ++k) {
    Vec<D> p;
    for (int a = 0; a < D; ++a)
      p[a] = (k >> a) & 1u ? half[a] : -half[a];
    x.push_back(c + R * p);
  }
  if constexpr (D == 2) {
    std::vector<std::array<int, 2>> s{{0, 1}, {1, 3}, {3, 2}, {2, 0}};
    return SolidBoundary<2>(std::move(x), std::move(s));
  } else {
    // Faces of the unit cube with outward orientation (corner k: bit a = coordinate a).
    std::vector<std::array<int, 3>> t{{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                      {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
    return SolidBoundary<3>(std::move(x), std::move(t));
  }
}

/// Torus (3D, genus 1) / annulus (2D: outer circle counter-clockwise, inner clockwise).
template <int D>
SolidBoundary<D> ring_surface(const Vec<D>& c, double R, double r, int n) {
  constexpr double pi = std::numbers::pi;
  if constexpr (D == 2) {
    auto outer = round_surface<2>(c, R + r, n);
    std::vector<Vec<2>> p;
    for (int i = 0; i < n; ++i) {
      const double a = -2 * pi * i / n;
      p.push_back(c + (R - r) * Vec<2>(std::cos(a), std::sin(a)));
    }
    return outer.merged(SolidBoundary<2>::polygon(std::move(p)));
  } else {
    return param_surface(n, n / 2, false, [&](double u, double v) {
      const double ph = 2 * pi * u, th = 2 * pi * v;
      return Vec<3>(c + Vec<3>((R + r * std::cos(th)) * std::cos(ph), (R + r * std::cos(th)) * std::sin(ph),
                               r * std::sin(th)));
    });
  }
}

/// A discretely divergence-free random potential on a closed box as a Curl-Flow field.
template <int D, int N = 2>
CurlFlow<D, N> random_flow(const Lattice<D>& lat, unsigned seed) {
  const auto bc = ExteriorBoundary<D>::closed_box();
  CurlFlowOptions<D> o;
  o.boundary = bc;
  return CurlFlow<D, N>(random_potential<D>(lat, bc, seed), o);
}

/// Uniformly distributed random points on the simplices (by measure) inside the domain box.
template <int D>
std::vector<std::pair<Vec<D>, int>> surface_points(const SolidBoundary<D>& b, const Lattice<D>& lat,
                                                   int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> w;
  for (std::size_t t = 0; t < b.simplex_count(); ++t)
    w.push_back(b.measure(t));
  std::discrete_distribution<int> pick(w.begin(), w.end());
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<std::pair<Vec<D>, int>> out;
  const Vec<D> lo = lat.origin(), hi = lat.upper();
  int guard = 0;
  while (static_cast<int>(out.size()) < count && guard++ < 100 * count) {
    const int t = pick(rng);
    const auto c = b.corners(static_cast<std::size_t>(t));
    std::array<double, D + 1> cut{};
    cut[0] = 0.0;
    cut[D] = 1.0;
    for (int k = 1; k < D; ++k)
      cut[static_cast<std::size_t>(k)] = U(rng);
    std::sort(cut.begin(), cut.end());
    Vec<D> p = Vec<D>::Zero();
    for (int k = 0; k < D; ++k)
      p += (cut[static_cast<std::size_t>(k) + 1] - cut[static_cast<std::size_t>(k)]) *
           c[static_cast<std::size_t>(k)];
    bool in = true;
    for (int a = 0; a < D; ++a)
      in = in && p[a] > lo[a] && p[a] < hi[a];
    if (in) out.emplace_back(p, t);
  }
  return out;
}

struct ExactnessNumbers {
  double normal = 0.0;     ///< max |u . n| / max|u| over surface points
  double divergence = 0.0; ///< max |trace J| h / max|u| over ramp-zone points
  double max_speed = 0.0;
  int surface_points = 0, zone_points = 0;
};

/// Normal velocity on `count` surface points and analytic divergence at as many points within d0
/// of them (and in the solid), relative to the largest speed seen.
template <class F>
ExactnessNumbers exactness(const F& f, int count, unsigned seed) {
  constexpr int D = F::dimension;
  const auto& b = f.boundary();
  const Lattice<D>& lat = f.domain();
  ExactnessNumbers r;
  std::vector<double> un;
  const auto pts = surface_points<D>(b, lat, count, seed);
  std::mt19937 rng(seed + 7);
  std::normal_distribution<double> G(0.0, 1.0);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double maxdiv = 0.0;
  for (const auto& [p, t] : pts) {
    const Vec<D> u = f.velocity(p);
    r.max_speed = std::max(r.max_speed, u.norm());
    un.push_back(std::abs(u.dot(b.normal(static_cast<std::size_t>(t)))));
    Vec<D> dir;
    for (int a = 0; a < D; ++a)
      dir[a] = G(rng);
    const Vec<D> q = p + U(rng) * f.influence_radius() * dir.normalized();
    const auto J = f.jacobian(q);
    r.max_speed = std::max(r.max_speed, f.velocity(q).norm());
    maxdiv = std::max(maxdiv, std::abs(J.trace()));
    r.zone_points += f.in_ramp_zone(q) ? 1 : 0;
  }
  r.surface_points = static_cast<int>(pts.size());
  for (double v : un)
    r.normal = std::max(r.normal, v / r.max_speed);
  r.divergence = maxdiv * lat.h() / r.max_speed;
  return r;
}

} // namespace cftest

namespace cftest {
/// A random field projected by the cut-cell projection around a ball (closed box), its stretched
/// fluxes W u (§12.2.1) and the potential recovered from them (sweep; 3D boundary fix + gauge).
template <int D>
struct CutCellFlow {
  Lattice<D> lat;
  NodeLevelSet<D> ls;
  std::unique_ptr<CutCellGeometry<D>> geometry;
  FaceField<D> flux; ///< W u
  PotentialField<D> psi;
  PotentialReport report;
};

/// Central-difference Jacobian of a velocity field at x (step h: truncation error O(h^2)).
template <int D, class F>
Eigen::Matrix<double, D, D> central_jacobian(const F& f, const Vec<D>& x, double h) {
  Eigen::Matrix<double, D, D> J;
  for (int a = 0; a < D; ++a) {
    Vec<D> y0 = x, y1 = x;
    y0[a] -= h;
    y1[a] += h;
    J.col(a) = (f.velocity(y1) - f.velocity(y0)) / (2 * h);
  }
  return J;
}

template <int D, int Ghost = 1>
CutCellFlow<D> cut_cell_flow(const Lattice<D>& lat, const Vec<D>& c, double r, unsigned seed) {
  CutCellFlow<D> f{lat, NodeLevelSet<D>::sample(lat, Sphere<D>(c, r)), nullptr, FaceField<D>(lat), {}, {}};
  f.geometry = std::make_unique<CutCellGeometry<D>>(f.ls);
  const auto bc = ExteriorBoundary<D>::closed_box();
  CutCellProjectionOptions po;
  po.solver.tolerance = 1e-13;
  po.solver.max_iterations = 500;
  CutCellProjection<D> proj(*f.geometry, bc, {}, po);
  FaceField<D> u = random_faces<D>(lat, seed);
  CellField<D> p(lat);
  proj.project(u, p, 1.0);
  f.flux = u;
  for (int a = 0; a < D; ++a)
    f.flux[a].for_each([&](const IVec<D>& i) { f.flux[a](i) *= proj.face_weights()[a](i); });
  PotentialOptions<D> opt;
  opt.boundary = bc;
  opt.divergence_tolerance = 1e-9;
  opt.gauge.tolerance = 1e-10;
  opt.gauge.max_iterations = 400;
  opt.ghost = Ghost;
  PotentialSolver<D> s(lat, opt);
  f.psi = s.solve(f.flux);
  f.report = s.report();
  return f;
}
} // namespace cftest
