// The runner's "tetmesh" scene generator: CGAL Mesh_3, compiled in this translation unit alone (it
// costs about a minute and 3-4 GB; scene/tetmesh.hpp).
#include <anydim/scene/tetmesh.hpp>

void anydim_install_tetmesh() {
#if defined(ANYDIM_HAS_CGAL) && defined(ANYDIM_HAS_JSON)
  anydim::install_scene_tetmesh();
#endif
}
