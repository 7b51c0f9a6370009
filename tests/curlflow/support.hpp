#pragma once
// Shared helpers of the Curl-Flow tests: random potentials / face fields, dimension and degree tags.
#include <anydim/curlflow.hpp>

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
