// MultigridPCG: agreement with the sparse direct (CHOLMOD) solution on Dirichlet, Neumann and
// mixed cut-cell problems in float and double, resolution-independent iteration counts, warm
// start, symmetry of the V-cycle preconditioner and the null-space report.
#include "solver_test_util.hpp"

#include <anydim/solver.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace anydim;
using anydim::test::Dim;

namespace {

template <int D_, class T_>
struct Case {
  static constexpr int D = D_;
  using T = T_;
};

template <class T>
double tolerance_for() {
  return std::is_same_v<T, float> ? 1e-4 : 1e-8; // float: two decades above its round-off
}

/// A family of test problems on which MGPCG must match the reference solution.
template <int D, class T>
LatticePoisson<D, T> make_problem(const std::string& kind, int n, DenseVector<T>& b) {
  if (kind == "nodal dirichlet") {
    b = test::random_vector<T>(static_cast<Eigen::Index>(std::pow(n + 1, D)), 1);
    return test::nodal_dirichlet<D, T>(n, b);
  }
  if (kind == "closed box") {
    IVec<D> c;
    c.fill(n);
    auto P = LatticePoisson<D, T>::cells(Lattice<D>(c, 1.0 / n));
    b = test::random_vector<T>(P.size(), 2); // not compatible: the solver projects it
    return P;
  }
  if (kind == "sphere, open wall" || kind == "sphere, closed") {
    auto P = test::cut_cell_sphere<D, T>(n, kind == "sphere, open wall");
    b = test::random_vector<T>(P.size(), 3);
    return P;
  }
  // "odd extents": a non-square box with odd sizes, open on the low side of axis 0.
  IVec<D> c;
  for (int a = 0; a < D; ++a)
    c[a] = n - 3 + 4 * a + 1;
  auto P = LatticePoisson<D, T>::cells(Lattice<D>(c, 1.0 / n));
  P.add_dirichlet_wall(0, 0, static_cast<T>(n * n));
  b = test::random_vector<T>(P.size(), 4);
  return P;
}

int test_size(int D) {
  return D == 2 ? 40 : 14;
}

} // namespace

TEST_CASE_TEMPLATE("MultigridPCG matches the sparse direct solution", C, Case<2, double>, Case<3, double>,
                   Case<2, float>, Case<3, float>) {
  constexpr int D = C::D;
  using T = typename C::T;
  const double tol = tolerance_for<T>();
  for (const std::string kind :
       {"nodal dirichlet", "closed box", "sphere, open wall", "sphere, closed", "odd extents"}) {
    CAPTURE(kind);
    DenseVector<T> b;
    const auto P = make_problem<D, T>(kind, test_size(D), b);
    double lambda_min = 0;
    const DenseVector<double> xref = test::reference_solve(P, b, &lambda_min);
    MultigridOptions o;
    o.tolerance = tol;
    MultigridPCG<D, T> mg(P, o);
    DenseVector<T> x;
    const SolveReport r = mg.solve(b, x);
    CHECK(r.converged);
    CHECK(r.iterations <= 25);
    const LatticeComponents comp = P.components();
    CHECK(r.null_space_dimension == comp.floating_count());
    if (kind == "closed box") CHECK(r.null_space_dimension == 1);
    if (kind == "closed box" || kind == "sphere, closed") CHECK(r.rhs_null_fraction > 0.0);
    if (kind == "nodal dirichlet" || kind == "sphere, open wall") CHECK(r.null_space_dimension == 0);
    // True residual in double arithmetic (round-off of the float solve is ~1e-6 << 1e-4).
    const double res = test::true_relative_residual(P, b, x);
    CHECK(res <= 2 * tol);
    // Error bound: x - x_ref is orthogonal to the null space (both zero mean per floating
    // component), so ||x - x_ref|| <= ||A (x - x_ref)|| / lambda_min <= (res + res_ref) ||b'|| / lambda_min.
    // lambda_min comes from inverse iteration (an upper estimate): factor 2 for its accuracy.
    DenseVector<double> bp = b.template cast<double>();
    LatticePoisson<D, double> Pd(P.extent());
    test::mask(P, b);
    DenseVector<T> bm = b;
    test::mask(P, bm);
    bp = bm.template cast<double>();
    test::project_floating(Pd, comp, bp);
    const double err = (x.template cast<double>() - xref).norm();
    INFO("err " << err << " bound " << 2 * (res + 1e-12) * bp.norm() / lambda_min << " lambda_min "
                << lambda_min);
    CHECK(err <= 2 * (res + 1e-12) * bp.norm() / lambda_min);
    CHECK(err <= 4 * tol * bp.norm() / lambda_min);
    // Inactive samples are 0 on output.
    for (std::int64_t o2 = 0; o2 < P.size(); ++o2)
      if (!P.is_active(o2)) CHECK(x[o2] == T(0));
  }
}

TEST_CASE_TEMPLATE("mixed precision (float V-cycle) keeps double accuracy and the iteration count", DimT,
                   Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  // The float V-cycle perturbs z = M^-1 r by ~1e-7 relative to z (float round-off, relative to
  // the current residual), so CG must still reach a tolerance far below float's epsilon: 1e-10
  // here, and within 2 iterations of the double preconditioner (the perturbation only enters the
  // search directions).
  for (const std::string kind : {"nodal dirichlet", "closed box", "sphere, open wall", "sphere, closed"}) {
    CAPTURE(kind);
    DenseVector<double> b;
    const auto P = make_problem<D, double>(kind, test_size(D), b);
    MultigridOptions o;
    o.tolerance = 1e-10;
    MultigridPCG<D, double> dbl(P, o);
    o.precision = MultigridPrecision::single;
    MultigridPCG<D, double> mix(P, o);
    CHECK_FALSE(dbl.preconditioner().mixed_precision());
    CHECK(mix.preconditioner().mixed_precision());
    CHECK(mix.levels() == dbl.levels());
    DenseVector<double> xd, xm;
    const SolveReport rd = dbl.solve(b, xd), rm = mix.solve(b, xm);
    CHECK(rd.converged);
    CHECK(rm.converged);
    CHECK(rm.iterations <= rd.iterations + 2);
    CHECK(test::true_relative_residual(P, b, xm) <= 2e-10);
    // Both solutions meet 1e-10 on the same (projected) system: they agree to that order
    // relative to the solution (x - x' = A^+ (r - r'), bounded by cond(A) * 2e-10 ~ 1e-7 at this size).
    CHECK((xm - xd).norm() <= 1e-6 * xd.norm());
  }
  // Single precision asked of a float solver is the float solver itself (no second hierarchy).
  DenseVector<float> bf;
  const auto Pf = make_problem<D, float>("nodal dirichlet", test_size(D), bf);
  MultigridOptions of;
  of.precision = MultigridPrecision::single;
  MultigridPCG<D, float> f(Pf, of);
  CHECK_FALSE(f.preconditioner().mixed_precision());
}

TEST_CASE_TEMPLATE("MultigridPCG iteration counts are resolution independent, plain CG's are not", DimT,
                   Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  const int coarse = D == 2 ? 64 : 32, fine = D == 2 ? 256 : 64;
  auto iterations = [](const LatticePoisson<D>& P, bool multigrid) {
    const DenseVector<double> b = test::random_vector<double>(P.size(), 8);
    DenseVector<double> x;
    if (multigrid) {
      MultigridPCG<D> mg(P);
      const SolveReport r = mg.solve(b, x);
      CHECK(r.converged);
      return r.iterations;
    }
    ConjugateGradient<LatticePoisson<D>> cg(P, {}, CGOptions{1e-6, 100000, false, false});
    const SolveReport r = cg.solve(b, x);
    CHECK(r.converged);
    return r.iterations;
  };
  auto open_box = [](int n) {
    IVec<D> c;
    c.fill(n);
    auto P = LatticePoisson<D>::cells(Lattice<D>(c, 1.0 / n));
    P.add_dirichlet_wall(D - 1, 1, static_cast<double>(n) * n);
    return P;
  };
  // Multigrid: the V-cycle reduces the error by a mesh-independent factor, so the iteration
  // count at 1e-6 may differ by a few between resolutions (bound: 3; measured 0-2), and stays
  // small (<= 15; measured 7-9).
  for (const bool sphere : {false, true}) {
    CAPTURE(sphere);
    const int ic =
        iterations(sphere ? test::cut_cell_sphere<D, double>(coarse, true) : open_box(coarse), true);
    const int ifn = iterations(sphere ? test::cut_cell_sphere<D, double>(fine, true) : open_box(fine), true);
    INFO("MGPCG iterations " << ic << " -> " << ifn);
    CHECK(std::abs(ifn - ic) <= 3);
    CHECK(ifn <= 15);
  }
  // Plain CG needs O(sqrt(kappa)) = O(n) iterations: doubling n should roughly double them
  // (bound: ratio >= 1.6; measured 1.95-1.98).
  const int n1 = D == 2 ? 64 : 16;
  const int c1 = iterations(open_box(n1), false), c2 = iterations(open_box(2 * n1), false);
  INFO("CG iterations " << c1 << " -> " << c2);
  CHECK(static_cast<double>(c2) >= 1.6 * c1);
}

TEST_CASE_TEMPLATE("MultigridPCG warm start from the solution converges at once", DimT, Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  const auto P = test::cut_cell_sphere<D, double>(D == 2 ? 48 : 16, false);
  const DenseVector<double> b = test::random_vector<double>(P.size(), 5);
  MultigridOptions tight;
  tight.tolerance = 1e-12;
  MultigridPCG<D> mg_tight(P, tight);
  DenseVector<double> x;
  REQUIRE(mg_tight.solve(b, x).converged);
  MultigridPCG<D> mg(P); // 1e-6
  const SolveReport r = mg.solve(b, x);
  CHECK(r.converged);
  CHECK(r.iterations <= 1); // residual 1e-12 << 1e-6: 0 expected
  // A partial warm start (a 1e-3 solution) saves iterations on the 1e-6 solve.
  MultigridOptions loose;
  loose.tolerance = 1e-3;
  MultigridPCG<D> mg_loose(P, loose);
  DenseVector<double> y, z;
  mg_loose.solve(b, y);
  const int cold = mg.solve(b, z).iterations;
  const int warm = mg.solve(b, y).iterations;
  CHECK(warm < cold);
  // Wrong-size initial guess: starts from zero.
  DenseVector<double> w(3);
  CHECK(mg.solve(b, w).iterations == cold);
}

TEST_CASE_TEMPLATE("the V-cycle is a symmetric positive definite preconditioner", DimT, Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  for (const auto smoother : {MultigridSmoother::red_black_gauss_seidel, MultigridSmoother::damped_jacobi}) {
    for (const std::string kind : {"sphere, open wall", "odd extents", "nodal dirichlet"}) {
      CAPTURE(kind);
      DenseVector<double> b;
      const auto P = make_problem<D, double>(kind, D == 2 ? 37 : 13, b);
      MultigridOptions o;
      o.smoother = smoother;
      MultigridPreconditioner<D> M(P, o);
      CHECK(M.levels() >= 2);
      DenseVector<double> u = test::random_vector<double>(P.size(), 12),
                          v = test::random_vector<double>(P.size(), 13);
      test::mask(P, u);
      test::mask(P, v);
      DenseVector<double> Mu, Mv;
      M.apply(u, Mu);
      M.apply(v, Mv);
      // Symmetry up to round-off: R = P^T / 2^D exactly, adjoint smoothers, symmetric coarse solve.
      CHECK(std::abs(u.dot(Mv) - v.dot(Mu)) <= 1e-12 * u.norm() * Mv.norm());
      CHECK(u.dot(Mu) > 0.0);
      CHECK(v.dot(Mv) > 0.0);
      // And a useful one: MGPCG converges with either smoother.
      o.tolerance = 1e-8;
      MultigridPCG<D> mg(P, o);
      DenseVector<double> xs;
      const SolveReport r = mg.solve(b, xs);
      CHECK(r.converged);
      CHECK(r.iterations <= (smoother == MultigridSmoother::damped_jacobi ? 30 : 20));
    }
  }
}

TEST_CASE("MultigridPCG: null-space report, zero-mean solutions, options") {
  // Two floating regions separated by a solid slab, one grounded region.
  auto P = LatticePoisson<2>::cells(Lattice<2>({24, 16}, 1.0 / 24));
  for (std::int64_t o = 0; o < P.size(); ++o) {
    const auto i = P.index(o);
    if (i[0] == 8 || i[0] == 16) P.active_mask()[static_cast<std::size_t>(o)] = 0;
  }
  P.add_dirichlet_wall(0, 1, 576.0);
  const DenseVector<double> b = test::random_vector<double>(P.size(), 9);
  MultigridPCG<2> mg(P);
  CHECK(mg.null_space_dimension() == 2);
  DenseVector<double> x;
  const SolveReport r = mg.solve(b, x);
  CHECK(r.converged);
  CHECK(r.null_space_dimension == 2);
  const LatticeComponents comp = P.components();
  for (int k = 0; k < comp.count(); ++k) {
    double s = 0;
    for (std::int64_t o = 0; o < P.size(); ++o)
      if (comp.label[static_cast<std::size_t>(o)] == k) s += x[o];
    if (comp.floating[static_cast<std::size_t>(k)]) CHECK(std::abs(s) <= 1e-10 * x.cwiseAbs().sum());
  }
  // rhs_null_fraction is the removed part ||b - b'|| / ||b|| of the active rhs.
  DenseVector<double> bm = b;
  test::mask(P, bm);
  DenseVector<double> bp = bm;
  test::project_floating(P, comp, bp);
  DenseVector<double> bact = bm;
  CHECK(r.rhs_null_fraction == doctest::Approx((bm - bp).norm() / bact.norm()).epsilon(1e-9));
  MultigridOptions bad;
  bad.sweeps = 0;
  CHECK_THROWS_AS(MultigridPCG<2>(P, bad), input_error);
  MultigridOptions few;
  few.max_iterations = 2;
  few.tolerance = 1e-12;
  MultigridPCG<2> mg2(P, few);
  DenseVector<double> x2;
  const SolveReport r2 = mg2.solve(b, x2);
  CHECK(!r2.converged);
  CHECK(r2.iterations == 2);
  few.throw_on_failure = true;
  MultigridPCG<2> mg3(P, few);
  DenseVector<double> x3;
  CHECK_THROWS_AS(mg3.solve(b, x3), solver_error);
}
