// Per-stage cost of a full 3D smoke step (thesis Algorithm 1; Tables 13.1-13.2: pressure projection,
// psi construction, particle advection, total) on an n^3 box with a sphere obstacle: upward inflow
// through the bottom wall (unit speed), open top, a buoyant smoke source and a particle emitter just
// below the sphere: direct trilinear particle advection (the baseline of every ratio) against
// Curl-Flow (N = 2, built each step from the projected cut-cell fluxes) on the SAME simulation
// (particles are passive: both runs see identical velocities).
//
// Error / quality columns beside the times: the max cut-cell divergence after the projection
// (eq. 9.10) and the particles halted at the solid (§13.3's boundary-fidelity measure: fewer is
// better) under the halt policy.
// Size: 128^3 (--quick: 64^3); `--steps K` measured steps after 4 warm-up steps (default 3).
#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>

#include "harness.hpp"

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

/// Runs the direct and the Curl-Flow simulation step-interleaved (direct step k, then Curl-Flow
/// step k), so machine noise hits both runs alike and the per-stage ratios stay meaningful on a
/// busy machine (the stages both runs share -- sources, forces, projection, advection -- then
/// measure ~1.0, which is the check that the comparison is fair).
template <class BuilderA, class BuilderB>
std::pair<Outcome, Outcome> run_pair(int n, int warmup, int steps, BuilderA&& build_a, BuilderB&& build_b) {
  SmokeSolver<3> sa(config(n), Sphere<3>(Vec3(0.5, 0.5, 0.55), 0.18));
  SmokeSolver<3> sb(config(n), Sphere<3>(Vec3(0.5, 0.5, 0.55), 0.18));
  const double dt =
      1.0 / 64; // the same physical time at every n (one 64^3 cell per step at the inflow speed)
  for (int k = 0; k < warmup; ++k) {
    sa.step(dt, build_a);
    sb.step(dt, build_b);
  }
  const auto before_a = sa.collisions(), before_b = sb.collisions();
  sa.timer().clear();
  sb.timer().clear();
  Outcome a, b;
  for (int k = 0; k < steps; ++k) {
    a.max_div = std::max(a.max_div, sa.step(dt, build_a).projection.max_divergence);
    b.max_div = std::max(b.max_div, sb.step(dt, build_b).projection.max_divergence);
  }
  auto finish = [&](Outcome& o, SmokeSolver<3>& s, const CollisionCounters& before) {
    o.timer = s.timer();
    o.steps = steps;
    o.halted = s.collisions().halted - before.halted;
    o.collisions = s.collisions().collisions - before.collisions;
    o.particles = static_cast<std::int64_t>(s.particles().size());
    o.total = o.timer.total() / steps;
  };
  finish(a, sa, before_a);
  finish(b, sb, before_b);
  return {a, b};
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

  CurlFlowInterpolation<3, 2> curl(Lattice<3>({n, n, n}, 1.0 / n), config(n).walls);
  const auto [direct, cf] = run_pair(n, warmup, steps, DirectInterpolation{}, curl);

  bench::Table t(
      {"stage", "direct s/step", "Curl-Flow s/step", "ratio (CF / direct)", "direct skipped", "CF skipped"});
  const std::vector<std::string> stages = {"sources",          "forces",
                                           "projection",       "extrapolation",
                                           "psi construction", "particle advection",
                                           "scalar advection", "velocity advection"};
  for (const auto& st : stages) {
    const double a = per_step(direct, st), b = per_step(cf, st);
    t.row({st, bench::fmt(a), bench::fmt(b), a > 0 ? bench::fmt(b / a, "%.2f") : "-",
           std::to_string(direct.timer.has(st) ? direct.timer.at(st).skipped : 0),
           std::to_string(cf.timer.has(st) ? cf.timer.at(st).skipped : 0)});
    std::string key = st;
    for (auto& c : key)
      if (c == ' ') c = '_';
    res.set(key + "_direct_s", a);
    res.set(key + "_curlflow_s", b);
  }
  t.row({"total", bench::fmt(direct.total), bench::fmt(cf.total), bench::fmt(cf.total / direct.total, "%.2f"),
         "", ""});
  t.print();
  bench::Table q({"run", "particles", "collisions", "halted at solid", "max |div| after projection",
                  "projection iterations / step"});
  auto its = [](const Outcome& o) {
    return static_cast<double>(o.timer.at("projection").iterations) / static_cast<double>(o.steps);
  };
  q.row({"direct", std::to_string(direct.particles), std::to_string(direct.collisions),
         std::to_string(direct.halted), bench::fmt(direct.max_div, "%.2e"), bench::fmt(its(direct), "%.1f")});
  q.row({"Curl-Flow", std::to_string(cf.particles), std::to_string(cf.collisions), std::to_string(cf.halted),
         bench::fmt(cf.max_div, "%.2e"), bench::fmt(its(cf), "%.1f")});
  q.print();
  res.set("n", n);
  res.set("steps", steps);
  res.set("total_direct_s", direct.total);
  res.set("total_curlflow_s", cf.total);
  res.set("total_ratio", cf.total / direct.total);
  res.set("particles", static_cast<double>(direct.particles));
  res.set("halted_direct", static_cast<double>(direct.halted));
  res.set("halted_curlflow", static_cast<double>(cf.halted));
  res.set("collisions_direct", static_cast<double>(direct.collisions));
  res.set("collisions_curlflow", static_cast<double>(cf.collisions));
  res.set("max_divergence_direct", direct.max_div);
  res.set("max_divergence_curlflow", cf.max_div);
  res.set("projection_iterations_per_step", its(direct));
  res.write();
  return 0;
}
