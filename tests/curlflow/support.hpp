#pragma once
// Shared helpers of the Curl-Flow tests: random potentials / face fields, dimension and degree tags.
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/curlflow.hpp>
// linked with anydim::precompiled: the library's potential solvers, interpolants and smoke solvers
#include <anydim/precompiled/fluid.hpp>

#include <doctest/doctest.h>

#include <limits>
#include <random>

namespace cftest {
using namespace anydim;

template <int D_, int N_ = 2>
struct Case {
  static constexpr int D = D_;
  static constexpr int N = N_;
};

inline constexpr double eps = std::numeric_limits<double>::epsilon();

template <int D>
Lattice<D> box_lattice(int n0, double h = 0.0, double origin = -0.25) {
  IVec<D> n{};
  for (int a = 0; a < D; ++a)
    n[a] = n0 + a; // non-cubic on purpose: catches swapped axes
  Vec<D> o = Vec<D>::Constant(origin);
  for (int a = 0; a < D; ++a)
    o[a] += 0.1 * a;
  return Lattice<D>(n, h > 0 ? h : 1.0 / n0, o);
}

/// A random potential; tangential components vanish on the boundary edges of closed walls, so
/// its discrete curl has zero flux through them.
template <int D>
PotentialField<D> random_potential(const Lattice<D>& lat, const ExteriorBoundary<D>& bc, unsigned seed) {
  PotentialField<D> psi(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int c = 0; c < PotentialField<D>::components; ++c) {
    auto& f = psi[c];
    const OrientationSet S = f.orientation();
    f.for_each([&](const IVec<D>& i) {
      double v = U(rng);
      for (int a = 0; a < D; ++a) {
        if (contains(S, a)) continue; // lies in walls normal to a only when i_a is 0 or n_a
        if ((i[a] == 0 && bc.closed(a, 0)) || (i[a] == lat.cells(a) && bc.closed(a, 1))) v = 0.0;
      }
      f(i) = v;
    });
  }
  return psi;
}

template <int D>
FaceField<D> random_faces(const Lattice<D>& lat, unsigned seed) {
  FaceField<D> u(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int c = 0; c < D; ++c)
    u[c].for_each([&](const IVec<D>& i) { u[c](i) = U(rng); });
  return u;
}

/// max over faces of |a - b|.
template <int D>
double max_face_difference(const FaceField<D>& a, const FaceField<D>& b) {
  double m = 0;
  for (int c = 0; c < D; ++c)
    a[c].for_each([&](const IVec<D>& i) { m = std::max(m, std::abs(a[c](i) - b[c](i))); });
  return m;
}

/// A mixed boundary: inflow on the low x wall, outflow (inflow type) on the high x wall, open on
/// the high y wall, closed elsewhere.
template <int D>
ExteriorBoundary<D> mixed_boundary() {
  auto bc = ExteriorBoundary<D>::channel(0);
  bc.set(1, 1, WallType::open);
  return bc;
}
} // namespace cftest

namespace cftest {
/// psi from face velocities: sweep (+ boundary fix and gauge in 3D) with a tight gauge tolerance.
template <int D>
PotentialField<D> reconstruct(const FaceField<D>& u, const ExteriorBoundary<D>& bc, double gauge_tol = 1e-11,
                              int ghost = 0) {
  PotentialOptions<D> opt;
  opt.boundary = bc;
  opt.divergence_tolerance = 1e-9;
  opt.gauge.tolerance = gauge_tol;
  opt.ghost = ghost;
  PotentialSolver<D> s(u.lattice(), opt);
  return s.solve(u);
}

/// Random points in the box: a third uniform, a third within one cell of a wall, a third on
/// walls / edges / corners exactly.
template <int D>
std::vector<Vec<D>> test_points(const Lattice<D>& lat, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Vec<D>> out;
  out.reserve(static_cast<std::size_t>(count));
  const Vec<D> lo = lat.origin(), hi = lat.upper();
  for (int k = 0; k < count; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = lo[a] + U(rng) * (hi[a] - lo[a]);
    const int kind = k % 3;
    if (kind >= 1) {
      // Snap 1..D coordinates near / onto a wall.
      const int m = 1 + static_cast<int>(U(rng) * D) % D;
      for (int q = 0; q < m; ++q) {
        const int a = static_cast<int>(U(rng) * D) % D;
        const bool high = U(rng) < 0.5;
        const double off = kind == 1 ? U(rng) * lat.h() : 0.0;
        x[a] = high ? hi[a] - off : lo[a] + off;
      }
    }
    out.push_back(x);
  }
  return out;
}
} // namespace cftest
