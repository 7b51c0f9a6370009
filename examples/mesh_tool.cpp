// mesh_tool: read a mesh (OBJ, gmsh .msh, TetGen base name, .vtu, .ply), report its simplices, models,
// components, boundaries, non-manifold simplices and rest quality, validate it, and write a .vtu for
// ParaView. Without an input file it builds two thesis ch. 6 scenes in code (the nylon frisbee: a disk
// shell with a rod rim; the sandwich composite: a tet box with stiff shell layers on interior faces)
// and processes those.
//
//   mesh_tool [input] [--out DIR] [--tag-all]       --tag-all: tag every maximal simplex, material 0
#include <anydim/mesh.hpp>

#include "harness.hpp"

#include <cstdio>
#include <filesystem>

using namespace anydim;

namespace {

SimplicialComplex read_any(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  if (ext == ".obj") return read_obj(path);
  if (ext == ".msh") return read_msh(path);
  if (ext == ".vtu") return read_vtu(path).mesh;
  if (ext == ".ply") return read_ply(path);
  if (ext == ".node" || ext == ".ele") return read_tetgen(path.substr(0, path.size() - ext.size()));
  if (std::filesystem::exists(path + ".node")) return read_tetgen(path);
  raise<io_error>(path, ": unknown mesh format (use .obj, .msh, .vtu, .ply or a TetGen base name)");
}

template <int K>
void report_dimension(const SimplicialComplex& c, bench::Table& t, bench::Results& res,
                      const std::string& scene) {
  double qmin = 1e300;
  for (int id = 0; id < c.count<K>(); ++id)
    qmin = std::min(qmin, simplex_quality<K>(c, id));
  const auto comps = components<K>(c, SimplexFilter::tagged);
  const auto bnd = boundary_faces<K>(c, SimplexFilter::tagged);
  const auto nm = non_manifold_faces<K>(c, SimplexFilter::tagged);
  t.row({scene, simplex_name(K), std::to_string(c.count<K>()), std::to_string(c.tagged<K>().size()),
         std::to_string(comps.count), std::to_string(bnd.size()), std::to_string(nm.size()),
         c.count<K>() ? bench::fmt(qmin, "%.3f") : "-"});
  const std::string key = scene + "_" + simplex_name(K);
  res.set(key + "_count", c.count<K>());
  res.set(key + "_tagged", static_cast<double>(c.tagged<K>().size()));
  res.set(key + "_components", comps.count);
  if (c.count<K>()) res.set(key + "_min_quality", qmin);
}

void process(const std::string& scene, const SimplicialComplex& c, bench::Args& args, bench::Results& res) {
  std::printf(
      "\n== %s: %d vertices, %d edges, %d triangles, %d tets, %d materials, Euler characteristic %d\n",
      scene.c_str(), c.vertex_count(), c.count<1>(), c.count<2>(), c.count<3>(), c.material_count(),
      euler_characteristic(c));
  bench::Table t({"scene", "simplex", "count", "tagged", "components", "boundary faces", "non-manifold faces",
                  "min quality"});
  report_dimension<1>(c, t, res, scene);
  report_dimension<2>(c, t, res, scene);
  report_dimension<3>(c, t, res, scene);
  t.print();
  std::printf("rods embedded in shells: %zu edges, in solids: %zu; shells on solids: %zu triangles\n",
              embedded_simplices<1, 2>(c).size(), embedded_simplices<1, 3>(c).size(),
              embedded_simplices<2, 3>(c).size());
  std::printf("vertices where rods meet shells: %zu, rods meet solids: %zu, shells meet solids: %zu\n",
              touching_vertices<1, 2>(c).size(), touching_vertices<1, 3>(c).size(),
              touching_vertices<2, 3>(c).size());
  const auto problems = check_mesh(c);
  res.set(scene + "_problems", static_cast<double>(problems.size()));
  if (problems.empty()) std::printf("validation: no problems\n");
  for (std::size_t i = 0; i < std::min<std::size_t>(problems.size(), 10); ++i)
    std::printf("  %s\n", problems[i].message.c_str());
  const auto out = args.file(scene + ".vtu").string();
  write_vtu(out, c);
  std::printf("wrote %s\n", out.c_str());
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "mesh_tool");
  bench::Results res(args);
  try {
    std::vector<std::string> inputs;
    for (const auto& a : args.rest)
      if (a.rfind("--", 0) != 0) inputs.push_back(a);
    if (!inputs.empty()) {
      for (const auto& in : inputs) {
        auto c = read_any(in);
        if (args.has("--tag-all")) {
          if (c.material_count() == 0) c.add_material({});
          auto tag_maximal = [&]<int K>(std::integral_constant<int, K>) {
            for (int id = 0; id < c.count<K>(); ++id)
              if (is_maximal<K>(c, id) && !c.is_tagged<K>(id)) c.tag<K>(id, 0);
          };
          tag_maximal(std::integral_constant<int, 1>{});
          tag_maximal(std::integral_constant<int, 2>{});
          tag_maximal(std::integral_constant<int, 3>{});
        }
        process(std::filesystem::path(in).stem().string(), c, args, res);
      }
    } else {
      // Nylon frisbee (thesis Fig. 6.3, Table 6.1: 289 vertices, 512 shell faces, 64 rod edges).
      Material nylon;
      nylon.name = "nylon";
      nylon.young = 1e6;
      nylon.thickness = 5e-4;
      auto frisbee = make_disk_shell(0.15, 16, {nylon, true});
      Material rubber;
      rubber.name = "rubber rim";
      rubber.young = 1e7;
      rubber.rod_radii = {3e-3, 3e-3};
      const int rim = frisbee.add_material(rubber);
      for (int e : boundary_faces<2>(frisbee))
        frisbee.tag<1>(e, rim);
      process("frisbee", frisbee, args, res);

      // Sandwich composite (Fig. 6.6): soft solid with stiff shells on two layers of interior faces.
      const int n = args.quick ? 4 : 8;
      Material soft;
      soft.name = "soft solid";
      soft.young = 1e4;
      auto sandwich =
          make_box_solid(Vec3(0, 0, 0), Vec3(0.4, 0.1, 0.1), {4 * n, n, n}, BoxSplit::six, {soft, true});
      Material stiff;
      stiff.name = "stiff layer";
      stiff.young = 1e8;
      stiff.thickness = 1e-3;
      const int layer = sandwich.add_material(stiff);
      for (int t = 0; t < sandwich.count<2>(); ++t) {
        bool on_layer = true;
        const double z0 = sandwich.position(sandwich.simplex<2>(t)[0]).z();
        for (int v : sandwich.simplex<2>(t))
          on_layer = on_layer && std::abs(sandwich.position(v).z() - z0) < 1e-12;
        const double depth = z0 / 0.1;
        if (on_layer && (std::abs(depth - 0.25) < 1e-9 || std::abs(depth - 0.75) < 1e-9))
          sandwich.tag<2>(t, layer);
      }
      process("sandwich", sandwich, args, res);
    }
  } catch (const anydim::error& e) {
    std::fprintf(stderr, "mesh_tool: %s\n", e.what());
    return 1;
  }
  res.write();
  return 0;
}
