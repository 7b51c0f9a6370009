// Cell-centred Poisson solves to 1e-6 relative residual (issue 3): MultigridPCG against Eigen's
// ConjugateGradient with IncompleteCholesky and with Jacobi, and the CHOLMOD direct solve, on an
// n^3 closed box with one open side (p = 0 beyond the top wall), empty and with a solid sphere of
// cut-cell face fractions. Prints iterations, seconds (set-up and solve), the ratio to MGPCG,
// memory of the operator + preconditioner / factor, and the error against the reference solution
// (CHOLMOD where it is affordable, n <= 64; otherwise MGPCG at 1e-12 relative residual).
// Sizes: 64^3 and 128^3 (default), 32^3 and 64^3 (--quick), 256^3 added with --full (--only-256:
// that case alone; its baseline is Eigen CG + Jacobi, IC's factorisation being prohibitive there).
// MGPCG runs in double, and in mixed precision (MultigridPrecision::single: float V-cycle).
// MGPCG runs with every thread TBB gives it and with one thread (the Eigen baselines are serial).
#include <anydim/solver.hpp>

#include "../tests/solver/solver_test_util.hpp"
#include "harness.hpp"

#include <chrono>
#include <ctime>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#if defined(ANYDIM_HAS_TBB)
#include <tbb/global_control.h>
#include <tbb/info.h>
#endif

using namespace anydim;

namespace {

std::size_t sparse_bytes(const Eigen::SparseMatrix<double>& A) {
  return static_cast<std::size_t>(A.nonZeros()) * (sizeof(double) + sizeof(int)) +
         static_cast<std::size_t>(A.outerSize() + 1) * sizeof(int);
}

struct Row {
  std::string method;
  int iterations = 0;
  double setup = 0, solve = 0, cpu = 0, residual = 0, error = 0; // cpu: process CPU seconds, setup + solve
  std::size_t bytes = 0;
  bool ok = true;
};

/// Best-of-reps wall seconds of f, and the process CPU seconds of that best run (all threads).
/// The machines are shared: CPU time is the steadier measure for the serial runs.
struct Timing {
  double wall = 0, cpu = 0;
};
Timing timed(int reps, const std::function<void()>& f) {
  Timing best{std::numeric_limits<double>::infinity(), 0};
  for (int r = 0; r < reps; ++r) {
    const std::clock_t c0 = std::clock();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double c = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (w < best.wall) best = {w, c};
  }
  return best;
}

int threads_available() {
#if defined(ANYDIM_HAS_TBB)
  return static_cast<int>(tbb::info::default_concurrency());
#else
  return 1;
#endif
}

/// MGPCG set-up + solve with `threads` threads; best of reps.
template <class T>
Row run_mgpcg(const LatticePoisson<3, T>& P, const DenseVector<T>& b, int threads, int reps,
              const DenseVector<double>& xref, double tol,
              MultigridPrecision precision = MultigridPrecision::working) {
#if defined(ANYDIM_HAS_TBB)
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
#endif
  Row r;
  r.method = std::string("MGPCG ") +
             (std::is_same_v<T, float>
                  ? "float (tol 1e-5)"
                  : (precision == MultigridPrecision::single ? "mixed (float V-cycle)" : "double")) +
             " " + std::to_string(threads) + "T";
  MultigridOptions o;
  o.tolerance = tol;
  o.precision = precision;
  std::unique_ptr<MultigridPCG<3, T>> mg;
  const Timing ts = timed(reps, [&] { mg = std::make_unique<MultigridPCG<3, T>>(P, o); });
  DenseVector<T> x;
  SolveReport rep;
  const Timing tv = timed(reps, [&] {
    x.setZero(P.size());
    rep = mg->solve(b, x);
  });
  r.setup = ts.wall;
  r.solve = tv.wall;
  r.cpu = ts.cpu + tv.cpu;
  r.iterations = rep.iterations;
  r.residual = rep.relative_residual;
  r.ok = rep.converged;
  r.bytes =
      mg->memory_bytes() + 4 * static_cast<std::size_t>(P.size()) * sizeof(T); // + CG vectors r, z, p, q
  const DenseVector<double> xa = P.gather(x).template cast<double>();
  r.error = (xa - xref).norm() / xref.norm();
  return r;
}

template <class Precond>
Row run_eigen_cg(const std::string& name, const Eigen::SparseMatrix<double>& A, const DenseVector<double>& b,
                 const DenseVector<double>& xref, double tol, std::size_t precond_bytes_per_nnz_of_L) {
  Row r;
  r.method = name;
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper, Precond> cg;
  cg.setTolerance(tol);
  cg.setMaxIterations(100000);
  const Timing ts = timed(1, [&] { cg.compute(A); });
  DenseVector<double> x;
  const Timing tv = timed(1, [&] { x = cg.solve(b); });
  r.setup = ts.wall;
  r.solve = tv.wall;
  r.cpu = ts.cpu + tv.cpu;
  r.iterations = static_cast<int>(cg.iterations());
  r.residual = (b - A * x).norm() / b.norm();
  r.ok = cg.info() == Eigen::Success;
  r.error = (x - xref).norm() / xref.norm();
  r.bytes = sparse_bytes(A) + 4 * static_cast<std::size_t>(A.rows()) * sizeof(double);
  if constexpr (std::is_same_v<Precond, Eigen::IncompleteCholesky<double>>) {
    (void)precond_bytes_per_nnz_of_L;
    const auto& L = cg.preconditioner().matrixL();
    r.bytes +=
        static_cast<std::size_t>(L.nonZeros()) * (sizeof(double) + sizeof(int)) +
        static_cast<std::size_t>(A.rows()) * (sizeof(double) + 2 * sizeof(int)); // L, scaling, permutation
  } else {
    r.bytes += static_cast<std::size_t>(A.rows()) * sizeof(double);
  }
  return r;
}

void case_run(bench::Args& args, bench::Results& res, int n, bool sphere) {
  const std::string name = std::string(sphere ? "sphere" : "box") + "_" + std::to_string(n);
  std::printf("\n== %d^3 cell-centred Poisson, %s, open top wall ==\n", n,
              sphere ? "cut-cell sphere" : "empty box");
  LatticePoisson<3> P;
  if (sphere) {
    P = test::cut_cell_sphere<3, double>(n, true);
  } else {
    P = LatticePoisson<3>::cells(Lattice<3>({n, n, n}, 1.0 / n));
    P.add_dirichlet_wall(2, 1, static_cast<double>(n) * n);
  }
  DenseVector<double> b = test::random_vector<double>(P.size(), 42);
  test::mask(P, b);
  const double tol = 1e-6;
  const Eigen::SparseMatrix<double> A = P.to_sparse();
  const DenseVector<double> bc = P.gather(b);
  const auto comp = P.components();
  std::printf("unknowns %lld, floating components %d\n", static_cast<long long>(A.rows()),
              comp.floating_count());

  std::vector<Row> rows;
  // Reference: CHOLMOD where affordable, else a 1e-12 MGPCG solve.
  DenseVector<double> xref;
  std::string ref_name;
#if defined(ANYDIM_HAS_SUITESPARSE)
  // CHOLMOD with Debian's reference BLAS: 64^3 takes minutes (skipped with --quick), 128^3 would
  // need a factor of several GB and hours.
  if (n <= 32 || (n <= 64 && !args.quick)) {
    Row r;
    r.method = "CHOLMOD supernodal";
    std::unique_ptr<CholmodLLT<double>> llt;
    const Timing ts = timed(1, [&] { llt = std::make_unique<CholmodLLT<double>>(A); });
    const Timing tv = timed(1, [&] { xref = llt->solve(bc); });
    r.setup = ts.wall;
    r.solve = tv.wall;
    r.cpu = ts.cpu + tv.cpu;
    r.residual = llt->report().relative_residual;
    r.bytes = sparse_bytes(A) + static_cast<std::size_t>(llt->factor_nonzeros()) * sizeof(double);
    r.error = 0;
    rows.push_back(r);
    ref_name = "CHOLMOD";
  }
#endif
  if (xref.size() == 0) {
    MultigridOptions o;
    o.tolerance = 1e-12;
    MultigridPCG<3> mg(P, o);
    DenseVector<double> x;
    mg.solve(b, x);
    xref = P.gather(x);
    ref_name = "MGPCG 1e-12";
  }
  const int reps = std::max(1, std::min(args.reps, n >= 128 ? 2 : args.reps));
  const int nt = threads_available();
  rows.insert(rows.begin(), run_mgpcg<double>(P, b, nt, reps, xref, tol));
  if (nt > 1) rows.insert(rows.begin() + 1, run_mgpcg<double>(P, b, 1, reps, xref, tol));
  rows.push_back(run_mgpcg<double>(P, b, nt, reps, xref, tol, MultigridPrecision::single));
  {
    LatticePoisson<3, float> Pf(P.extent());
    for (int a = 0; a < 3; ++a)
      for (std::size_t u = 0; u < P.weights(a).size(); ++u)
        Pf.weights(a)[u] = static_cast<float>(P.weights(a)[u]);
    for (std::size_t u = 0; u < P.diagonal_terms().size(); ++u)
      Pf.diagonal_terms()[u] = static_cast<float>(P.diagonal_terms()[u]);
    Pf.active_mask() = P.active_mask();
    // float: 1e-6 is at float's round-off floor for the residual of these problems; use 1e-5.
    rows.push_back(run_mgpcg<float>(Pf, b.cast<float>(), nt, reps, xref, 1e-5));
  }
  if (n < 256) {
    rows.push_back(run_eigen_cg<Eigen::IncompleteCholesky<double>>("Eigen CG + IncompleteCholesky", A, bc,
                                                                   xref, tol, 0));
    rows.push_back(
        run_eigen_cg<Eigen::DiagonalPreconditioner<double>>("Eigen CG + Jacobi", A, bc, xref, tol, 0));
  } else { // 256^3: Jacobi only (IC at 128^3 already costs minutes; its factor at 256^3 would dominate)
    rows.push_back(
        run_eigen_cg<Eigen::DiagonalPreconditioner<double>>("Eigen CG + Jacobi", A, bc, xref, tol, 0));
  }

  // Ratios against MGPCG double on one thread (the baselines are serial): wall and CPU time.
  const Row& mg1 = rows[nt > 1 ? 1 : 0];
  const double base = mg1.setup + mg1.solve, base_cpu = mg1.cpu;
  bench::Table t({"method", "iters", "setup s", "solve s", "total s", "x MGPCG-1T", "cpu s", "cpu x",
                  "rel.res", "memory MB", "rel.err vs " + ref_name});
  for (const Row& r : rows) {
    const double tot = r.setup + r.solve;
    t.row({r.method + (r.ok ? "" : " (NOT CONVERGED)"), std::to_string(r.iterations),
           bench::fmt(r.setup, "%.3f"), bench::fmt(r.solve, "%.3f"), bench::fmt(tot, "%.3f"),
           bench::fmt(tot / base, "%.2f"), bench::fmt(r.cpu, "%.3f"), bench::fmt(r.cpu / base_cpu, "%.2f"),
           bench::fmt(r.residual, "%.2e"), bench::fmt(r.bytes / 1048576.0, "%.1f"),
           bench::fmt(r.error, "%.2e")});
    std::string key = name + "_";
    for (char c : r.method)
      key += (std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_');
    res.set(key + "_iterations", r.iterations);
    res.set(key + "_setup_s", r.setup);
    res.set(key + "_solve_s", r.solve);
    res.set(key + "_total_s", tot);
    res.set(key + "_ratio_vs_mgpcg_1t", tot / base);
    res.set(key + "_cpu_s", r.cpu);
    res.set(key + "_cpu_ratio_vs_mgpcg_1t", r.cpu / base_cpu);
    res.set(key + "_relative_residual", r.residual);
    res.set(key + "_memory_bytes", static_cast<double>(r.bytes));
    res.set(key + "_relative_error", r.error);
    res.set(key + "_converged", r.ok ? 1.0 : 0.0);
  }
  t.print();
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_poisson");
  bench::Results res(args);
  std::printf("threads available to MGPCG: %d\n", threads_available());
  std::vector<int> sizes = args.quick ? std::vector<int>{32, 64} : std::vector<int>{64, 128};
  if (args.has("--full")) sizes.push_back(256);
  if (args.has("--only-256")) sizes = {256}; // the 256^3 case alone (minutes: Eigen CG + Jacobi)
  for (int n : sizes)
    for (bool sphere : {false, true})
      case_run(args, res, n, sphere);
  res.write();
  return 0;
}
