#pragma once
// Obstacle experiments of thesis §11.2.3 / §12.3.2 / §13.1-13.3 (Fig. 11.7, 12.7, 13.1, 13.5), one
// code path over D: flow past a disk (2D) or a sphere (3D) in a wind tunnel (inflow on the left,
// open on the right, closed side walls), solved by the smoke solver's cut-cell projection, with
// particles emitted at the inflow and advected by
//   direct (halt)      -- staggered multilinear interpolation, particles that enter the solid halt,
//   direct (push)      -- the same, particles that enter the solid are pushed back out,
//   Curl-Flow          -- N = 2 with exact solid boundaries by additive ramping (eq. 11.8 / 12.12)
//                         and the halt policy (a collision is a failure of the interpolant).
// The flow is steady (frozen: projection only, Fig. 11.7 / 12.7) or time dependent (self-advected,
// Fig. 13.1). All runs see the same velocities (particles are passive), so the figures below
// differ only by the particle interpolant:
//   collisions       -- substeps that ended inside the solid (§13.3),
//   gap area         -- empty sub-cells (3 per cell and axis in 2D, §13.1; whole cells in 3D) in the
//                       trailing region behind
//                       the obstacle (1.5 diameters long, one wide), in cells (h^D),
//   empty / var/mean -- over the fluid sub-cells downstream of the emitter,
//   max |tr J|       -- the analytic divergence of the interpolant at random fluid points, in units
//                       of max|u| / h,
//   time             -- psi construction (with the solid potentials of eq. 12.11) and particle
//                       advection per step.
#include <anydim/fluid.hpp>
#include <anydim/fluid/solid_curlflow_interpolation.hpp>
#include <anydim/grid/level_set_shapes.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/io/ply.hpp>
#include <anydim/particles/metrics.hpp>

#include "harness.hpp"
#include "png.hpp"

#include <limits>
#include <random>
#include <string>
#include <vector>

namespace anydim::examples {

template <int D>
struct ObstacleScene {
  std::string name;
  IVec<D> cells;
  double h = 0.05;
  double radius = 0.2;  ///< obstacle radius (centre: 1/4 of the length, middle of the cross-section)
  bool steady = true;   ///< frozen flow (projection only) or self-advected
  double time = 2.0;    ///< simulated time
  double dt = 0.05;     ///< step
  double rate = 4000.0; ///< emitted particles per unit time (in the inflow strip)
  int subdivisions = 4; ///< 3D: icosphere levels of the original solid mesh
  /// 2D: ramp to the marching-squares polygon of the solver's level set (§11.2.3) instead of a fine
  /// polygon of the exact disk.
  bool level_set_polygon = false;
  /// 2D jagged obstacles (Fig. 13.2): disjoint convex polygons (counter-clockwise) instead of the
  /// disk; centre / radius then only place the trailing region.
  std::vector<std::vector<Vec<D>>> polygons{};
  int divergence_points = 20000;
  int subcells = 3; ///< sub-cells per cell and axis for the statistics (§13.1 uses 3 in 2D)

  [[nodiscard]] Lattice<D> lattice() const { return Lattice<D>(cells, h); }
  [[nodiscard]] Vec<D> centre() const {
    Vec<D> c;
    for (int a = 0; a < D; ++a)
      c[a] = 0.5 * cells[a] * h;
    c[0] = 0.25 * cells[0] * h;
    return c;
  }
};

/// The scene's solid as a signed distance (negative inside): the disk / sphere, or the union of
/// the convex polygons (exact Euclidean distance: to the nearest edge, negative inside).
template <int D>
struct SceneSolid {
  static constexpr int dimension = D;
  const ObstacleScene<D>* sc;
  [[nodiscard]] double distance(const Vec<D>& x) const {
    if (sc->polygons.empty()) return (x - sc->centre()).norm() - sc->radius;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& poly : sc->polygons) {
      double d = std::numeric_limits<double>::infinity();
      bool inside = true;
      for (std::size_t k = 0; k < poly.size(); ++k) {
        const Vec<D>& a = poly[k];
        const Vec<D>& b = poly[(k + 1) % poly.size()];
        const Vec<D> e = b - a;
        const double t = std::clamp((x - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
        d = std::min(d, (a + t * e - x).norm());
        inside = inside && (e[0] * (x[1] - a[1]) - e[1] * (x[0] - a[0])) > 0.0; // left of every edge
      }
      best = std::min(best, inside ? -d : d);
    }
    return best;
  }
};

struct ObstacleOutcome {
  std::string run;
  std::int64_t particles = 0, collisions = 0, halted = 0, pushed = 0;
  double gap_area = 0.0; // in cells
  std::int64_t empty_subcells = 0;
  double variance_over_mean = 0.0;
  double max_divergence = 0.0; // max |tr J| / (max|u| / h)
  double psi_s = 0.0, advect_s = 0.0, step_s = 0.0;
  std::vector<std::pair<std::vector<double>, bool>> points; // final particles (position, halted)
};

namespace detail {

/// Records the analytic divergence of every field it builds at fixed random fluid points.
template <int D, class B>
struct DivergenceProbe {
  B& inner;
  const std::vector<Vec<D>>& points;
  double h;
  double* worst;
  template <class Ctx>
  auto operator()(const Ctx& c) {
    auto f = inner(c);
    double umax = 0.0, div = 0.0;
    for (const auto& x : points) {
      umax = std::max(umax, f.velocity(x).norm());
      div = std::max(div, std::abs(f.jacobian(x).trace()));
    }
    if (umax > 0.0) *worst = std::max(*worst, div / (umax / h));
    return f;
  }
};

template <int D>
SmokeConfig<D> wind_tunnel(const ObstacleScene<D>& sc, CollisionPolicy policy) {
  SmokeConfig<D> cfg{sc.lattice()};
  cfg.walls.set(0, 0, WallType::inflow);
  cfg.wall_velocity[0][0] = 1.0;
  cfg.walls.set(0, 1, WallType::open);
  cfg.advect_velocity = !sc.steady;
  cfg.collision.policy = policy;
  Vec<D> lo = Vec<D>::Constant(0.02 * sc.h), hi;
  for (int a = 0; a < D; ++a)
    hi[a] = sc.cells[a] * sc.h - 0.02 * sc.h;
  hi[0] = std::max(0.5 * sc.h, sc.dt); // the inflow strip: what the unit inflow carries in per step
  cfg.emitters.emplace_back(lo, hi, sc.rate, 7);
  return cfg;
}

/// The original solid surface of the obstacle: a polygon (2D) or an icosphere (3D).
template <int D>
SolidBoundary<D> obstacle_surface(const ObstacleScene<D>& sc) {
  const Vec<D> c = sc.centre();
  if constexpr (D == 2) {
    if (sc.level_set_polygon)
      return SolidBoundary<D>::from_level_set(NodeLevelSet<D>::sample(sc.lattice(), SceneSolid<D>{&sc}));
    if (!sc.polygons.empty()) {
      std::vector<Vec<D>> x;
      std::vector<typename SolidBoundary<D>::Simplex> seg;
      for (const auto& poly : sc.polygons) {
        const int base = static_cast<int>(x.size()), n = static_cast<int>(poly.size());
        x.insert(x.end(), poly.begin(), poly.end());
        for (int k = 0; k < n; ++k)
          seg.push_back({base + k, base + (k + 1) % n});
      }
      return SolidBoundary<D>(std::move(x), std::move(seg));
    }
    const int n = std::max(64, static_cast<int>(2 * M_PI * sc.radius / sc.h * 8));
    std::vector<Vec<D>> p;
    for (int k = 0; k < n; ++k)
      p.push_back(c + sc.radius * Vec<D>(std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n)));
    return SolidBoundary<D>::polygon(std::move(p));
  } else {
    const SimplicialComplex m = make_sphere_shell(sc.radius, sc.subdivisions); // outward normals
    std::vector<Vec<D>> x;
    std::vector<typename SolidBoundary<D>::Simplex> tri;
    for (const auto& p : m.positions())
      x.push_back(p + c);
    for (const auto& t : m.template simplices<2>())
      tri.push_back({t[0], t[1], t[2]});
    return SolidBoundary<D>(std::move(x), std::move(tri));
  }
}

} // namespace detail

/// Runs one interpolant on the scene. `builder` is DirectInterpolation or SolidCurlFlowInterpolation.
template <int D, class Builder>
ObstacleOutcome run_obstacle(const ObstacleScene<D>& sc, const std::string& run, CollisionPolicy policy,
                             Builder&& builder) {
  const SceneSolid<D> solid{&sc};
  SmokeSolver<D> s(detail::wind_tunnel(sc, policy), solid);
  std::mt19937 rng(3);
  std::vector<Vec<D>> probe;
  while (static_cast<int>(probe.size()) < sc.divergence_points) {
    Vec<D> x;
    for (int a = 0; a < D; ++a)
      x[a] = std::uniform_real_distribution<double>(0.0, sc.cells[a] * sc.h)(rng);
    if (solid.distance(x) > 0.0) probe.push_back(x);
  }
  ObstacleOutcome o;
  o.run = run;
  detail::DivergenceProbe<D, std::remove_reference_t<Builder>> p{builder, probe, sc.h, &o.max_divergence};
  const int steps = static_cast<int>(std::lround(sc.time / sc.dt));
  for (int k = 0; k < steps; ++k)
    s.step(sc.dt, p);

  const auto& tm = s.timer();
  auto per = [&](const char* st) { return tm.has(st) ? tm.at(st).seconds / steps : 0.0; };
  o.psi_s = per("psi construction") + per("solid potentials");
  o.advect_s = per("particle advection");
  o.step_s = tm.total() / steps;
  o.collisions = s.collisions().collisions;
  o.halted = s.collisions().halted;
  o.pushed = s.collisions().pushed_out;
  const auto& ps = s.particles();
  o.particles = static_cast<std::int64_t>(ps.size() - ps.count(ParticleState::removed));

  // Sub-cell statistics (§13.1: 3 sub-cells per cell and axis) over fluid sub-cells downstream of
  // the emitter strip, and the empty area of the trailing region behind the obstacle.
  const int S = sc.subcells;
  IVec<D> ns;
  std::int64_t total = 1;
  for (int a = 0; a < D; ++a)
    total *= (ns[a] = sc.cells[a] * S);
  std::vector<int> count(static_cast<std::size_t>(total), 0);
  const double hs = sc.h / S;
  auto sub_index = [&](const Vec<D>& x, std::int64_t& id) {
    id = 0;
    std::int64_t stride = 1;
    for (int a = 0; a < D; ++a) {
      const int i = static_cast<int>(std::floor(x[a] / hs));
      if (i < 0 || i >= ns[a]) return false;
      id += stride * i;
      stride *= ns[a];
    }
    return true;
  };
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.state[i] == ParticleState::removed) continue;
    std::int64_t id;
    if (sub_index(ps.position[i], id)) ++count[static_cast<std::size_t>(id)];
    std::vector<double> pos(ps.position[i].data(), ps.position[i].data() + D);
    o.points.emplace_back(std::move(pos), ps.state[i] == ParticleState::frozen);
  }
  const Vec<D> c = sc.centre();
  double sum = 0, sum2 = 0;
  std::int64_t cells = 0, gap = 0;
  for (std::int64_t id = 0; id < total; ++id) {
    Vec<D> x;
    std::int64_t r = id;
    for (int a = 0; a < D; ++a) {
      x[a] = (static_cast<double>(r % ns[a]) + 0.5) * hs;
      r /= ns[a];
    }
    if (solid.distance(x) < 0.5 * hs || x[0] < 2 * sc.h) continue; // fluid, past the emitter
    const int n = count[static_cast<std::size_t>(id)];
    ++cells;
    sum += n;
    sum2 += double(n) * n;
    if (n == 0) ++o.empty_subcells;
    bool trailing = x[0] > c[0] && x[0] < c[0] + 3 * sc.radius;
    for (int a = 1; a < D; ++a)
      trailing = trailing && std::abs(x[a] - c[a]) < sc.radius;
    if (trailing && n == 0) ++gap;
  }
  const double mean = cells ? sum / cells : 0.0;
  o.variance_over_mean = mean > 0 ? (sum2 / cells - mean * mean) / mean : 0.0;
  o.gap_area = static_cast<double>(gap) / std::pow(double(S), D);
  return o;
}

/// The three runs of one scene, printed as one table block and recorded in res.
template <int D>
std::vector<ObstacleOutcome> obstacle_comparison(const ObstacleScene<D>& sc, bench::Results& res,
                                                 bench::Table& t) {
  std::vector<ObstacleOutcome> out;
  out.push_back(run_obstacle(sc, "direct (halt)", CollisionPolicy::halt, DirectInterpolation{}));
  out.push_back(run_obstacle(sc, "direct (push)", CollisionPolicy::push_out, DirectInterpolation{}));
  const Lattice<D> lat = sc.lattice();
  auto walls = detail::wind_tunnel(sc, CollisionPolicy::halt).walls;
  SolidCurlFlowInterpolation<D, 2> cf(lat, walls, detail::obstacle_surface(sc));
  out.push_back(run_obstacle(sc, "Curl-Flow", CollisionPolicy::halt, cf));
  for (const auto& o : out) {
    t.row({sc.name, o.run, std::to_string(o.particles), std::to_string(o.collisions),
           bench::fmt(o.gap_area, "%.2f"), std::to_string(o.empty_subcells),
           bench::fmt(o.variance_over_mean, "%.3f"), bench::fmt(o.max_divergence, "%.1e"),
           bench::fmt(o.psi_s * 1e3, "%.2f"), bench::fmt(o.advect_s * 1e3, "%.2f"),
           bench::fmt(o.step_s * 1e3, "%.2f")});
    std::string key = sc.name + "_" + o.run;
    for (auto& ch : key)
      if (ch == ' ' || ch == '(' || ch == ')') ch = '_';
    res.set(key + "_collisions", static_cast<double>(o.collisions));
    res.set(key + "_gap_area", o.gap_area);
    res.set(key + "_empty_subcells", static_cast<double>(o.empty_subcells));
    res.set(key + "_variance_over_mean", o.variance_over_mean);
    res.set(key + "_max_divergence", o.max_divergence);
    res.set(key + "_step_s", o.step_s);
    res.set(key + "_psi_s", o.psi_s);
    res.set(key + "_advect_s", o.advect_s);
  }
  const double ratio = static_cast<double>(out[0].collisions) / std::max<std::int64_t>(1, out[2].collisions);
  res.set(sc.name + "_collision_ratio_direct_over_curlflow", ratio);
  return out;
}

inline std::vector<std::string> obstacle_columns() {
  return {"scene",           "interpolant", "particles",          "collisions",  "gap area [cells]",
          "empty sub-cells", "var/mean",    "max |tr J|/(|u|/h)", "psi ms/step", "advect ms/step",
          "step ms"};
}

/// PNG: one panel per run (particles; halted ones red), the obstacle in grey. 3D: the slab
/// |z - z_c| < h/2 seen along z, particles coloured by local density (Fig. 13.5 style).
template <int D>
void write_obstacle_png(const std::string& path, const ObstacleScene<D>& sc,
                        const std::vector<ObstacleOutcome>& runs) {
  const int scale = std::max(4, 600 / sc.cells[0]);
  const int w = sc.cells[0] * scale, hgt = sc.cells[1] * scale, cap = 16;
  std::vector<png::Rgb> pal(256, png::Rgb{255, 255, 255});
  pal[0] = {255, 255, 255}, pal[1] = {40, 40, 40}, pal[2] = {170, 170, 170}, pal[3] = {220, 30, 30};
  for (int k = 16; k < 256; ++k) { // local density 0 .. 2.5: light blue -> dark blue -> red
    const double t = double(k - 16) / 239.0;
    auto c = [](double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); };
    pal[static_cast<std::size_t>(k)] =
        t < 0.5 ? png::Rgb{c(150 - 260 * t), c(190 - 260 * t), c(255 - 120 * t)}
                : png::Rgb{c(20 + 400 * (t - 0.5)), c(60 - 100 * (t - 0.5)), c(195 - 350 * (t - 0.5))};
  }
  png::IndexedImage img(w, static_cast<int>(runs.size()) * (hgt + cap), pal, 0);
  const Vec<D> c = sc.centre();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const int y0 = static_cast<int>(r) * (hgt + cap);
    img.text(4, y0 + 2, sc.name + " " + runs[r].run, 1, 1);
    for (int y = 0; y < hgt; ++y)
      for (int x = 0; x < w; ++x) {
        Vec<D> q = c;
        q[0] = (x + 0.5) / scale * sc.h, q[1] = (hgt - y - 0.5) / scale * sc.h;
        if (SceneSolid<D>{&sc}.distance(q) < 0.0) img.set(x, y0 + cap + y, 2);
      }
    std::vector<Vec<D>> slab;
    std::vector<bool> halted;
    for (const auto& [p, h] : runs[r].points) {
      if (D == 3 && std::abs(p[static_cast<std::size_t>(D - 1)] - c[D - 1]) > 0.5 * sc.h) continue;
      Vec<D> x;
      for (int a = 0; a < D; ++a)
        x[a] = p[static_cast<std::size_t>(a)];
      slab.push_back(x);
      halted.push_back(h);
    }
    Vec<D> lo = Vec<D>::Zero(), hi;
    for (int a = 0; a < D; ++a)
      hi[a] = sc.cells[a] * sc.h;
    const auto rho =
        slab.size() > 1 ? local_density<D>(slab, lo, hi, 2 * sc.h) : std::vector<double>(slab.size(), 1.0);
    for (std::size_t i = 0; i < slab.size(); ++i) {
      const auto col = halted[i] ? std::uint8_t(3)
                                 : static_cast<std::uint8_t>(16 + std::clamp(rho[i] / 2.5, 0.0, 1.0) * 239);
      img.dot(slab[i][0] / sc.h * scale, y0 + cap + hgt - slab[i][1] / sc.h * scale, halted[i] ? 3 : 2, col);
    }
  }
  png::write(path, img);
}

/// PLY of the final 3D particles of each run (red = halted at the solid).
inline void write_obstacle_ply(const std::string& path, const ObstacleOutcome& o) {
  std::vector<Vec3> x, colour;
  for (const auto& [p, h] : o.points) {
    x.emplace_back(p[0], p[1], p.size() > 2 ? p[2] : 0.0);
    colour.push_back(h ? Vec3(0.86, 0.12, 0.12) : Vec3(0.24, 0.43, 0.86));
  }
  PlyPointAttributes attr;
  attr.colors = colour;
  write_ply_points(path, x, attr);
}

} // namespace anydim::examples
