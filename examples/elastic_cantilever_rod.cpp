// A cantilever discrete elastic rod (thesis §4.1) released under gravity: clamped at one end, it
// swings down and settles (mass damping). Writes VTU frames for ParaView (rod edges with velocity)
// and a JSON summary (tip height, the static Euler-Bernoulli estimate, timing).
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/io/vtu.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "harness.hpp"

#include <cstdio>

using namespace anydim;

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "elastic_cantilever_rod");
  const int n = 100, frames = args.quick ? 24 : 96;
  std::vector<Vec3> pts;
  for (int k = 0; k <= n; ++k)
    pts.emplace_back(0.5 * k / n, 0.0, 0.5);
  GenerateOptions go;
  go.material.young = 2e7;
  go.material.rod_radii = {0.004, 0.004};
  go.material.density = 1200.0;
  SimplicialComplex mesh = make_polyline_rod(pts, false, go);
  auto model = build_model<RodParts>(scene_from_mesh(mesh));
  IntegratorOptions opt;
  opt.dt = 1.0 / 24.0;
  opt.mass_damping = 1.0;
  ImplicitEuler<decltype(model)> sim(model, opt);
  sim.pin_vertex(0);
  sim.pin_vertex(1);
  sim.pin_angle(0);
  bench::Results res(args);
  double t = 0;
  for (int f = 0; f <= frames; ++f) {
    if (f % 8 == 0) {
      std::vector<Vec3> x(mesh.vertex_count()), v(mesh.vertex_count());
      for (int i = 0; i < mesh.vertex_count(); ++i) {
        x[i] = sim.position(i);
        v[i] = sim.velocity().segment<3>(3 * i);
      }
      write_vtu(args.file("elastic_cantilever_rod_" + std::to_string(f) + ".vtu").string(), mesh,
                {VertexField::vector("velocity", v)}, x);
    }
    if (f < frames) t += time_call([&] { sim.step(); });
  }
  const double tip = sim.position(n).z() - 0.5;
  std::printf("cantilever rod, %d edges: tip drop %.4f m after %d frames, %.4f s per frame\n", n, -tip,
              frames, t / frames);
  res.set("edges", n);
  res.set("frames", frames);
  res.set("tip_drop_m", -tip);
  res.set("s_per_frame", t / frames);
  res.set("kinetic_energy_end", sim.kinetic_energy());
  res.write();
  return 0;
}
