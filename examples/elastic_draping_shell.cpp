// A square shell (Gingold membrane eq. 4.11 + hinge bending eq. 4.12) hanging from two corners drapes
// under gravity. Writes VTU frames (triangles with velocity) and a JSON summary.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/io/vtu.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "harness.hpp"

#include <cstdio>

using namespace anydim;

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "elastic_draping_shell");
  const int n = args.quick ? 16 : 32, frames = args.quick ? 12 : 48;
  GenerateOptions go;
  go.material.young = 1e6;
  go.material.poisson = 0.3;
  go.material.thickness = 1e-3;
  go.material.density = 300.0;
  SimplicialComplex mesh = make_rectangle_shell(0.6, 0.6, n, n, go);
  auto model = build_model<ShellParts>(scene_from_mesh(mesh));
  IntegratorOptions opt;
  opt.dt = 1.0 / 24.0;
  opt.mass_damping = 0.5;
  opt.newton_tolerance = 1e-5;
  ImplicitEuler<decltype(model)> sim(model, opt);
  sim.pin_vertex(0);
  sim.pin_vertex(n);
  bench::Results res(args);
  double t = 0;
  long newton = 0;
  for (int f = 0; f <= frames; ++f) {
    if (f % 6 == 0) {
      std::vector<Vec3> x(mesh.vertex_count()), v(mesh.vertex_count());
      for (int i = 0; i < mesh.vertex_count(); ++i) {
        x[i] = sim.position(i);
        v[i] = sim.velocity().segment<3>(3 * i);
      }
      write_vtu(args.file("elastic_draping_shell_" + std::to_string(f) + ".vtu").string(), mesh,
                {VertexField::vector("velocity", v)}, x);
    }
    if (f < frames) t += time_call([&] { newton += sim.step().newton.iterations; });
  }
  double zmin = 1e9;
  for (int i = 0; i < mesh.vertex_count(); ++i)
    zmin = std::min(zmin, sim.position(i).z());
  std::printf("draping shell, %d triangles: lowest point %.4f m, %.4f s per frame, %.1f Newton iterations "
              "per frame\n",
              2 * n * n, zmin, t / frames, static_cast<double>(newton) / frames);
  res.set("triangles", 2 * n * n);
  res.set("frames", frames);
  res.set("lowest_z_m", zmin);
  res.set("s_per_frame", t / frames);
  res.set("newton_per_frame", static_cast<double>(newton) / frames);
  res.write();
  return 0;
}
