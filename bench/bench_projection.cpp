// Cut-cell pressure projection solve (thesis §9.2, eq. 9.9-9.10): MultigridPCG (solver/mgpcg.hpp,
// the smoke solver's choice) against Eigen's ConjugateGradient preconditioned by IncompleteCholesky
// (the baseline of every ratio), on the SAME LatticePoisson matrix and right-hand side, to the same
// relative residual ||b - A x|| / ||b|| = 1e-8.
//
// Scenes (3D, unit box of n^3 cells, top wall open so the matrix is definite for IC): "empty" and
// "sphere" (radius 0.25 off-centre: cut cells with fractions down to the 1e-3 floor). The right-hand
// side is the cut-cell flux sum of a random face velocity (a hard, all-frequency case). Columns:
// setup (hierarchy / factorization), solve, iterations, achieved relative residual and the max
// cut-cell divergence |r_i| / h after the solve -- time and error side by side.
// Sizes: 64^3 and 128^3 (--quick: 32^3 and 64^3).
#include <anydim/core/timer.hpp>
#include <anydim/fluid/projection.hpp>
#include <anydim/grid/level_set_shapes.hpp>

#include "harness.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <random>

using namespace anydim;

namespace {

struct Run {
  double setup = 0, solve = 0, residual = 0, divergence = 0;
  int iterations = 0;
};

double relative_residual(const LatticePoisson<3>& A, const DenseVector<double>& x,
                         const DenseVector<double>& b, double h, double& max_div) {
  DenseVector<double> ax;
  A.apply(x, ax);
  const DenseVector<double> r = b - ax;
  max_div = r.cwiseAbs().maxCoeff() / h; // F_i(u_new) = -r_i: flux sum per unit volume
  return r.norm() / b.norm();
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_projection");
  bench::Results res(args);
  const double tol = 1e-8;
  const std::vector<int> sizes = args.quick ? std::vector<int>{32, 64} : std::vector<int>{64, 128};
  bench::Table table({"scene", "n", "unknowns", "solver", "setup s", "solve s", "iters", "rel. residual",
                      "max |div|", "solve ratio", "total ratio"});
  for (int n : sizes)
    for (const std::string scene : {"empty", "sphere"}) {
      const Lattice<3> lat({n, n, n}, 1.0 / n);
      std::unique_ptr<NodeLevelSet<3>> ls;
      std::unique_ptr<CutCellGeometry<3>> g;
      if (scene == "sphere") {
        ls = std::make_unique<NodeLevelSet<3>>(
            NodeLevelSet<3>::sample(lat, Sphere<3>(Vec3(0.47, 0.52, 0.45), 0.25)));
        g = std::make_unique<CutCellGeometry<3>>(*ls);
      } else {
        g = std::make_unique<CutCellGeometry<3>>(lat);
      }
      auto walls = ExteriorBoundary<3>::closed_box();
      walls.set(2, 1, WallType::open);
      CutCellProjectionOptions po;
      po.solver.tolerance = tol;
      po.solver.max_iterations = 1000;
      const CutCellProjection<3> P(*g, walls, {}, po);
      const LatticePoisson<3>& A = P.problem();
      // right-hand side: -F(u) of a random face velocity (closed walls zeroed)
      FaceField<3> u(lat);
      std::mt19937 rng(1);
      std::uniform_real_distribution<double> U(-1, 1);
      for (int c = 0; c < 3; ++c)
        u[c].for_each([&](const IVec<3>& i) { u[c](i) = U(rng); });
      P.apply_face_conditions(u);
      const auto F = P.flux_sums(u);
      DenseVector<double> b = DenseVector<double>::Zero(A.size());
      F[0].for_each([&](const IVec<3>& i) {
        const auto o = A.offset(i);
        if (A.active_mask()[static_cast<std::size_t>(o)]) b[o] = -F[0](i);
      });
      const double h = lat.h();

      // MultigridPCG
      Run mg;
      {
        std::unique_ptr<MultigridPCG<3>> solver;
        mg.setup = time_call([&] { solver = std::make_unique<MultigridPCG<3>>(A, po.solver); });
        DenseVector<double> x;
        SolveReport rep;
        mg.solve = time_call([&] {
          x = DenseVector<double>::Zero(A.size());
          rep = solver->solve(b, x);
        });
        mg.iterations = rep.iterations;
        mg.residual = relative_residual(A, x, b, h, mg.divergence);
      }
      // Eigen CG + IncompleteCholesky on the active unknowns
      Run ic;
      {
        const Eigen::SparseMatrix<double> M = A.to_sparse();
        const DenseVector<double> bc = A.gather(b);
        Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                                 Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>
            cg;
        cg.setTolerance(tol);
        cg.setMaxIterations(20000);
        ic.setup = time_call([&] { cg.compute(M); });
        DenseVector<double> xc;
        ic.solve = time_call([&] { xc = cg.solve(bc); });
        ic.iterations = static_cast<int>(cg.iterations());
        ic.residual = relative_residual(A, A.scatter(xc), b, h, ic.divergence);
      }
      const double solve_ratio = ic.solve / mg.solve,
                   total_ratio = (ic.setup + ic.solve) / (mg.setup + mg.solve);
      const std::string key = scene + "_" + std::to_string(n);
      const auto unknowns = P.active_cells();
      table.row({scene, std::to_string(n), std::to_string(unknowns), "MGPCG", bench::fmt(mg.setup),
                 bench::fmt(mg.solve), std::to_string(mg.iterations), bench::fmt(mg.residual, "%.2e"),
                 bench::fmt(mg.divergence, "%.2e"), bench::fmt(solve_ratio, "%.1fx"),
                 bench::fmt(total_ratio, "%.1fx")});
      table.row({"", "", "", "Eigen CG+IC", bench::fmt(ic.setup), bench::fmt(ic.solve),
                 std::to_string(ic.iterations), bench::fmt(ic.residual, "%.2e"),
                 bench::fmt(ic.divergence, "%.2e"), "1 (base)", "1 (base)"});
      res.set(key + "_unknowns", static_cast<double>(unknowns));
      res.set(key + "_mgpcg_setup_s", mg.setup);
      res.set(key + "_mgpcg_solve_s", mg.solve);
      res.set(key + "_mgpcg_iterations", mg.iterations);
      res.set(key + "_mgpcg_residual", mg.residual);
      res.set(key + "_mgpcg_max_divergence", mg.divergence);
      res.set(key + "_iccg_setup_s", ic.setup);
      res.set(key + "_iccg_solve_s", ic.solve);
      res.set(key + "_iccg_iterations", ic.iterations);
      res.set(key + "_iccg_residual", ic.residual);
      res.set(key + "_iccg_max_divergence", ic.divergence);
      res.set(key + "_solve_ratio", solve_ratio);
      res.set(key + "_total_ratio", total_ratio);
      std::fflush(stdout);
    }
  std::printf("pressure projection solve, tolerance %.0e (relative residual), ratio = Eigen CG+IC time / "
              "MGPCG time\n",
              tol);
  table.print();
  res.write();
  return 0;
}
