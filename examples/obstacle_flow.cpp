// Obstacle experiments (thesis Fig. 11.7, 12.7, 13.1, 13.5): flow past a disk (2D) and a sphere (3D)
// in a wind tunnel, particles advected by direct interpolation (halt / push) and by Curl-Flow with
// exact solid boundaries, side by side on the same velocities. Prints the collision, trailing-gap,
// uniformity, divergence and timing table (examples/obstacle_scenes.hpp says what each column is),
// writes PNGs of the particles (3D: the middle slab, coloured by local density), PLY files of the 3D
// particles and results/obstacle_flow.json.
//
//   ./examples/obstacle_flow [--out DIR] [--quick] [--scene disk|smooth|jagged|sphere|tunnel|all]
//     disk    Fig. 11.7: steady flow past a disk, 30 x 15
//     sphere  Fig. 12.7: steady flow past a sphere, 40 x 20 x 20
//     smooth  Fig. 13.1: time-dependent flow past a disk, 60 x 20 (180 x 60 without --quick)
//     jagged  Fig. 13.2: jagged obstacles (triangle, square, pentagon), 50 x 25 (150 x 75)
//     tunnel  Fig. 13.5: time-dependent wind tunnel past a sphere, 40 x 20 x 20 (80 x 40 x 40)
// with anydim::precompiled (the test build): the solvers and interpolants come from the library
#include <anydim/precompiled/fluid.hpp>

#include "obstacle_scenes.hpp"

using namespace anydim;
using namespace anydim::examples;

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "obstacle_flow");
  bench::Results res(args);
  std::string which = "all";
  for (std::size_t i = 0; i + 1 < args.rest.size(); ++i)
    if (args.rest[i] == "--scene") which = args.rest[i + 1];
  auto want = [&](const char* s) { return which == "all" || which == s; };
  try {
    bench::Table t(obstacle_columns());
    if (want("disk")) {
      ObstacleScene<2> sc{"disk", {30, 15}, 1.0 / 15, 0.2};
      sc.time = args.quick ? 1.0 : 2.0;
      const auto runs = obstacle_comparison(sc, res, t);
      write_obstacle_png(args.file("obstacle_disk.png").string(), sc, runs);
      sc.name = "disk-ls";
      sc.level_set_polygon = true;
      obstacle_comparison(sc, res, t);
    }
    if (want("smooth")) {
      ObstacleScene<2> sc{"smooth", args.quick ? IVec<2>{60, 20} : IVec<2>{180, 60},
                          args.quick ? 1.0 / 20 : 1.0 / 60, 0.15};
      sc.steady = false;
      sc.time = 2.0;
      sc.dt = sc.h;
      sc.rate = args.quick ? 8000 : 40000;
      const auto runs = obstacle_comparison(sc, res, t);
      write_obstacle_png(args.file("obstacle_smooth.png").string(), sc, runs);
    }
    if (want("jagged")) { // Fig. 13.2: jagged obstacles, time-dependent horizontal flow
      const int nx = args.quick ? 50 : 150;
      ObstacleScene<2> sc{"jagged", {nx, nx / 2}, 2.0 / nx, 0.2};
      sc.steady = false;
      sc.time = 2.0;
      sc.dt = 2 * sc.h;
      sc.rate = args.quick ? 8000 : 40000;
      auto rotated = [](Vec<2> c, double a, double b, double angle, int sides) {
        std::vector<Vec<2>> p;
        for (int k = 0; k < sides; ++k) {
          const double t = angle + 2 * M_PI * k / sides;
          p.push_back(c + Vec<2>(a * std::cos(t), b * std::sin(t)));
        }
        return p;
      };
      sc.polygons = {rotated({0.45, 0.62}, 0.14, 0.14, 0.3, 3), rotated({0.5, 0.3}, 0.1, 0.1, 0.2, 4),
                     rotated({0.8, 0.5}, 0.08, 0.08, 0.0, 5)};
      const auto runs = obstacle_comparison(sc, res, t);
      write_obstacle_png(args.file("obstacle_jagged.png").string(), sc, runs);
    }
    if (want("sphere")) {
      ObstacleScene<3> sc{"sphere", {40, 20, 20}, 1.0 / 20, 0.2};
      sc.time = args.quick ? 1.0 : 2.0;
      sc.rate = 8.0 * 20 * 20 * 20; // 8 particles per cell (Fig. 13.5) at unit inflow speed
      sc.subcells = 1;
      const auto runs = obstacle_comparison(sc, res, t);
      write_obstacle_png(args.file("obstacle_sphere.png").string(), sc, runs);
      for (const auto& o : runs)
        write_obstacle_ply(args.file("obstacle_sphere_" +
                                     std::string(o.run == "Curl-Flow"       ? "curlflow"
                                                 : o.run == "direct (halt)" ? "direct_halt"
                                                                            : "direct_push") +
                                     ".ply")
                               .string(),
                           o);
    }
    if (want("tunnel") && !args.quick) {
      ObstacleScene<3> sc{"tunnel", {80, 40, 40}, 1.0 / 40, 0.2};
      sc.steady = false;
      sc.time = 1.5;
      sc.dt = 2 * sc.h;
      sc.rate = 8.0 * 40 * 40 * 40; // 8 particles per cell at unit inflow speed
      sc.subcells = 1;
      const auto runs = obstacle_comparison(sc, res, t);
      write_obstacle_png(args.file("obstacle_tunnel.png").string(), sc, runs);
    }
    t.print();
    res.write();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "obstacle_flow: %s\n", e.what());
    return 1;
  }
  return 0;
}
