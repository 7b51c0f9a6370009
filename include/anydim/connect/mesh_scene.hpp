#pragma once
// The elastic scene of a tagged mesh (elastic/from_mesh.hpp: scene_from_mesh) together with the maps
// the connection builder needs: which rod edge (angle DOF, RodFrames index) each mesh edge became,
// and which scene rod each rod component is. The elastic module chains rods exactly where the
// classification cuts rod components (junctions of valence 3+ and material changes; classify.hpp),
// so every rod component is one scene rod; this is checked.
//
//   MeshScene s = mesh_scene(mesh, list.components);
//   s.scene              ElasticScene (positions = mesh vertices, same ids)
//   s.rod_edge_of[e]     rod edge index of mesh edge e, or -1
//   s.rod_of_component[k] scene rod of rod component k, or -1
#include <anydim/connect/classify.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/elastic/from_mesh.hpp>
#include <anydim/elastic/scene.hpp>
#include <anydim/mesh/simplicial_complex.hpp>

#include <vector>

namespace anydim {

struct MeshScene {
  ElasticScene scene;
  std::vector<int> rod_edge_of;      // mesh edge id -> rod edge index, -1 for non-rod edges
  std::vector<int> rod_of_component; // component id -> rod index in scene.rods, -1 for non-rods
};

/// The elastic scene of `c` and its rod maps (header comment).
inline MeshScene mesh_scene(const SimplicialComplex& c, const MeshComponents& comps) {
  MeshScene out;
  out.scene = scene_from_mesh(c);
  out.rod_edge_of.assign(static_cast<std::size_t>(c.count<1>()), -1);
  out.rod_of_component.assign(comps.list.size(), -1);
  int first = 0;
  for (std::size_t r = 0; r < out.scene.rods.size(); ++r) {
    const auto& rod = out.scene.rods[r];
    const int n = static_cast<int>(rod.vertices.size()), ne = ElasticScene::edge_count(rod);
    int comp = -1;
    for (int k = 0; k < ne; ++k) {
      const int e = c.find<1>(
          {rod.vertices[static_cast<std::size_t>(k)], rod.vertices[static_cast<std::size_t>((k + 1) % n)]});
      if (e < 0) raise<error>("mesh_scene: rod ", r, " has no mesh edge at step ", k);
      out.rod_edge_of[static_cast<std::size_t>(e)] = first + k;
      const int ce = comps.of_edge[static_cast<std::size_t>(e)];
      if (comp < 0) comp = ce;
      if (ce != comp || ce < 0)
        raise<error>("mesh_scene: rod ", r, " of the elastic scene spans rod components ", comp, " and ", ce,
                     " of the classification (they must cut rods at the same vertices)");
    }
    if (comp >= 0) out.rod_of_component[static_cast<std::size_t>(comp)] = static_cast<int>(r);
    first += ne;
  }
  return out;
}

} // namespace anydim
