#pragma once
// Shared helpers of the solver tests: deterministic random vectors, the test problems (uniform
// nodal Dirichlet, closed cell box, cut-cell sphere with an open wall), a sparse direct reference
// solve that handles floating components, and a smallest-eigenvalue estimate for error bounds.
#include <anydim/grid/lattice.hpp>
#include <anydim/solver.hpp>

#include "../support/dim.hpp"
#include <cmath>
#include <Eigen/SparseCore>
#include <random>
#include <vector>

namespace anydim::test {

template <class T>
DenseVector<T> random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  DenseVector<T> v(n);
  for (Eigen::Index i = 0; i < n; ++i)
    v[i] = static_cast<T>(u(g));
  return v;
}

/// Zero the entries of inactive samples.
template <int D, class T>
void mask(const LatticePoisson<D, T>& P, DenseVector<T>& v) {
  for (std::int64_t o = 0; o < P.size(); ++o)
    if (!P.is_active(o)) v[o] = T(0);
}

/// Nodal Poisson on [0,1]^D with n cells per axis and Dirichlet data on the box boundary
/// (boundary nodes eliminated with values g). Returns the problem; rhs gets the folded data.
template <int D, class T>
LatticePoisson<D, T> nodal_dirichlet(int n, DenseVector<T>& rhs, unsigned seed = 7) {
  IVec<D> cells;
  cells.fill(n);
  auto P = LatticePoisson<D, T>::nodes(Lattice<D>(cells, 1.0 / n));
  if (rhs.size() != P.size()) rhs = DenseVector<T>::Zero(P.size());
  const DenseVector<T> g = random_vector<T>(P.size(), seed);
  P.eliminate_boundary([&](const IVec<D>& i) { return g[P.offset(i)]; }, rhs);
  return P;
}

/// Fraction of the (D-1)-face / D-cell box [lo, lo + ext] (ext_a = 0 on the normal axis) outside
/// the ball, by s^k midpoint samples.
template <int D>
double outside_fraction(const Vec<D>& lo, const Vec<D>& ext, const Vec<D>& centre, double radius, int s = 4) {
  int total = 0, out = 0;
  IVec<D> e;
  for (int a = 0; a < D; ++a)
    e[a] = ext[a] > 0 ? s : 1;
  for_each_index<D>(e, [&](const IVec<D>& k) {
    Vec<D> p;
    for (int a = 0; a < D; ++a)
      p[a] = lo[a] + (ext[a] > 0 ? (k[a] + 0.5) / s * ext[a] : 0.0);
    ++total;
    if ((p - centre).norm() > radius) ++out;
  });
  return static_cast<double>(out) / total;
}

/// Cell-centred Poisson on [0,1]^D with n^D cells around a solid ball (centre 0.53.., radius
/// 0.27): face weights fraction / h^2 (cut cells), cells with no open face inactive. Closed box,
/// or with open = true a Dirichlet p = 0 wall on the high side of the last axis.
template <int D, class T>
LatticePoisson<D, T> cut_cell_sphere(int n, bool open) {
  IVec<D> cells;
  cells.fill(n);
  const Lattice<D> lat(cells, 1.0 / n);
  auto P = LatticePoisson<D, T>::cells(lat);
  const double h = lat.h();
  Vec<D> centre;
  for (int a = 0; a < D; ++a)
    centre[a] = 0.53 - 0.02 * a;
  const double radius = 0.27;
  for (std::int64_t o = 0; o < P.size(); ++o) {
    const IVec<D> i = P.index(o);
    for (int a = 0; a < D; ++a) {
      if (i[a] + 1 >= n) continue;
      Vec<D> lo, ext;
      for (int b = 0; b < D; ++b) {
        lo[b] = (i[b] + (b == a ? 1 : 0)) * h;
        ext[b] = b == a ? 0.0 : h;
      }
      P.weights(a)[static_cast<std::size_t>(o)] =
          static_cast<T>(outside_fraction<D>(lo, ext, centre, radius) / (h * h));
    }
  }
  if (open) {
    // Open wall: each cell's face on the wall couples to p = 0 with its face fraction.
    for (std::int64_t o = 0; o < P.size(); ++o) {
      const IVec<D> i = P.index(o);
      if (i[D - 1] != n - 1) continue;
      Vec<D> lo, ext;
      for (int b = 0; b < D; ++b) {
        lo[b] = (i[b] + (b == D - 1 ? 1 : 0)) * h;
        ext[b] = b == D - 1 ? 0.0 : h;
      }
      P.diagonal_terms()[static_cast<std::size_t>(o)] =
          static_cast<T>(outside_fraction<D>(lo, ext, centre, radius) / (h * h));
    }
  }
  // Cells with no open face are solid (not unknowns).
  for (std::int64_t o = 0; o < P.size(); ++o) {
    const IVec<D> i = P.index(o);
    double s = P.diagonal_terms()[static_cast<std::size_t>(o)];
    for (int a = 0; a < D; ++a) {
      s += P.weights(a)[static_cast<std::size_t>(o)];
      if (i[a] > 0) s += P.weights(a)[static_cast<std::size_t>(o - P.stride(a))];
    }
    if (s == 0) P.active_mask()[static_cast<std::size_t>(o)] = 0;
  }
  return P;
}

/// Zero mean per floating component (the projection MultigridPCG applies).
template <int D, class T>
void project_floating(const LatticePoisson<D, T>& P, const LatticeComponents& comp, DenseVector<T>& v) {
  std::vector<double> sum(static_cast<std::size_t>(comp.count()), 0.0);
  for (std::int64_t o = 0; o < P.size(); ++o)
    if (const int k = comp.label[static_cast<std::size_t>(o)]; k >= 0)
      sum[static_cast<std::size_t>(k)] += v[o];
  for (std::int64_t o = 0; o < P.size(); ++o)
    if (const int k = comp.label[static_cast<std::size_t>(o)];
        k >= 0 && comp.floating[static_cast<std::size_t>(k)])
      v[o] -= static_cast<T>(sum[static_cast<std::size_t>(k)] /
                             static_cast<double>(comp.size[static_cast<std::size_t>(k)]));
}

/// Reference solution of A x = b (full-box vectors, double): b projected per floating component,
/// one sample of each floating component pinned to 0, the rest solved by the best sparse direct
/// solver, x shifted to zero mean per floating component. Also returns lambda_min of the pinned
/// (SPD) matrix by inverse iteration: by Cauchy interlacing it is <= the smallest non-zero
/// eigenvalue of A, so ||e|| <= ||A e|| / lambda_min for any e orthogonal to the null space.
template <int D, class T>
DenseVector<double> reference_solve(const LatticePoisson<D, T>& P, const DenseVector<T>& b_full,
                                    double* lambda_min = nullptr) {
  LatticePoisson<D, double> Q(P.extent());
  for (int a = 0; a < D; ++a)
    for (std::size_t u = 0; u < P.weights(a).size(); ++u)
      Q.weights(a)[u] = P.weights(a)[u];
  for (std::size_t u = 0; u < P.diagonal_terms().size(); ++u)
    Q.diagonal_terms()[u] = P.diagonal_terms()[u];
  Q.active_mask() = P.active_mask();
  const LatticeComponents comp = Q.components();
  DenseVector<double> b = b_full.template cast<double>();
  mask(Q, b);
  project_floating(Q, comp, b);
  // Pin the first sample of each floating component: it becomes inactive, value 0.
  std::vector<char> pinned(static_cast<std::size_t>(comp.count()), 0);
  for (std::int64_t o = 0; o < Q.size(); ++o)
    if (const int k = comp.label[static_cast<std::size_t>(o)];
        k >= 0 && comp.floating[static_cast<std::size_t>(k)] && !pinned[static_cast<std::size_t>(k)]) {
      pinned[static_cast<std::size_t>(k)] = 1;
      Q.eliminate(Q.index(o), 0.0, b);
    }
  const Eigen::SparseMatrix<double> A = Q.to_sparse();
  DirectSolver<double> solver(A);
  DenseVector<double> x = Q.scatter(solver.solve(Q.gather(b)));
  project_floating(Q, comp, x);
  if (lambda_min) {
    DenseVector<double> v = random_vector<double>(A.rows(), 99);
    double lam = 0;
    for (int it = 0; it < 60; ++it) {
      v /= v.norm();
      const DenseVector<double> w = solver.solve(v);
      lam = 1.0 / v.dot(w); // Rayleigh quotient of A^-1 -> 1 / lambda_min from below
      v = w;
    }
    *lambda_min = lam;
  }
  return x;
}

/// ||b' - A x|| / ||b'|| in double with b' = b projected per floating component (full box).
template <int D, class T>
double true_relative_residual(const LatticePoisson<D, T>& P, const DenseVector<T>& b_full,
                              const DenseVector<T>& x) {
  const LatticeComponents comp = P.components();
  DenseVector<T> b = b_full;
  mask(P, b);
  project_floating(P, comp, b);
  DenseVector<T> ax;
  P.apply(x, ax);
  return (b.template cast<double>() - ax.template cast<double>()).norm() / b.template cast<double>().norm();
}

} // namespace anydim::test
