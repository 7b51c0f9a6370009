// Every solver of the module on 2D and 3D Poisson problems with a known discrete solution, the
// failure modes (NaN, indefinite matrices, breakdown) and SPQR least squares.
#include "solver_test_util.hpp"

#include <anydim/solver.hpp>
#include <doctest/doctest.h>

#include <atomic>

#include <cmath>
#include <Eigen/Dense>
#include <limits>

using namespace anydim;
using anydim::test::Dim;

namespace {

/// Known discrete solution: x*(p) = smooth function at the nodes of [0,1]^D with n cells; b = A x*
/// on the interior nodes with the boundary nodes eliminated (Dirichlet data x*). The unique
/// solution of the reduced system is x* on the interior.
template <int D, class T>
struct Manufactured {
  LatticePoisson<D, T> P;
  DenseVector<T> b, xstar;
  double lambda_min = 0; // exact smallest eigenvalue of the reduced operator
  explicit Manufactured(int n) {
    IVec<D> cells;
    cells.fill(n);
    const Lattice<D> lat(cells, 1.0 / n);
    P = LatticePoisson<D, T>::nodes(lat);
    xstar.resize(P.size());
    for (std::int64_t o = 0; o < P.size(); ++o) {
      const Vec<D> p = lat.center(0u, P.index(o));
      double v = 1.0;
      for (int a = 0; a < D; ++a)
        v *= std::sin(M_PI * (a + 1) * p[a] + 0.3 * a);
      xstar[o] = static_cast<T>(v + p[0]);
    }
    P.apply(xstar, b); // graph Laplacian of x* on every node (nothing eliminated yet)
    P.eliminate_boundary([&](const IVec<D>& i) { return xstar[P.offset(i)]; }, b);
    // 1D Dirichlet Laplacian with n - 1 interior nodes: lambda_min = 4/h^2 sin^2(pi / (2n)).
    const double h = 1.0 / n;
    lambda_min = D * 4.0 / (h * h) * std::pow(std::sin(M_PI / (2.0 * n)), 2);
  }
  /// ||x - x*|| on the interior and the true residual ||b - A x|| (double).
  [[nodiscard]] std::pair<double, double> error_and_residual(const DenseVector<T>& x_full) const {
    DenseVector<double> x = x_full.template cast<double>(), xs = xstar.template cast<double>();
    for (std::int64_t o = 0; o < P.size(); ++o)
      if (!P.is_active(o)) x[o] = xs[o] = 0;
    const Eigen::SparseMatrix<double> A = P.to_sparse().template cast<double>();
    const double res =
        (P.gather(b).template cast<double>() - A * P.gather(x_full).template cast<double>()).norm();
    return {(x - xs).norm(), res};
  }
  [[nodiscard]] double bnorm() const { return b.template cast<double>().norm(); }
};

// For every solver: the true residual meets the solver's own tolerance, and the error is bounded
// by residual / lambda_min (||x - x*|| = ||A^-1 (b - A x)|| <= ||b - A x|| / lambda_min), which
// with ||b - A x|| <= tol ||b|| is the tolerance times the conditioning ||b|| / lambda_min.
template <int D, class T>
void check_solution(const Manufactured<D, T>& m, const DenseVector<T>& x, double tol, const char* who) {
  const auto er = m.error_and_residual(x);
  const double err = er.first, res = er.second;
  INFO(who << ": error " << err << " residual " << res / m.bnorm() << " tol " << tol);
  // Residual in T-arithmetic of a converged solve: tol, plus round-off of A x in T.
  CHECK(res <= (tol + 50 * std::numeric_limits<T>::epsilon()) * m.bnorm());
  CHECK(err <= 1.001 * res / m.lambda_min + 1e-14);
  CHECK(err <= (tol + 50 * std::numeric_limits<T>::epsilon()) * m.bnorm() / m.lambda_min * 1.001);
}

int size_for(int D) {
  return D == 2 ? 32 : 12;
}

} // namespace

TEST_CASE_TEMPLATE("every solver recovers a manufactured discrete Poisson solution", DimT, Dim<2>, Dim<3>) {
  constexpr int D = DimT::D;
  const Manufactured<D, double> m(size_for(D));
  const double tol = 1e-8;
  const Eigen::SparseMatrix<double> A = m.P.to_sparse();
  const DenseVector<double> bc = m.P.gather(m.b);

  SUBCASE("matrix-free CG, no preconditioner") {
    ConjugateGradient<LatticePoisson<D>> cg(m.P, {}, CGOptions{tol, 5000, false, true});
    DenseVector<double> x;
    const SolveReport r = cg.solve(m.b, x);
    CHECK(r.converged);
    CHECK(r.relative_residual <= tol);
    check_solution(m, x, tol, "CG");
  }
  SUBCASE("matrix-free CG, Jacobi") {
    ConjugateGradient<LatticePoisson<D>, JacobiPreconditioner<double>> cg(
        m.P, JacobiPreconditioner<double>(m.P.diagonal_vector(), true), CGOptions{tol, 5000, false, true});
    DenseVector<double> x;
    CHECK(cg.solve(m.b, x).converged);
    check_solution(m, x, tol, "CG+Jacobi");
  }
  SUBCASE("SparseConjugateGradient as a LinearSolver") {
    SparseConjugateGradient<double> cg;
    cg.options().tolerance = tol;
    cg.options().max_iterations = 5000;
    cg.compute(A);
    const DenseVector<double> x = m.P.scatter(cg.solve(bc));
    CHECK(cg.report().converged);
    check_solution(m, x, tol, "SparseCG");
  }
  SUBCASE("EigenLDLT") {
    EigenLDLT<double> s(A);
    const DenseVector<double> x = m.P.scatter(s.solve(bc));
    CHECK(s.report().relative_residual < 1e-13);
    check_solution(m, x, 1e-13, "EigenLDLT");
  }
#if defined(ANYDIM_HAS_SUITESPARSE)
  SUBCASE("CholmodLLT") {
    CholmodLLT<double> s(A);
    const DenseVector<double> x = m.P.scatter(s.solve(bc));
    CHECK(s.report().relative_residual < 1e-13);
    check_solution(m, x, 1e-13, "CholmodLLT");
  }
  SUBCASE("SpqrSolver on the square SPD system") {
    SpqrSolver<double> s(A);
    CHECK(s.rank() == A.rows());
    const DenseVector<double> x = m.P.scatter(s.solve(bc));
    check_solution(m, x, 1e-12, "SPQR");
  }
#endif
  SUBCASE("MultigridPCG") {
    MultigridOptions o;
    o.tolerance = tol;
    MultigridPCG<D> mg(m.P, o);
    DenseVector<double> x;
    const SolveReport r = mg.solve(m.b, x);
    CHECK(r.converged);
    CHECK(r.null_space_dimension == 0);
    CHECK(r.iterations < 20); // multigrid: ~1 digit per iteration (measured 9-12 at 1e-8)
    check_solution(m, x, tol, "MGPCG");
  }
  SUBCASE("float: CG and MultigridPCG") {
    const Manufactured<D, float> mf(size_for(D));
    const double tolf = 1e-4; // float: 1e-4 leaves two decades above the float round-off of A x
    ConjugateGradient<LatticePoisson<D, float>> cg(mf.P, {}, CGOptions{tolf, 5000, false, true});
    DenseVector<float> x;
    CHECK(cg.solve(mf.b, x).converged);
    check_solution(mf, x, tolf, "CG float");
    MultigridOptions o;
    o.tolerance = tolf;
    MultigridPCG<D, float> mg(mf.P, o);
    DenseVector<float> y;
    CHECK(mg.solve(mf.b, y).converged);
    check_solution(mf, y, tolf, "MGPCG float");
  }
}

TEST_CASE("CG warm start from the exact solution takes no iteration") {
  const Manufactured<2, double> m(16);
  ConjugateGradient<LatticePoisson<2>> cg(m.P, {}, CGOptions{1e-8, 1000, false, false});
  DenseVector<double> x = m.xstar;
  test::mask(m.P, x);
  const SolveReport r = cg.solve(m.b, x);
  // x* solves the system up to the round-off of A x* (~1e-16 relative << 1e-8).
  CHECK(r.iterations == 0);
  CHECK(r.converged);
  CHECK(r.relative_residual < 1e-12);
}

TEST_CASE("non-finite input is an input_error naming the entry") {
  const Manufactured<2, double> m(8);
  DenseVector<double> b = m.b;
  b[m.P.offset({3, 4})] = std::numeric_limits<double>::quiet_NaN();
  ConjugateGradient<LatticePoisson<2>> cg(m.P);
  DenseVector<double> x;
  CHECK_THROWS_AS(cg.solve(b, x), input_error);
  CHECK_THROWS_WITH_AS(cg.solve(b, x), doctest::Contains("entry"), input_error);
  MultigridPCG<2> mg(m.P);
  CHECK_THROWS_AS(mg.solve(b, x), input_error);
  const Eigen::SparseMatrix<double> A = m.P.to_sparse();
  DenseVector<double> bc = m.P.gather(m.b);
  bc[5] = std::numeric_limits<double>::infinity();
  EigenLDLT<double> ldlt(A);
  CHECK_THROWS_AS(ldlt.solve(bc), input_error);
#if defined(ANYDIM_HAS_SUITESPARSE)
  CholmodLLT<double> llt(A);
  CHECK_THROWS_AS(llt.solve(bc), input_error);
  SpqrSolver<double> qr(A);
  CHECK_THROWS_AS(qr.solve(bc), input_error);
#endif
  Eigen::SparseMatrix<double> An = A;
  An.coeffRef(2, 2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(EigenLDLT<double>{An}, input_error);
  // A NaN weight in the lattice problem is rejected when a solver is built from it.
  LatticePoisson<2> Pn = m.P;
  Pn.weights(0)[static_cast<std::size_t>(Pn.offset({2, 2}))] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(MultigridPCG<2>{Pn}, input_error);
}

#if defined(ANYDIM_HAS_SUITESPARSE)
TEST_CASE("CHOLMOD's OpenMP regions run serial inside SerialOpenMPScope, and the ICVs come back") {
  // Debian's CHOLMOD links libgomp, so the scope must find it: otherwise every factorisation forks
  // CHOLMOD's 4-thread regions (serial_openmp.hpp: 68 vs 31 ms per factorisation on 2 cores).
  const Eigen::SparseMatrix<double> A = [] {
    Eigen::SparseMatrix<double> m(300, 300);
    for (int i = 0; i < 300; ++i) {
      m.insert(i, i) = 4.0;
      if (i > 0) m.insert(i, i - 1) = -1.0;
      if (i + 1 < 300) m.insert(i, i + 1) = -1.0;
    }
    return m;
  }();
  CholmodLLT<double> llt(A); // loads nothing new: libgomp came with libcholmod
  REQUIRE(detail::SerialOpenMPScope::available());
  const auto before = detail::SerialOpenMPScope::calling_thread_icvs();
  {
    detail::SerialOpenMPScope serial;
    CHECK(detail::SerialOpenMPScope::calling_thread_icvs() == std::pair<int, int>{1, 1});
    {
      detail::SerialOpenMPScope nested; // nests: restores the outer scope's values
      CHECK(detail::SerialOpenMPScope::calling_thread_icvs() == std::pair<int, int>{1, 1});
    }
    CHECK(detail::SerialOpenMPScope::calling_thread_icvs() == std::pair<int, int>{1, 1});
  }
  CHECK(detail::SerialOpenMPScope::calling_thread_icvs() == before);
  // the solves inside the scope are still exact: x = A^-1 b with b = A 1
  const DenseVector<double> x = llt.solve(A * DenseVector<double>::Ones(300));
  CHECK((x.array() - 1.0).abs().maxCoeff() < 1e-12); // cond(A) < 3: round-off level
  CHECK(detail::SerialOpenMPScope::calling_thread_icvs() == before);
}
#endif

#if defined(ANYDIM_HAS_SUITESPARSE) && !defined(ANYDIM_NO_GOMP_INTERPOSE) && defined(__linux__) &&           \
    defined(__GNUC__)
TEST_CASE(
    "inside SerialOpenMPScope CHOLMOD's regions are plain calls; elsewhere GOMP_parallel is libgomp's") {
  REQUIRE(detail::SerialOpenMPScope::interposed()); // the executable's GOMP_parallel wins
  // 3D Laplacian on 12^3: enough fill for CHOLMOD's supernodal factorisation (its OpenMP regions)
  const int m = 12, n = m * m * m;
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int i, int j, int k) { return (k * m + j) * m + i; };
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        t.emplace_back(id(i, j, k), id(i, j, k), 6.0);
        if (i > 0) t.emplace_back(id(i, j, k), id(i - 1, j, k), -1.0);
        if (i + 1 < m) t.emplace_back(id(i, j, k), id(i + 1, j, k), -1.0);
        if (j > 0) t.emplace_back(id(i, j, k), id(i, j - 1, k), -1.0);
        if (j + 1 < m) t.emplace_back(id(i, j, k), id(i, j + 1, k), -1.0);
        if (k > 0) t.emplace_back(id(i, j, k), id(i, j, k - 1), -1.0);
        if (k + 1 < m) t.emplace_back(id(i, j, k), id(i, j, k + 1), -1.0);
      }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  const long before = detail::serial_openmp_regions;
  CholmodLLT<double> llt(A);
  const long regions = detail::serial_openmp_regions - before;
  MESSAGE("CHOLMOD regions run as plain calls: " << regions);
  CHECK(regions > 0);
  const DenseVector<double> x = llt.solve(A * DenseVector<double>::Ones(n));
  CHECK((x.array() - 1.0).abs().maxCoeff() < 1e-12); // cond(A) < 12: round-off level
  // outside a scope a region gets libgomp's team (2 threads asked, dyn-var off: 2 run the body)
  std::atomic<int> calls{0};
  auto body = [](void* c) { static_cast<std::atomic<int>*>(c)->fetch_add(1); };
  GOMP_parallel(body, &calls, 2, 0);
  CHECK(calls == 2);
  {
    detail::SerialOpenMPScope serial; // inside: once, on this thread
    calls = 0;
    GOMP_parallel(body, &calls, 2, 0);
    CHECK(calls == 1);
  }
}
#endif

TEST_CASE("indefinite matrices are solver_errors") {
  // A = tridiag(-1, 2, -1) - I: symmetric, indefinite (the eigenvalues of tridiag(-1, 2, -1)
  // with n = 20 lie in (0.022, 3.98), so those of A in (-0.98, 2.98)).
  const int n = 20;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 - 1.0);
    if (i + 1 < n) {
      t.emplace_back(i, i + 1, -1.0);
      t.emplace_back(i + 1, i, -1.0);
    }
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  CHECK_THROWS_AS(EigenLDLT<double>{A}, solver_error);
#if defined(ANYDIM_HAS_SUITESPARSE)
  CHECK_THROWS_AS(CholmodLLT<double>{A}, solver_error);
  CHECK_THROWS_WITH_AS(CholmodLLT<double>{A}, doctest::Contains("not positive definite"), solver_error);
#endif
  // CG meets a direction with p.Ap <= 0.
  SparseConjugateGradient<double, IdentityPreconditioner<double>> cg;
  cg.compute(A);
  const DenseVector<double> b = test::random_vector<double>(n, 3);
  CHECK_THROWS_AS(cg.solve(b), solver_error);
  // Jacobi needs a positive diagonal.
  Eigen::SparseMatrix<double> B = A;
  B.coeffRef(4, 4) = -1.0;
  CHECK_THROWS_AS(JacobiPreconditioner<double>{B}, solver_error);
  // Non-symmetric and non-square input.
  Eigen::SparseMatrix<double> C = A;
  C.coeffRef(0, 1) = 5.0;
  CHECK_THROWS_AS(EigenLDLT<double>{C}, input_error);
  CHECK_THROWS_AS(SparseMatrixOperator<double>{Eigen::SparseMatrix<double>(3, 4)}, input_error);
}

TEST_CASE("CG reports non-convergence or throws when asked") {
  const Manufactured<2, double> m(32);
  ConjugateGradient<LatticePoisson<2>> cg(m.P, {}, CGOptions{1e-10, 5, false, false});
  DenseVector<double> x;
  const SolveReport r = cg.solve(m.b, x);
  CHECK(!r.converged);
  CHECK(r.iterations == 5);
  CHECK(r.relative_residual > 1e-10);
  cg.options().throw_on_failure = true;
  x.setZero();
  CHECK_THROWS_AS(cg.solve(m.b, x), solver_error);
}

#if defined(ANYDIM_HAS_SUITESPARSE)
TEST_CASE("SPQR: rank-deficient least squares gives the rank and a residual-minimising solution") {
  // 40 x 15 sparse matrix whose last 3 columns are combinations of others: rank 12.
  const int m = 40, n = 15, r = 12;
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd Ad = Eigen::MatrixXd::Zero(m, n);
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < m; ++i)
      if ((i * 7 + j * 3) % 5 < 2 || i == j) Ad(i, j) = u(g);
  Ad.col(12) = Ad.col(0) - 2.0 * Ad.col(3);
  Ad.col(13) = Ad.col(5);
  Ad.col(14) = 0.5 * Ad.col(7) + Ad.col(11);
  const Eigen::SparseMatrix<double> A = Ad.sparseView();
  const DenseVector<double> b = test::random_vector<double>(m, 5); // not in range(A)

  // Dense reference: the minimum-norm least-squares solution pinv(A) b.
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Ad);
  REQUIRE(cod.rank() == r);
  const DenseVector<double> xref = cod.solve(b);
  const double rref = (Ad * xref - b).norm();

  SpqrSolver<double> basic(A);
  CHECK(basic.rank() == r);
  const DenseVector<double> xb = basic.solve(b);
  CHECK(basic.report().rank == r);
  // Both minimise ||A x - b||: normal equations A^T (A x - b) = 0 up to round-off
  // (||A^T|| ||b|| * 1e-12: kappa of the rank-12 part is O(10), eps 2e-16).
  CHECK((Ad.transpose() * (Ad * xb - b)).norm() <= 1e-12 * Ad.norm() * b.norm());
  CHECK(std::abs((Ad * xb - b).norm() - rref) <= 1e-12 * b.norm());
  CHECK((xb.array() == 0.0).count() >= n - r); // basic: n - rank entries are zero

  SpqrSolver<double> minnorm(A, true);
  const DenseVector<double> xm = minnorm.solve(b);
  CHECK(std::abs((Ad * xm - b).norm() - rref) <= 1e-12 * b.norm());
  CHECK((xm - xref).norm() <= 1e-10 * xref.norm());
  CHECK(xm.norm() <= xb.norm() * (1 + 1e-12));
  CHECK(minnorm.report().relative_residual == doctest::Approx(rref / b.norm()).epsilon(1e-10));
}
#endif
