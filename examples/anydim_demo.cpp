// anydim flagship demo.
// Part 1, Curl-Flow with exact solid boundaries (thesis Fig. 11.7 and 12.7): steady flow past a disk
// (30 x 15) and a sphere (40 x 20 x 20) in a wind tunnel, solved by the smoke solver's cut-cell
// projection; particles emitted at the inflow are advected by direct interpolation (halt, push) and
// by Curl-Flow (N = 2, additive ramping to the solid's potential). Printed: collisions with the
// solid, the trailing gap behind it, uniformity, pointwise divergence and time per step
// (examples/obstacle_scenes.hpp); written: results/obstacle_disk.png, obstacle_sphere.png (middle
// slab, coloured by local density) and PLY files of the 3D particles.
// Part 2: the static-field particle comparison of thesis Fig. 10.2 (2D, 3 x 3 grid) and
// Fig. 7.1 (3D, 5 x 5 x 5 box). One discretely divergence-free MAC field per dimension (the discrete
// curl of a random potential that vanishes on the walls: closed box, zero normal flux), and the SAME
// field sampled by different interpolants -- staggered multilinear (MacMultilinear), monotone cubic
// (Fritsch-Carlson) and Curl-Flow -- to advect identical, initially uniform particles for 300 frames.
// Printed per interpolant: the pointwise divergence max |trace J| / (max|u| / h) over random points,
// and the particle-uniformity figures of §13.1 (3 x 3 (x 3) sub-cells per cell: empty sub-cells,
// maximum count, variance / mean of the counts) at frames 0, 100, 200, 300. Writes PNG images of the
// 2D particles at frames 1, 100, 200, 300 (coloured by local density, Fig. 7.1's colouring) and a 3D
// slab view at frame 300, plus results/anydim_demo.json.
//
//   ./examples/anydim_demo [--out DIR] [--quick]
#include <anydim/baseline.hpp>
#include <anydim/curlflow/gauge.hpp>
#include <anydim/curlflow/interpolant.hpp>
#include <anydim/grid.hpp>
#include <anydim/particles/metrics.hpp>
#include <anydim/particles/seeding.hpp>
#include <anydim/particles/tracing.hpp>

#include "harness.hpp"
#include "obstacle_scenes.hpp"
#include "png.hpp"

#include <chrono>
#include <optional>
#include <random>
#include <string>

using namespace anydim;

namespace {

// ---- the scene ------------------------------------------------------------------------------------
template <int D>
struct Scene {
  Lattice<D> lat;
  FaceField<D> u;
  double umax = 0;
};

/// Random potential in [-1, 1] on every potential sample off the walls (2D nodes, 3D edges), zero on
/// the walls (tangential components, so the wall fluxes vanish), curl, scaled to max |u| = 1.
template <int D>
Scene<D> make_scene(int n, unsigned seed) {
  IVec<D> c{};
  c.fill(n);
  Lattice<D> lat(c, 1.0 / n);
  PotentialField<D> psi(lat);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int p = 0; p < PotentialField<D>::components; ++p)
    psi[p].for_each(
        [&](const IVec<D>& i) { psi[p](i) = lat.on_boundary(psi[p].orientation(), i) ? 0.0 : U(rng); });
  FaceField<D> u = discrete_curl(psi);
  const double m = u.max_abs();
  for (int a = 0; a < D; ++a)
    normal_component(u, a).for_each([&](const IVec<D>& i) { normal_component(u, a)(i) /= m; });
  return Scene<D>{lat, std::move(u), 1.0};
}

// ---- images ---------------------------------------------------------------------------------------
constexpr std::uint8_t kBackground = 0, kGrid = 1, kFrame = 2, kDensity0 = 16;
std::vector<png::Rgb> palette() {
  std::vector<png::Rgb> p(256);
  p[kBackground] = {14, 14, 22};
  p[kGrid] = {70, 70, 90};
  p[kFrame] = {150, 150, 170};
  // Density colours (Fig. 7.1: yellow / white highest): dark red -> red -> orange -> yellow -> white.
  for (int k = kDensity0; k < 256; ++k) {
    const double t = double(k - kDensity0) / (255 - kDensity0);
    auto ramp = [](double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5); };
    p[k] = {ramp(0.35 + 2.0 * t), ramp(2.2 * t - 0.55), ramp(3.0 * t - 2.0)};
  }
  return p;
}
std::uint8_t density_colour(double rho) { // rho = 1 is the mean density; 0 .. 2.5 mapped
  return static_cast<std::uint8_t>(kDensity0 + std::clamp(rho / 2.5, 0.0, 1.0) * (255 - kDensity0));
}

/// Draws particles (projected on axes 0, 1) into the panel at (px, py) of side `side` pixels, with a
/// caption in its top-left corner.
template <int D>
void draw_panel(png::IndexedImage& img, int px, int py, int side, const Lattice<D>& lat,
                const std::vector<Vec<D>>& x, const std::vector<double>& rho, const std::string& caption) {
  img.rect(px - 1, py - 1, px + side, py + side, kFrame);
  img.rect(px, py, px + side - 1, py + side - 1, kBackground);
  for (int k = 1; k < lat.cells(0); ++k)
    img.rect(px + k * side / lat.cells(0), py, px + k * side / lat.cells(0), py + side - 1, kGrid);
  for (int k = 1; k < lat.cells(1); ++k)
    img.rect(px, py + k * side / lat.cells(1), px + side - 1, py + k * side / lat.cells(1), kGrid);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double sx = px + x[i][0] * side, sy = py + (1.0 - x[i][1]) * side; // y up
    img.dot(std::clamp(sx, double(px), px + side - 1.0), std::clamp(sy, double(py), py + side - 1.0), 2,
            density_colour(rho[i]));
  }
  img.rect(px, py, px + 6 * static_cast<int>(caption.size()) + 5, py + 12, kBackground);
  img.text(px + 3, py + 3, caption, kFrame, 1);
}

// ---- one interpolant --------------------------------------------------------------------------------
struct Settings {
  int frames = 300;
  int per_axis = 0; // jittered seeding, per_axis^D particles per cell
  double dt = 0;    // frame time step
  int subcells = 3; // §13.1: 3 sub-cells per cell and axis
  int divergence_points = 20000;
};

constexpr int kSide = 300, kPad = 12, kLabel = 22; // panel side, gap, caption line (pixels)
template <int D>
struct Images {
  png::IndexedImage strip; // rows = interpolants, columns = frames 1, 100, 200, 300
  int row = 0;
};
struct Slab {
  png::IndexedImage image; // one panel per interpolant
  int column = 0;
};

template <int D, VelocityFieldWithJacobian F>
void run(const std::string& name, const std::string& title, const F& field, const Scene<D>& sc,
         const Settings& s, bench::Results& res, bench::Table& table, Images<D>* img, Slab* slab) {
  const std::string key = std::to_string(D) + "d_" + name;
  // Pointwise divergence over random points of the box.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> U(0, 1);
  double div = 0, div_mean = 0;
  for (int k = 0; k < s.divergence_points; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = U(rng);
    const double t = std::abs(field.jacobian(x).trace());
    div = std::max(div, t);
    div_mean += t / s.divergence_points;
  }
  const double scale = sc.umax / sc.lat.h();
  res.set(key + "_max_divergence", div / scale);
  res.set(key + "_mean_divergence", div_mean / scale);

  ParticleSet<D> p(seed_jittered<D>(sc.lat, JitterOptions{s.per_axis, 1.0, 2024}));
  TraceOptions o;
  o.scheme = RungeKutta::rk3_ssp;
  o.cell_width = sc.lat.h();
  o.cfl = 0.5; // §13.3: no particle moves more than half a cell per substep
  const ClampToBox<D> box{sc.lat.origin(), sc.lat.upper()};
  const Vec<D> lo = sc.lat.origin(), hi = sc.lat.upper();
  const double R = sc.lat.h() / (D == 2 ? 3.0 : 2.0); // density kernel (3D: fewer particles per volume)
  std::int64_t substeps = 0;
  double seconds = 0;
  int column = 0;
  for (int f = 0; f <= s.frames; ++f) {
    if (f > 0) {
      const auto t0 = std::chrono::steady_clock::now();
      substeps += trace(field, p, s.dt, o, box).substeps;
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    if (f % 100 == 0) {
      const auto st = distribution_statistics<D>(sc.lat, std::span<const Vec<D>>(p.position), s.subcells);
      const std::string fk = key + "_f" + std::to_string(f);
      res.set(fk + "_empty_subcells", double(st.empty));
      res.set(fk + "_max_count", double(st.max_count));
      res.set(fk + "_variance_to_mean", st.variance_to_mean);
      table.row({std::to_string(D) + "D", name, f == 0 ? bench::fmt(div / scale, "%.2e") : "",
                 std::to_string(f), std::to_string(st.subcells), bench::fmt(st.mean, "%.1f"),
                 std::to_string(st.empty), std::to_string(st.max_count),
                 bench::fmt(st.variance_to_mean, "%.3f")});
    }
    const bool shot = (f == 1 || (f > 0 && f % 100 == 0));
    if (shot && (img || (slab && f == s.frames))) {
      const auto rho = local_density<D>(std::span<const Vec<D>>(p.position), lo, hi, R);
      if (img) {
        const int y = kPad + img->row * (kLabel + kSide + kPad);
        if (column == 0) img->strip.text(kPad, y + 2, title, kFrame, 2);
        draw_panel<D>(img->strip, kPad + column * (kSide + kPad), y + kLabel, kSide, sc.lat, p.position, rho,
                      "FRAME " + std::to_string(f));
        ++column;
      }
      if (slab && f == s.frames) {
        // Particles in the middle slab |z - 1/2| < h (two cells thick), projected on (x, y).
        std::vector<Vec<D>> xs;
        std::vector<double> rs;
        for (std::size_t i = 0; i < p.size(); ++i)
          if (std::abs(p.position[i][D - 1] - 0.5) < sc.lat.h())
            xs.push_back(p.position[i]), rs.push_back(rho[i]);
        const int x0 = kPad + slab->column * (kSide + kPad);
        slab->image.text(x0, kPad + 2, title, kFrame, 2);
        draw_panel<D>(slab->image, x0, kPad + kLabel, kSide, sc.lat, xs, rs,
                      "FRAME " + std::to_string(f) + " - MIDDLE SLAB");
        ++slab->column;
      }
    }
  }
  if (img) ++img->row;
  const double ns = 1e9 * seconds / std::max<std::int64_t>(1, substeps);
  res.set(key + "_ns_per_particle_substep", ns);
  res.set(key + "_seconds", seconds);
  std::printf("  %dD %-16s %8zu particles, %9lld particle-substeps, %.2f s tracing (%.0f ns each)\n", D,
              name.c_str(), p.size(), static_cast<long long>(substeps), seconds, ns);
}

template <int D>
void scene(const bench::Args& args, bench::Results& res, bench::Table& table) {
  const int n = D == 2 ? 3 : 5; // Fig. 10.2: 3 x 3; Fig. 7.1: 5 x 5 x 5
  const Scene<D> sc = make_scene<D>(n, D == 2 ? 7u : 11u);
  const auto rep = max_divergence(sc.u);
  std::printf("%dD: %d^%d cells, discrete divergence max |div u| / (max|u|/h) = %.2e\n", D, n, D,
              rep.max_abs / (sc.umax / sc.lat.h()));
  res.set(std::to_string(D) + "d_discrete_divergence", rep.max_abs / (sc.umax / sc.lat.h()));
  Settings s;
  s.frames = args.quick ? 100 : 300;
  s.per_axis = D == 2 ? (args.quick ? 12 : 30) : (args.quick ? 2 : 4);
  s.dt = 0.25 * sc.lat.h() / sc.umax; // a quarter cell per frame at the top speed
  s.divergence_points = args.quick ? 2000 : 20000;
  const int interpolants = 3;
  std::optional<Images<D>> img;
  std::optional<Slab> slab;
  if constexpr (D == 2) {
    img.emplace(
        Images<D>{png::IndexedImage(kPad + 4 * (kSide + kPad), kPad + interpolants * (kLabel + kSide + kPad),
                                    palette(), kBackground),
                  0});
  } else {
    slab.emplace(Slab{png::IndexedImage(kPad + interpolants * (kSide + kPad), kPad + kLabel + kSide + kPad,
                                        palette(), kBackground),
                      0});
  }
  Images<D>* ip = img ? &*img : nullptr;
  Slab* sp = slab ? &*slab : nullptr;
  run<D>("multilinear", D == 2 ? "BILINEAR" : "TRILINEAR", MacMultilinear<D>(sc.u), sc, s, res, table, ip,
         sp);
  run<D>("monotone_cubic", "MONOTONE CUBIC", MonotoneCubic<D>(sc.u), sc, s, res, table, ip, sp);
  // Curl-Flow (quadratic, the thesis's default) on the same data: potential by sweeping (+ boundary fix
  // and Coulomb gauge in 3D), closed walls ramped exactly.
  PotentialSolver<D> potential(sc.lat);
  const CurlFlow<D, 2> curl_flow(potential.solve(sc.u));
  run<D>("curl_flow_N2", "CURL-FLOW N=2", curl_flow, sc, s, res, table, ip, sp);
  if (img) {
    const auto path = args.file("anydim_demo_2d_particles.png");
    png::write(path, img->strip);
    std::printf(
        "wrote %s (rows: multilinear, monotone cubic, Curl-Flow N=2; columns: frames 1, 100, 200, 300)\n",
        path.string().c_str());
  }
  if (slab) {
    const auto path = args.file("anydim_demo_3d_slab.png");
    png::write(path, slab->image);
    std::printf("wrote %s (middle z-slab at frame %d; trilinear, monotone cubic, Curl-Flow N=2)\n",
                path.string().c_str(), s.frames);
  }
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "anydim_demo");
  bench::Results res(args);
  {
    std::printf("Part 1 -- flow past a disk (Fig. 11.7) and a sphere (Fig. 12.7): direct vs Curl-Flow\n");
    bench::Table t(examples::obstacle_columns());
    examples::ObstacleScene<2> disk{"disk", {30, 15}, 1.0 / 15, 0.2};
    const auto d = examples::obstacle_comparison(disk, res, t);
    examples::write_obstacle_png(args.file("obstacle_disk.png").string(), disk, d);
    examples::ObstacleScene<3> sphere{"sphere", {40, 20, 20}, 1.0 / 20, 0.2};
    sphere.time = args.quick ? 1.0 : 2.0;
    sphere.rate = 8.0 * 20 * 20 * 20; // 8 particles per cell at unit inflow speed (Fig. 13.5)
    sphere.subcells = 1;
    const auto s3 = examples::obstacle_comparison(sphere, res, t);
    examples::write_obstacle_png(args.file("obstacle_sphere.png").string(), sphere, s3);
    examples::write_obstacle_ply(args.file("obstacle_sphere_direct_halt.ply").string(), s3[0]);
    examples::write_obstacle_ply(args.file("obstacle_sphere_curlflow.ply").string(), s3[2]);
    t.print();
    std::printf(
        "collisions direct (halt) / Curl-Flow: disk %.0f, sphere %.0f (Curl-Flow counted as 1 when 0)\n\n",
        double(d[0].collisions) / std::max<std::int64_t>(1, d[2].collisions),
        double(s3[0].collisions) / std::max<std::int64_t>(1, s3[2].collisions));
    std::printf("Part 2 -- static field of Fig. 10.2 / 7.1: pointwise divergence and particle uniformity\n");
  }
  bench::Table table({"dim", "interpolant", "max|tr J|/(|u|/h)", "frame", "sub-cells", "mean", "empty",
                      "max count", "var/mean"});
  scene<2>(args, res, table);
  scene<3>(args, res, table);
  table.print();
  std::printf("variance/mean of sub-cell counts: 0 = perfectly even, 1 = uniformly random (Poisson), >1 = "
              "clustered.\n");
  res.write();
}
