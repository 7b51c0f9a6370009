// Per-stage cost of a full 3D smoke step (thesis Algorithm 1; Tables 13.1-13.2: pressure projection,
// psi construction, particle advection, total) on an n^3 box with a sphere obstacle: upward inflow
// through the bottom wall (unit speed), open top, a buoyant smoke source and a particle emitter just
// below the sphere: direct trilinear particle advection (the baseline of every ratio) against
// Curl-Flow (N = 2, built each step from the projected cut-cell fluxes; exact walls only) and
// Curl-Flow with the exact sphere boundary (additive ramp to the solid potentials of eq. 12.11 on
// the original icosphere mesh) on the SAME simulation (particles are passive: all runs see
// identical velocities).
//
// Error / quality columns beside the times: the max cut-cell divergence after the projection
// (eq. 9.10) and the particles halted at the solid (§13.3's boundary-fidelity measure: fewer is
// better) under the halt policy.
// Size: 128^3 (--quick: 64^3); `--steps K` measured steps after 4 warm-up steps (default 3).
#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>

#include <anydim/fluid/solid_curlflow_interpolation.hpp>
#include <anydim/mesh/generate.hpp>

#include "harness.hpp"
#include "plume_sphere.hpp"

#include <cstdlib>

using namespace anydim;

namespace {

SmokeConfig<3> config(int n) {
  SmokeConfig<3> cfg{Lattice<3>({n, n, n}, 1.0 / n)};
  cfg.walls.set(2, 0, WallType::inflow); // upward inflow at the bottom, open top: flow past the sphere
  cfg.wall_velocity[2][0] = 1.0;
  cfg.walls.set(2, 1, WallType::open);
  cfg.buoyancy.alpha = 0.1;
  cfg.buoyancy.beta = 1.0;
  const Vec3 lo(0.4, 0.4, 0.28), hi(0.6, 0.6, 0.36); // just below the sphere (bottom at z = 0.37)
  cfg.sources.push_back({lo, hi, 1.0, 1.0, {}});
  cfg.emitters.emplace_back(lo, hi, 4.0e4 * n, 5); // 4e4 n particles per unit time
  return cfg;
}

struct Outcome {
  StageTimer timer;
  long steps = 0;
  double max_div = 0.0;
  std::int64_t halted = 0, collisions = 0, particles = 0;
  double total = 0.0;
};

/// Runs one simulation per builder, step-interleaved (step k of every run before step k + 1 of
/// any), so machine noise hits all runs alike and the per-stage ratios stay meaningful on a busy
/// machine (the stages the runs share -- sources, forces, projection, advection -- then measure
/// ~1.0, which is the check that the comparison is fair).
template <class AfterWarmup, class... B>
std::vector<Outcome> run_interleaved(int n, int warmup, int steps, AfterWarmup&& after_warmup,
                                     B&... builders) {
  std::vector<SmokeSolver<3>> sim;
  for (std::size_t k = 0; k < sizeof...(B); ++k)
    sim.emplace_back(config(n), Sphere<3>(Vec3(0.5, 0.5, 0.55), 0.18));
  const double dt =
      1.0 / 64; // the same physical time at every n (one 64^3 cell per step at the inflow speed)
  std::vector<Outcome> o(sizeof...(B));
  auto step_all = [&](bool measure) {
    std::size_t k = 0;
    ((measure
          ? (void)(o[k].max_div = std::max(o[k].max_div, sim[k].step(dt, builders).projection.max_divergence))
          : (void)sim[k].step(dt, builders),
      ++k),
     ...);
  };
  for (int k = 0; k < warmup; ++k)
    step_all(false);
  after_warmup();
  std::vector<CollisionCounters> before;
  for (auto& s : sim) {
    before.push_back(s.collisions());
    s.timer().clear();
  }
  for (int k = 0; k < steps; ++k)
    step_all(true);
  for (std::size_t k = 0; k < sim.size(); ++k) {
    o[k].timer = sim[k].timer();
    o[k].steps = steps;
    o[k].halted = sim[k].collisions().halted - before[k].halted;
    o[k].collisions = sim[k].collisions().collisions - before[k].collisions;
    o[k].particles = static_cast<std::int64_t>(sim[k].particles().size());
    o[k].total = o[k].timer.total() / steps;
  }
  return o;
}

double per_step(const Outcome& o, const std::string& stage) {
  return o.timer.has(stage) ? o.timer.at(stage).seconds / o.steps : 0.0;
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_smoke_step");
  bench::Results res(args);
  const int n = args.quick ? 64 : 128;
  int steps = 3;
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--steps") steps = std::max(1, std::atoi(args.rest[i + 1].c_str()));
  const int warmup = 4;
  std::printf("3D smoke step, %d^3 cells, sphere obstacle, %d warm-up + %d measured steps\n", n, warmup,
              steps);

  const Lattice<3> lat({n, n, n}, 1.0 / n);
  DirectInterpolation direct;
  CurlFlowInterpolation<3, 2> curl(lat, config(n).walls);
  SolidCurlFlowInterpolation<3, 2> exact(lat, config(n).walls, bench::plume_sphere_surface());
  StageTimer warm[2]; // the potential solvers' timers after the warm-up (their first step builds)
  const auto out = run_interleaved(
      n, warmup, steps,
      [&] {
        warm[0] = curl.potential().timer();
        warm[1] = exact.base().potential().timer();
      },
      direct, curl, exact);
  const std::vector<std::string> names = {"direct", "Curl-Flow (walls)", "Curl-Flow (exact sphere)"};
  const std::vector<std::string> keys = {"direct", "curlflow", "curlflow_exact"};

  std::vector<std::string> head = {"stage"};
  for (std::size_t r = 0; r < out.size(); ++r) {
    head.push_back(names[r] + " s/step");
    if (r > 0) head.push_back("x direct");
  }
  bench::Table t(head);
  const std::vector<std::string> stages = {
      "sources",           "forces",           "projection",         "extrapolation",
      "psi construction",  "solid potentials", "particle advection", "scalar advection",
      "velocity advection"};
  for (const auto& st : stages) {
    std::vector<std::string> row = {st};
    const double a = per_step(out[0], st);
    std::string key = st;
    for (auto& c : key)
      if (c == ' ') c = '_';
    for (std::size_t r = 0; r < out.size(); ++r) {
      const double b = per_step(out[r], st);
      row.push_back(bench::fmt(b));
      if (r > 0) row.push_back(a > 0 ? bench::fmt(b / a, "%.2f") : "-");
      res.set(key + "_" + keys[r] + "_s", b);
    }
    t.row(row);
  }
  std::vector<std::string> tot = {"total"};
  for (std::size_t r = 0; r < out.size(); ++r) {
    tot.push_back(bench::fmt(out[r].total));
    if (r > 0) tot.push_back(bench::fmt(out[r].total / out[0].total, "%.2f"));
    res.set("total_" + keys[r] + "_s", out[r].total);
    if (r > 0) res.set("total_ratio_" + keys[r], out[r].total / out[0].total);
  }
  t.row(tot);
  t.print();
  bench::Table q({"run", "particles", "collisions", "halted at solid", "max |div| after projection",
                  "projection iterations / step"});
  for (std::size_t r = 0; r < out.size(); ++r) {
    const Outcome& o = out[r];
    const double its =
        static_cast<double>(o.timer.at("projection").iterations) / static_cast<double>(o.steps);
    q.row({names[r], std::to_string(o.particles), std::to_string(o.collisions), std::to_string(o.halted),
           bench::fmt(o.max_div, "%.2e"), bench::fmt(its, "%.1f")});
    res.set("collisions_" + keys[r], static_cast<double>(o.collisions));
    res.set("halted_" + keys[r], static_cast<double>(o.halted));
    res.set("particles_" + keys[r], static_cast<double>(o.particles));
    res.set("max_divergence_" + keys[r], o.max_div);
    res.set("projection_iterations_per_step_" + keys[r], its);
  }
  q.print();
  // §13.3's boundary-fidelity figure: particles halted at the solid, direct per exact-boundary
  // Curl-Flow (Curl-Flow counted as 1 when 0, as in examples/obstacle_scenes.hpp)
  res.set("halted_ratio_direct_over_curlflow_exact",
          static_cast<double>(out[0].halted) / static_cast<double>(std::max<std::int64_t>(1, out[2].halted)));
  // What "psi construction" is made of: the potential solver's own stages over the measured steps
  // (the gauge warm-started from the previous step), and the rest of the stage (W u, the copy into
  // ghosted storage, the finiteness scan, ghost extrapolation).
  bench::Table ps({"run", "check s", "sweep s", "boundary fix s", "gauge s", "gauge its",
                   "psi construction s", "rest s"});
  const PotentialSolver<3>* solvers[] = {&curl.potential(), &exact.base().potential()};
  for (std::size_t r = 1; r < out.size(); ++r) {
    const StageTimer& pt = solvers[r - 1]->timer();
    const StageTimer& w = warm[r - 1];
    auto delta = [&](const char* st, auto field) {
      if (!pt.has(st)) return 0.0;
      return static_cast<double>(pt.at(st).*field) - (w.has(st) ? static_cast<double>(w.at(st).*field) : 0.0);
    };
    auto mean = [&](const char* st) { return delta(st, &StageTimer::Entry::seconds) / steps; };
    const double gi = delta("gauge", &StageTimer::Entry::iterations) / steps;
    const double sum = mean("check") + mean("sweep") + mean("boundary fix") + mean("gauge");
    const double stage = per_step(out[r], "psi construction");
    ps.row({names[r], bench::fmt(mean("check")), bench::fmt(mean("sweep")), bench::fmt(mean("boundary fix")),
            bench::fmt(mean("gauge")), bench::fmt(gi, "%.1f"), bench::fmt(stage), bench::fmt(stage - sum)});
    res.set("psi_gauge_" + keys[r] + "_s", mean("gauge"));
    res.set("psi_gauge_iterations_" + keys[r], gi);
    res.set("psi_rest_" + keys[r] + "_s", stage - sum);
  }
  ps.print();
  res.set("n", n);
  res.set("steps", steps);
  res.write();
  return 0;
}
