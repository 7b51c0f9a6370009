// Rising smoke plumes (thesis §13.3, Figs. 13.6-13.7): the MAC-grid smoke solver of Algorithm 1 in
// 2D (128 x 256) and 3D (64 x 128 x 64), optionally with a sphere obstacle above the source, with
// passive smoke particles advected by direct trilinear (bilinear in 2D) interpolation and by
// Curl-Flow (N = 2, rebuilt every step from the projected cut-cell fluxes) -- the same simulation,
// only the particle interpolant differs.
//
// Output (in --out, default results/):
//   smoke_plume_2d_<interp>_NNNN.png   2D frames: smoke density (grey), solid, particles (blue;
//                                      red = halted at the solid)
//   smoke_plume_3d_<interp>_NNNN.ply   3D particles (PLY points, red = halted)
//   smoke_plume_<2d|3d>_<interp>_stages.json   the per-stage report (StageTimer, counters)
//   smoke_plume.json                   flat summary (times per stage, particles, halted, divergence)
//
// Flags: --obstacle (the sphere), --2d / --3d (default both), --interp trilinear|curlflow|both,
// --policy halt|push_out|extra_substep (default halt, as in §13.3's figures), --steps N,
// --every K (frame interval), --quick (smaller grids, fewer steps).
#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>
#include <anydim/mesh/io/ply.hpp>
// with anydim::precompiled (the test build): the solvers and interpolants come from the library
#include <anydim/precompiled/fluid.hpp>

#include "harness.hpp"
#include "png.hpp"

#include <cstdlib>
#include <filesystem>

using namespace anydim;

namespace {

struct Options {
  bool obstacle = false, do2 = true, do3 = true, trilinear = true, curlflow = true, quick = false;
  CollisionPolicy policy = CollisionPolicy::halt;
  int steps2 = 120, steps3 = 40, every = 10;
};

template <int D>
SmokeConfig<D> plume_config(const IVec<D>& cells, const Options& o) {
  const double h = 1.0 / cells[0];
  SmokeConfig<D> cfg{Lattice<D>(cells, h)};
  cfg.walls.set(D - 1, 1, WallType::open); // smoke leaves through the top
  cfg.buoyancy.alpha = 0.05;
  cfg.buoyancy.beta = 1.5;
  cfg.velocity_advection = AdvectionScheme::maccormack; // as in the thesis's Houdini runs (§13.3)
  cfg.collision.policy = o.policy;
  Vec<D> lo = Vec<D>::Constant(0.42), hi = Vec<D>::Constant(0.58);
  lo[D - 1] = 0.05, hi[D - 1] = 0.15;
  cfg.sources.push_back({lo, hi, 1.0, 1.0, {}});
  cfg.emitters.emplace_back(lo, hi, D == 2 ? 3000.0 : 60000.0, 11);
  return cfg;
}

template <int D>
Sphere<D> obstacle() {
  Vec<D> c = Vec<D>::Constant(0.5);
  c[D - 1] = 0.55;
  return Sphere<D>(c, 0.12);
}

void write_frame(const std::filesystem::path& path, const SmokeSolver<2>& s, const std::string& label) {
  const int scale = 2, nx = s.lattice().cells(0), ny = s.lattice().cells(1);
  std::vector<png::Rgb> pal;
  for (int k = 0; k < 200; ++k) {
    const auto v = static_cast<std::uint8_t>(20 + k);
    pal.push_back({v, v, v});
  }
  pal.push_back({90, 110, 140});  // 200: solid
  pal.push_back({80, 160, 255});  // 201: particle
  pal.push_back({255, 40, 40});   // 202: halted particle
  pal.push_back({255, 255, 120}); // 203: text
  png::IndexedImage img(nx * scale, ny * scale, pal, 0);
  const auto& rho = s.density()[0];
  const auto& V = s.geometry().cell_fractions()[0];
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const IVec<2> c{i, j};
      const auto col =
          V(c) < 0.5 ? std::uint8_t(200) : static_cast<std::uint8_t>(std::clamp(rho(c), 0.0, 1.0) * 199.0);
      for (int a = 0; a < scale; ++a)
        for (int b = 0; b < scale; ++b)
          img.set(i * scale + a, (ny - 1 - j) * scale + b, col);
    }
  const auto& p = s.particles();
  const double px = scale / s.lattice().h();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec2 x = p.position[k] - s.lattice().origin();
    img.set(static_cast<int>(x[0] * px), static_cast<int>((ny * scale) - x[1] * px),
            p.state[k] == ParticleState::frozen ? 202 : 201);
  }
  img.text(4, 4, label, 203, 1);
  png::write(path, img);
}

void write_particles(const std::filesystem::path& path, const SmokeSolver<3>& s) {
  const auto& p = s.particles();
  std::vector<Vec3> colors(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    colors[k] = p.state[k] == ParticleState::frozen ? Vec3(1, 0.15, 0.15) : Vec3(0.3, 0.6, 1.0);
  PlyPointAttributes a;
  a.colors = colors;
  write_ply_points(path.string(), p.position, a);
}

template <int D, class Builder>
void run(const Options& o, const IVec<D>& cells, const std::string& interp, Builder&& build,
         const bench::Args& args, bench::Results& res) {
  auto cfg = plume_config<D>(cells, o);
  SmokeSolver<D> s = o.obstacle ? SmokeSolver<D>(cfg, obstacle<D>()) : SmokeSolver<D>(cfg);
  const std::string tag = std::string(D == 2 ? "2d" : "3d") + "_" + interp;
  const int steps = D == 2 ? o.steps2 : o.steps3;
  const double h = s.lattice().h();
  double max_div = 0.0;
  int frame = 0;
  for (int k = 0; k < steps; ++k) {
    // CFL: about two cells per step at the current speed, at most 4 h (unit-speed scale)
    const double umax = std::max(s.velocity().max_abs(), 0.25);
    const auto rep = s.step(std::min(2.0 * h / umax, 4.0 * h), build);
    max_div = std::max(max_div, rep.projection.max_divergence);
    if ((k + 1) % o.every == 0 || k + 1 == steps) {
      char name[96];
      if constexpr (D == 2) {
        std::snprintf(name, sizeof name, "smoke_plume_%s_%04d.png", tag.c_str(), frame);
        write_frame(args.file(name), s, interp + " step " + std::to_string(k + 1));
      } else {
        std::snprintf(name, sizeof name, "smoke_plume_%s_%04d.ply", tag.c_str(), frame);
        write_particles(args.file(name), s);
      }
      ++frame;
      std::printf(
          "  %s step %3d  t = %.3f  particles %7zu  halted %5lld  projection iters %2d  max|div| %.1e\n",
          tag.c_str(), k + 1, s.time(), s.particles().size(), static_cast<long long>(s.collisions().halted),
          rep.projection.solve.iterations, rep.projection.max_divergence);
      std::fflush(stdout);
    }
  }
  const auto& c = s.collisions();
  const ReportCounters counters = {{"particles", double(s.particles().size())},
                                   {"collisions", double(c.collisions)},
                                   {"halted", double(c.halted)},
                                   {"pushed_out", double(c.pushed_out)},
                                   {"extra_substeps", double(c.extra_substeps)},
                                   {"second_collisions", double(c.second_collisions)},
                                   {"removed_at_walls", double(c.removed_at_walls)},
                                   {"max_divergence_after_projection", max_div}};
  write_stage_report(args.file("smoke_plume_" + tag + "_stages.json").string(), s.timer(), s.steps(),
                     counters);
  bench::Table t({"stage", "s/step", "calls", "skipped", "iterations"});
  for (const auto& st : s.timer().stages()) {
    const auto& e = s.timer().at(st);
    t.row({st, bench::fmt(e.seconds / s.steps()), std::to_string(e.calls), std::to_string(e.skipped),
           std::to_string(e.iterations)});
    std::string key = st;
    for (auto& ch : key)
      if (ch == ' ') ch = '_';
    res.set(tag + "_" + key + "_s_per_step", e.seconds / s.steps());
  }
  std::printf("%s: %ld steps, %.3f s/step\n", tag.c_str(), s.steps(), s.timer().total() / s.steps());
  t.print();
  res.set(tag + "_total_s_per_step", s.timer().total() / s.steps());
  for (const auto& [k, v] : counters)
    res.set(tag + "_" + k, v);
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "smoke_plume");
  bench::Results res(args);
  Options o;
  o.quick = args.quick;
  for (std::size_t i = 0; i < args.rest.size(); ++i) {
    const std::string& a = args.rest[i];
    const std::string next = i + 1 < args.rest.size() ? args.rest[i + 1] : "";
    if (a == "--obstacle")
      o.obstacle = true;
    else if (a == "--2d")
      o.do3 = false;
    else if (a == "--3d")
      o.do2 = false;
    else if (a == "--interp") {
      o.trilinear = next == "trilinear" || next == "both";
      o.curlflow = next == "curlflow" || next == "both";
      ++i;
    } else if (a == "--policy") {
      o.policy = next == "push_out"
                     ? CollisionPolicy::push_out
                     : (next == "extra_substep" ? CollisionPolicy::extra_substep : CollisionPolicy::halt);
      ++i;
    } else if (a == "--steps") {
      o.steps2 = o.steps3 = std::max(1, std::atoi(next.c_str()));
      ++i;
    } else if (a == "--every") {
      o.every = std::max(1, std::atoi(next.c_str()));
      ++i;
    }
  }
  if (o.quick) {
    o.steps2 = std::min(o.steps2, 30);
    o.steps3 = std::min(o.steps3, 10);
    o.every = std::min(o.every, 10);
  }
  const IVec<2> c2 = o.quick ? IVec<2>{64, 128} : IVec<2>{128, 256};
  const IVec<3> c3 = o.quick ? IVec<3>{32, 64, 32} : IVec<3>{64, 128, 64};
  std::printf("smoke plume%s, collision policy %s\n", o.obstacle ? " with a sphere obstacle" : "",
              to_string(o.policy));
  if (o.do2) {
    if (o.trilinear) run<2>(o, c2, "trilinear", DirectInterpolation{}, args, res);
    if (o.curlflow) {
      auto cfg = plume_config<2>(c2, o);
      CurlFlowInterpolation<2, 2> cf(cfg.lattice, cfg.walls);
      run<2>(o, c2, "curlflow", cf, args, res);
    }
  }
  if (o.do3) {
    if (o.trilinear) run<3>(o, c3, "trilinear", DirectInterpolation{}, args, res);
    if (o.curlflow) {
      auto cfg = plume_config<3>(c3, o);
      CurlFlowInterpolation<3, 2> cf(cfg.lattice, cfg.walls);
      run<3>(o, c3, "curlflow", cf, args, res);
    }
  }
  res.write();
  return 0;
}
