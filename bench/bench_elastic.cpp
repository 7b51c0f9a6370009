// Single-type elastic scenes sized like the components of thesis Table 6.1: a 200-edge rod, an
// umbrella-sized shell (64 x 48 cells: 3185 vertices, 6144 triangles; the umbrella has 3168 and
// 6144) and a 600-tet solid. Implicit Euler (eq. 4.2) with Newton, one step per frame at 24 frames/s
// of simulated time. Per frame: wall time, Newton iterations, share of the linear solves and of the
// assembly; CHOLMOD (supernodal LLT, factorising every Newton iteration), CHOLMOD with factorisation
// reuse (inexact Newton: CG preconditioned with the last factorisation, refactorising when that
// stalls), for the shell also reuse + Gauss-Newton hinge Hessians ("+gn": k grad theta grad theta^T
// instead of the eigen-projected hinge Hessian, HingeBending::set_gauss_newton), the sparsified
// preconditioner ("+sparse": CG on A preconditioned with a factorisation of A without the hinge
// wing-wing couplings, PSD-compensated; IntegratorOptions::sparsified_preconditioner) and
// Jacobi-preconditioned CG (the thesis's choice), each with its error against a
// converged reference run (CHOLMOD, Newton tolerance 1e-8) after the same frames, as max vertex
// distance / model size, and the number of numeric factorisations (of A, and of the sparsified P)
// per frame. The shell also runs reuse+gn at Newton tolerances 1e-4 and 1e-3 (time against error). The
// one-time sparsity pattern and symbolic analysis of the first step is reported as "setup s" and left out of
// s/frame (an animation pays it once). Target: the shell at <= 0.25 s per frame (the thesis: 7.27 s per frame
// for the umbrella on a 2.8 GHz CPU). --quick: 4 rod, 1 shell and 4 solid frames (default 24, 8, 24).
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "harness.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

using namespace anydim;

namespace {

struct RunStats {
  double per_frame = 0, newton_per_frame = 0, linear_share = 0, assembly_share = 0, error = 0;
  double factorizations_per_frame = 0, linear_iterations_per_frame = 0, sparsified_per_frame = 0;
  double setup = 0; // one-time sparsity pattern + symbolic analysis (first step), not in per_frame
  Eigen::VectorXd q;
};

template <class Parts, class Setup>
RunStats run(const ElasticScene& scene, IntegratorOptions opt, int frames, Setup&& setup,
             const Eigen::VectorXd* ref, bool gauss_newton = false) {
  auto model = build_model<Parts>(scene);
  if constexpr (Parts::shells) std::get<HingeBending>(model.terms()).set_gauss_newton(gauss_newton);
  ImplicitEuler<decltype(model)> sim(model, opt);
  setup(sim);
  RunStats s;
  long its = 0, facs = 0, lits = 0, sfacs = 0;
  double lin = 0, asmb = 0;
  const double total = time_call([&] {
    for (int f = 0; f < frames; ++f) {
      StepReport r;
      try {
        r = sim.step();
      } catch (const step_error& e) { // reported, not fatal: the row shows the frames that ran
        std::printf("step failed at frame %d: %s\n", f, e.what());
        frames = f + 1;
        break;
      }
      its += r.newton.iterations;
      facs += r.newton.factorizations;
      sfacs += r.newton.sparsified_factorizations;
      lits += r.newton.linear_iterations;
      lin += r.newton.linear_seconds;
      asmb += r.newton.assembly_seconds;
    }
  });
  if (sim.timer().has("pattern + symbolic")) s.setup = sim.timer().at("pattern + symbolic").seconds;
  s.per_frame = (total - s.setup) / frames;
  s.newton_per_frame = static_cast<double>(its) / frames;
  s.factorizations_per_frame = static_cast<double>(facs) / frames;
  s.linear_iterations_per_frame = static_cast<double>(lits) / frames;
  s.sparsified_per_frame = static_cast<double>(sfacs) / frames;
  s.linear_share = lin / (total - s.setup);
  s.assembly_share = asmb / (total - s.setup);
  s.q = sim.dofs().head(3 * model.layout().vertices);
  if (ref) {
    double e = 0;
    for (int v = 0; v < model.layout().vertices; ++v)
      e = std::max(e, (s.q.segment<3>(3 * v) - ref->segment<3>(3 * v)).norm());
    s.error = e / sim.model_size();
  }
  return s;
}

template <class Parts, class Setup>
void scene_rows(const std::string& name, const ElasticScene& scene, IntegratorOptions opt, int frames,
                Setup&& setup, bench::Results& res, bench::Table& table) {
  IntegratorOptions ro = opt;
  ro.newton_tolerance = 1e-8;
  ro.max_newton_iterations = 200;
  ro.linear_solver = LinearSolverKind::cholmod;
  ro.sparsified_preconditioner = false;
  const RunStats ref = run<Parts>(scene, ro, frames, setup, nullptr);
  double base = 0;
  const std::string direct = has_cholmod ? "cholmod" : "ldlt";
  // variant: 0 direct; 1 direct + reuse; 2 direct + reuse + Gauss-Newton hinge Hessians (shells
  // only); 3 CG; shells only: 4 sparsified preconditioner + gn, 5 sparsified + reuse + gn (variants
  // 0-2 factorise A itself: sparsified_preconditioner off, the default). Then, for shells, variant
  // 2 at looser Newton tolerances (time against error).
  auto row = [&](int variant, double tolerance) {
    IntegratorOptions o = opt;
    o.newton_tolerance = tolerance;
    o.linear_solver = variant == 3 ? LinearSolverKind::cg : LinearSolverKind::cholmod;
    o.reuse_factorization = variant == 1 || variant == 2 || variant == 5;
    o.sparsified_preconditioner = variant >= 4;
    const bool gn = variant == 2 || variant >= 4;
    const RunStats s = run<Parts>(scene, o, frames, setup, &ref.q, gn);
    std::string solver = variant == 0   ? direct
                         : variant == 1 ? direct + "+reuse"
                         : variant == 2 ? direct + "+reuse+gn"
                         : variant == 3 ? "cg"
                         : variant == 4 ? direct + "+sparse+gn"
                                        : direct + "+sparse+reuse+gn";
    if (variant == 0 && tolerance == opt.newton_tolerance) base = s.per_frame;
    const std::string tol = bench::fmt(tolerance, "%.0e");
    const std::string key = name + "_" + solver + (tolerance == opt.newton_tolerance ? "" : "_tol" + tol);
    res.set(key + "_s_per_frame", s.per_frame);
    res.set(key + "_frames_per_s", 1.0 / s.per_frame);
    res.set(key + "_setup_s", s.setup);
    res.set(key + "_newton_tolerance", tolerance);
    res.set(key + "_newton_per_frame", s.newton_per_frame);
    res.set(key + "_linear_share", s.linear_share);
    res.set(key + "_factorizations_per_frame", s.factorizations_per_frame);
    res.set(key + "_sparsified_factorizations_per_frame", s.sparsified_per_frame);
    res.set(key + "_linear_iterations_per_frame", s.linear_iterations_per_frame);
    res.set(key + "_assembly_share", s.assembly_share);
    res.set(key + "_rel_error_vs_reference", s.error);
    res.set(key + "_time_ratio_vs_direct", s.per_frame / base);
    table.row({name, solver, tol, bench::fmt(s.per_frame, "%.4f"), bench::fmt(1.0 / s.per_frame, "%.2f"),
               bench::fmt(s.setup, "%.3f"), bench::fmt(s.per_frame / base, "%.2f"),
               bench::fmt(s.newton_per_frame, "%.1f"), bench::fmt(s.factorizations_per_frame, "%.1f"),
               bench::fmt(s.sparsified_per_frame, "%.1f"), bench::fmt(s.linear_iterations_per_frame, "%.0f"),
               bench::fmt(100 * s.linear_share, "%.0f%%"), bench::fmt(100 * s.assembly_share, "%.0f%%"),
               bench::fmt(s.error, "%.2e")});
  };
  for (int variant = 0; variant < 6; ++variant)
    if ((variant != 2 && variant < 4) || Parts::shells) row(variant, opt.newton_tolerance);
  if constexpr (Parts::shells)
    for (double tolerance : {1e-4, 1e-3})
      row(2, tolerance);
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_elastic");
  bench::Results res(args);
  bench::Table table({"scene", "solver", "Newton tol", "s/frame", "frames/s", "setup s", "x direct",
                      "Newton/frame", "factor/frame", "sparse factor/frame", "lin its/frame", "linear",
                      "assembly", "err vs ref"});
  IntegratorOptions opt;
  opt.dt = 1.0 / 24.0;
  opt.newton_tolerance = 1e-5;
  opt.mass_damping = 0.5;
  {
    // 200-edge rod clamped at one end, swinging down under gravity
    SimplicialComplex c = make_polyline_rod([] {
      std::vector<Vec3> p;
      for (int k = 0; k <= 200; ++k)
        p.emplace_back(k / 200.0, 0.0, 0.0);
      return p;
    }());
    ElasticScene s = scene_from_mesh(c);
    s.rod_materials[0].young = 1e7;
    s.rod_materials[0].cross_section = {0.005, 0.005};
    scene_rows<RodParts>(
        "rod200", s, opt, args.quick ? 4 : 24,
        [](auto& sim) {
          sim.pin_vertex(0);
          sim.pin_vertex(1);
          sim.pin_angle(0);
        },
        res, table);
  }
  {
    // umbrella-sized shell (3185 vertices, 6144 triangles) hanging from two corners
    SimplicialComplex c = make_rectangle_shell(1.0, 0.75, 64, 48);
    ElasticScene s = scene_from_mesh(c);
    s.shell_materials[0] = ShellMaterial{1e7, 0.3, 1e-3, 500.0, 1.0};
    scene_rows<ShellParts>(
        "shell6144", s, opt, args.quick ? 1 : 8,
        [](auto& sim) {
          sim.pin_vertex(0);
          sim.pin_vertex(64);
        },
        res, table);
  }
  {
    // 600-tet block falling onto the ground
    SimplicialComplex c = make_box_solid(Vec3(-0.1, -0.1, 0.05), Vec3(0.1, 0.1, 0.21), {5, 5, 4});
    ElasticScene s = scene_from_mesh(c);
    s.solid_materials[0] = SolidMaterial{5e4, 0.3, 500.0};
    IntegratorOptions o = opt;
    o.ground = GroundPlane{};
    scene_rows<SolidParts>(
        "solid600", s, o, args.quick ? 4 : 24, [](auto&) {}, res, table);
  }
  table.print();
  const std::string d = has_cholmod ? "cholmod" : "ldlt";
  const double old_best =
      std::min({res.get("shell6144_" + d + "_s_per_frame"), res.get("shell6144_" + d + "+reuse_s_per_frame"),
                res.get("shell6144_" + d + "+reuse+gn_s_per_frame")});
  const double shell = std::min({old_best, res.get("shell6144_" + d + "+sparse+gn_s_per_frame"),
                                 res.get("shell6144_" + d + "+sparse+reuse+gn_s_per_frame")});
  std::printf("umbrella-sized shell, Newton tolerance 1e-5: %.3f s per frame (target 0.25 s; thesis 7.27 s): "
              "%s; best "
              "with A's own factorisation %.3f s (its time / the best time: %.2f in this run)\n",
              shell, shell <= 0.25 ? "met" : "missed", old_best, old_best / shell);
  for (const char* tol : {"1e-04", "1e-03"}) {
    const std::string key = "shell6144_" + d + "+reuse+gn_tol" + tol;
    const double t = res.get(key + "_s_per_frame");
    std::printf("umbrella-sized shell, Newton tolerance %s: %.3f s per frame, error vs converged reference "
                "%.1e of the model size: %s\n",
                tol, t, res.get(key + "_rel_error_vs_reference"), t <= 0.25 ? "met" : "missed");
  }
  res.set("shell_s_per_frame_tol1e-5", shell);
  res.set("shell_target_s_per_frame", 0.25);
  res.set("shell_thesis_s_per_frame", 7.27);
  res.set("shell_speedup_vs_thesis", 7.27 / shell);
  res.write();
  return 0;
}
