#pragma once
// Collision primitives of a SimplicialComplex (the one mixed mesh every model lives on): the
// boundary triangles of its tets (solids), its triangles that are faces of no tet (shells) and its
// edges that are faces of no triangle or tet (rods). A rod's radius is the larger semi-axis of its
// material's cross-section (Material::rod_radii) when the edge is tagged, else default_rod_radius.
// Components: connected through shared vertices (make_primitives' default).
#include <anydim/contact/primitives.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

#include <vector>

namespace anydim::contact {

inline Primitives primitives_from_complex(const SimplicialComplex& c, double default_rod_radius = 0) {
  std::vector<std::array<int, 3>> tris;
  for (int f : boundary_faces<3>(c))
    tris.push_back(c.simplex<2>(f));
  for (int t = 0; t < c.count<2>(); ++t)
    if (is_maximal<2>(c, t)) tris.push_back(c.simplex<2>(t));
  std::vector<std::array<int, 2>> rods;
  std::vector<double> radii;
  for (int e = 0; e < c.count<1>(); ++e)
    if (is_maximal<1>(c, e)) {
      rods.push_back(c.simplex<1>(e));
      const int m = c.material<1>(e);
      radii.push_back(m >= 0 ? c.material_at(m).rod_radii.maxCoeff() : default_rod_radius);
    }
  return make_primitives(c.vertex_count(), tris, rods, radii);
}

} // namespace anydim::contact
