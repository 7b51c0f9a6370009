#pragma once
// Conforming unions of complexes: weld coincident vertices so that separately generated parts share
// simplices (a rod meeting a shell at a vertex, a rod along a shell's boundary edges, a shell lying on
// a solid's face). This is how the single non-manifold mesh of a thesis ch. 6 scene is built in code.
//
//   std::vector<int> map = merge_into(a, b, tol);  // adds b to a; map[v] = a's id of b's vertex v
//   SimplicialComplex u = merge(a, b, tol);
//
// A vertex of b within tol (absolute) of a vertex of a becomes that vertex; b's simplices are then
// added through SimplicialComplex::add, so coincident simplices are found rather than duplicated.
// b's materials are appended to a's table and b's tags remapped; a simplex tagged in both with
// different materials is an input_error (the two parts disagree about what that element is).
// Welding only joins coincident vertices: a vertex of b lying on an edge of a (a T-junction) stays
// unjoined and validate_mesh reports it as non-conforming.
#include <anydim/mesh/detail/point_hash.hpp>
#include <anydim/mesh/simplicial_complex.hpp>

#include <vector>

namespace anydim {

namespace detail {
template <int K>
void merge_simplices(SimplicialComplex& a, const SimplicialComplex& b, const std::vector<int>& vmap,
                     int material_offset) {
  for (int id = 0; id < b.count<K>(); ++id) {
    Simplex<K> s = b.simplex<K>(id);
    for (auto& v : s)
      v = vmap[static_cast<std::size_t>(v)];
    for (int i = 0; i <= K; ++i)
      for (int j = 0; j < i; ++j)
        if (s[static_cast<std::size_t>(i)] == s[static_cast<std::size_t>(j)])
          raise<input_error>("merge: ", b.describe<K>(id),
                             " collapses when welding (two of its vertices are within "
                             "the weld tolerance of the same vertex)");
    const int nid = a.add<K>(s);
    const int mb = b.material<K>(id);
    if (mb < 0) continue;
    const int m = mb + material_offset;
    const int ma = a.material<K>(nid);
    if (ma >= 0 && ma != m)
      raise<input_error>("merge: ", a.describe<K>(nid), " is tagged with material ", ma,
                         " in the first complex and with material ", m, " (", b.describe<K>(id),
                         " of the second)");
    a.tag<K>(nid, m);
  }
}
} // namespace detail

/// Adds b to a, welding every vertex of b that lies within weld_tolerance of a vertex of a.
/// Returns the id in a of each vertex of b.
inline std::vector<int> merge_into(SimplicialComplex& a, const SimplicialComplex& b, double weld_tolerance) {
  if (!(weld_tolerance >= 0))
    raise<input_error>("merge: weld tolerance must be >= 0 (got ", weld_tolerance, ")");
  detail::PointHash grid(std::max(weld_tolerance, 1e-300));
  for (int v = 0; v < a.vertex_count(); ++v)
    grid.insert(a.position(v), v);
  std::vector<int> vmap(static_cast<std::size_t>(b.vertex_count()));
  for (int v = 0; v < b.vertex_count(); ++v) {
    const Vec3& p = b.position(v);
    int best = -1;
    double best_d = weld_tolerance;
    grid.for_each_near(p, weld_tolerance, [&](int w) {
      const double d = (a.position(w) - p).norm();
      if (d < best_d || (d == best_d && (best < 0 || w < best))) {
        best = w;
        best_d = d;
      }
    });
    vmap[static_cast<std::size_t>(v)] = best >= 0 ? best : a.add_vertex(p);
  }
  const int offset = a.material_count();
  for (const auto& m : b.material_table())
    a.add_material(m);
  detail::merge_simplices<3>(a, b, vmap, offset);
  detail::merge_simplices<2>(a, b, vmap, offset);
  detail::merge_simplices<1>(a, b, vmap, offset);
  return vmap;
}

/// The conforming union of a and b (see merge_into).
inline SimplicialComplex merge(const SimplicialComplex& a, const SimplicialComplex& b,
                               double weld_tolerance) {
  SimplicialComplex out = a;
  merge_into(out, b, weld_tolerance);
  return out;
}

} // namespace anydim
