#pragma once
// From the mesh module's tagged SimplicialComplex to an ElasticScene (thesis ch. 6: "first designing
// a single non-manifold geometric mesh, and then tagging simplices ... with model types").
//
// Tagged edges become rods, tagged triangles shells, tagged tets solids; the material id of each
// tagged simplex indexes the complex's material table, converted per model (rods: Y, nu, density
// and the elliptical cross-section `rod_radii`; shells: Y, nu, thickness, density; solids: Y, nu,
// density). Tagged edges are chained into rods: a chain runs through vertices where exactly two
// tagged edges of the same material meet and ends at rod ends, at junctions of valence > 2 (the
// rod-rod connections of the connect module) and where the material changes; a component of
// valence-2 vertices only is a closed loop.
#include <anydim/core/errors.hpp>
#include <anydim/elastic/scene.hpp>
#include <anydim/mesh/simplicial_complex.hpp>

#include <vector>

namespace anydim {

/// Converts the tagged simplices of `c` (see the header comment).
inline ElasticScene scene_from_mesh(const SimplicialComplex& c) {
  ElasticScene s;
  s.positions = c.positions();
  s.rod_materials.clear();
  s.shell_materials.clear();
  s.solid_materials.clear();
  for (const Material& m : c.material_table()) {
    RodMaterial r;
    r.young = m.young;
    r.poisson = m.poisson;
    r.density = m.density;
    r.cross_section = {m.rod_radii[0], m.rod_radii[1]};
    s.rod_materials.push_back(r);
    s.shell_materials.push_back(ShellMaterial{m.young, m.poisson, m.thickness, m.density, 1.0});
    s.solid_materials.push_back(SolidMaterial{m.young, m.poisson, m.density});
  }
  for (int id : c.tagged<2>()) {
    s.triangles.push_back(c.simplex<2>(id));
    s.triangle_materials.push_back(c.material<2>(id));
  }
  for (int id : c.tagged<3>()) {
    s.tets.push_back(c.simplex<3>(id));
    s.tet_materials.push_back(c.material<3>(id));
  }
  // rods: chain the tagged edges
  const std::vector<int> edges = c.tagged<1>();
  const int nv = c.vertex_count();
  std::vector<std::vector<int>> at(static_cast<std::size_t>(nv)); // tagged edges at each vertex
  for (int e : edges)
    for (int v : c.simplex<1>(e))
      at[static_cast<std::size_t>(v)].push_back(e);
  auto passes = [&](int v) { // a chain continues through v
    const auto& a = at[static_cast<std::size_t>(v)];
    return a.size() == 2 && c.material<1>(a[0]) == c.material<1>(a[1]);
  };
  std::vector<char> used(static_cast<std::size_t>(c.count<1>()), 0);
  auto other = [&](int e, int v) {
    const auto& s2 = c.simplex<1>(e);
    return s2[0] == v ? s2[1] : s2[0];
  };
  auto walk = [&](int start, int e, bool& closed) {
    std::vector<int> chain{start};
    int v = start;
    closed = false;
    while (true) {
      used[static_cast<std::size_t>(e)] = 1;
      v = other(e, v);
      if (v == start) { // back at the start: a loop, or a chain from a junction back to it
        closed = passes(start);
        if (!closed) chain.push_back(v);
        break;
      }
      chain.push_back(v);
      if (!passes(v)) break;
      const auto& a = at[static_cast<std::size_t>(v)];
      const int next = a[0] == e ? a[1] : a[0];
      if (used[static_cast<std::size_t>(next)]) break;
      e = next;
    }
    return chain;
  };
  auto add_rod = [&](std::vector<int> chain, bool closed, int material) {
    ElasticScene::Rod r;
    r.vertices = std::move(chain);
    r.closed = closed;
    r.material = material;
    s.rods.push_back(std::move(r));
  };
  for (int v = 0; v < nv; ++v) // open chains start at vertices the chains do not pass through
    if (!passes(v))
      for (int e : at[static_cast<std::size_t>(v)])
        if (!used[static_cast<std::size_t>(e)]) {
          bool closed = false;
          auto chain = walk(v, e, closed);
          add_rod(std::move(chain), closed, c.material<1>(e));
        }
  for (int e : edges) // what is left are closed loops
    if (!used[static_cast<std::size_t>(e)]) {
      bool closed = false;
      auto chain = walk(c.simplex<1>(e)[0], e, closed);
      if (!closed) raise<error>("scene_from_mesh: internal error chaining rod edge ", e);
      add_rod(std::move(chain), true, c.material<1>(e));
    }
  return s;
}

} // namespace anydim
