// A St. Venant-Kirchhoff block (eq. 4.10) of 600 tets falls onto a ground plane (penalty contact)
// and comes to rest. Writes VTU frames (tets with velocity) and a JSON summary.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/io/vtu.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

#include "harness.hpp"

#include <algorithm>
#include <cstdio>

using namespace anydim;

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "elastic_falling_block");
  const int frames = args.quick ? 24 : 72;
  GenerateOptions go;
  go.material.young = 5e4;
  go.material.poisson = 0.3;
  go.material.density = 500.0;
  SimplicialComplex mesh =
      make_box_solid(Vec3(-0.1, -0.1, 0.1), Vec3(0.1, 0.1, 0.26), {5, 5, 4}, BoxSplit::six, go);
  auto model = build_model<SolidParts>(scene_from_mesh(mesh));
  IntegratorOptions opt;
  opt.dt = 1.0 / 24.0;
  opt.mass_damping = 1.0;
  opt.ground = GroundPlane{};
  ImplicitEuler<decltype(model)> sim(model, opt);
  bench::Results res(args);
  double t = 0;
  for (int f = 0; f <= frames; ++f) {
    if (f % 4 == 0) {
      std::vector<Vec3> x(mesh.vertex_count()), v(mesh.vertex_count());
      for (int i = 0; i < mesh.vertex_count(); ++i) {
        x[i] = sim.position(i);
        v[i] = sim.velocity().segment<3>(3 * i);
      }
      write_vtu(args.file("elastic_falling_block_" + std::to_string(f) + ".vtu").string(), mesh,
                {VertexField::vector("velocity", v)}, x);
    }
    if (f < frames) t += time_call([&] { sim.step(); });
  }
  const double vmax = sim.velocity().cwiseAbs().maxCoeff();
  double zmin = 1e300; // the block's lowest vertex: on the ground (z = 0) up to the penalty's penetration
  for (int i = 0; i < mesh.vertex_count(); ++i)
    zmin = std::min(zmin, sim.position(i).z());
  std::printf("falling block, %zu tets: max speed %.2e m/s after %d frames, %.4f s per frame\n",
              model.term<0>().size(), vmax, frames, t / frames);
  res.set("tets", static_cast<double>(model.term<0>().size()));
  res.set("frames", frames);
  res.set("max_speed_end", vmax);
  res.set("lowest_z_end", zmin);
  res.set("s_per_frame", t / frames);
  res.write();
  return 0;
}
