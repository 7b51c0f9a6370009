#pragma once
// Topological queries on a SimplicialComplex, written once over the simplex dimension K.
//
// With "K-simplices" meaning the K-simplices of one model (all, or only the tagged ones):
//   boundary_faces<K>      (K-1)-faces with exactly one incident K-simplex: the surface triangles of a
//                          solid (K = 3), the boundary edges of a shell (K = 2), rod ends (K = 1).
//   interior_faces<K>      (K-1)-faces with exactly two incident K-simplices.
//   non_manifold_faces<K>  (K-1)-faces with more than two: a fin edge shared by 3 triangles (K = 2),
//                          a rod junction vertex of valence 3+ (K = 1), an over-connected triangle.
//   non_manifold_vertices<K>  vertices whose incident K-simplices split into more than one fan
//                          (joined through (K-1)-faces containing the vertex): two cones touching at
//                          a tip. (For K = 1 these are the vertices of valence > 2.)
//   manifold_face_pairs<K> every (K-1)-face with exactly two incident K-simplices, with both: the
//                          hinge stencils of shell bending (K = 2, eq. 4.12) and the bending/twist
//                          stencils of a rod (K = 1, eq. 4.4-4.6).
//   is_maximal<K>, exported_simplices<K>  simplices in no higher simplex / what writers store.
//   embedded_simplices<J,K>, touching_vertices<J,K>  where tagged models share simplices / vertices.
//   extract_simplices<K>, euler_characteristic
//   components<K>          connected components through shared (K-1)-faces or through shared vertices.
//   orient_consistently<K> flips K-simplices so that neighbours across a manifold (K-1)-face induce
//                          opposite orientations on it; reports non-orientable components (a Moebius
//                          strip). For K = 3 inverted rest tets are found geometrically by validate().
#include <anydim/mesh/simplicial_complex.hpp>

#include <limits>
#include <numeric>
#include <queue>
#include <type_traits>
#include <vector>

namespace anydim {

/// Which K-simplices a query looks at.
enum class SimplexFilter { all, tagged };

/// Which simplices count as neighbours in components<K>().
enum class Adjacency { through_faces, through_vertices };

namespace detail {
template <int K>
bool selected(const SimplicialComplex& c, int id, SimplexFilter f) {
  return f == SimplexFilter::all || c.is_tagged<K>(id);
}
/// Incident selected K-simplices of (K-1)-face j.
template <int K>
int selected_coface_count(const SimplicialComplex& c, int j, SimplexFilter f) {
  int n = 0;
  for (int k : c.cofaces<K - 1, K>(j))
    n += selected<K>(c, k, f) ? 1 : 0;
  return n;
}
template <int K>
std::vector<int> faces_with_count(const SimplicialComplex& c, SimplexFilter f, int lo, int hi) {
  std::vector<int> out;
  for (int j = 0; j < c.count<K - 1>(); ++j) {
    const int n = selected_coface_count<K>(c, j, f);
    if (n >= lo && n <= hi) out.push_back(j);
  }
  return out;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int root(int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  }
  void join(int a, int b) {
    a = root(a);
    b = root(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};
} // namespace detail

/// (K-1)-faces with exactly one incident (selected) K-simplex.
template <int K>
requires SimplexDimension<K> std::vector<int> boundary_faces(const SimplicialComplex& c,
                                                             SimplexFilter f = SimplexFilter::all) {
  return detail::faces_with_count<K>(c, f, 1, 1);
}
/// (K-1)-faces with exactly two incident (selected) K-simplices.
template <int K>
requires SimplexDimension<K> std::vector<int> interior_faces(const SimplicialComplex& c,
                                                             SimplexFilter f = SimplexFilter::all) {
  return detail::faces_with_count<K>(c, f, 2, 2);
}
/// (K-1)-faces with more than two incident (selected) K-simplices.
template <int K>
requires SimplexDimension<K> std::vector<int> non_manifold_faces(const SimplicialComplex& c,
                                                                 SimplexFilter f = SimplexFilter::all) {
  return detail::faces_with_count<K>(c, f, 3, std::numeric_limits<int>::max());
}
/// True when (K-1)-face j has exactly one incident (selected) K-simplex.
template <int K>
requires SimplexDimension<K>
bool is_boundary_face(const SimplicialComplex& c, int j, SimplexFilter f = SimplexFilter::all) {
  return detail::selected_coface_count<K>(c, j, f) == 1;
}

/// True when K-simplex id is a face of no higher-dimensional simplex (a free rod edge, a shell
/// triangle not on a tet, any tet).
template <int K>
requires SimplexDimension<K>
bool is_maximal(const SimplicialComplex& c, int id) {
  if constexpr (K == 3)
    return true;
  else if constexpr (K == 2)
    return c.coface_count<2, 3>(id) == 0;
  else
    return c.coface_count<1, 2>(id) == 0 && c.coface_count<1, 3>(id) == 0;
}

/// K-simplices that are tagged or maximal: what a file writer must store so that reading it back
/// gives the same complex and tags.
template <int K>
requires SimplexDimension<K> std::vector<int> exported_simplices(const SimplicialComplex& c) {
  std::vector<int> out;
  for (int id = 0; id < c.count<K>(); ++id)
    if (c.is_tagged<K>(id) || is_maximal<K>(c, id)) out.push_back(id);
  return out;
}

/// Tagged J-simplices that are faces of at least one tagged K-simplex (J < K): rods embedded along
/// shell edges (1, 2) or tet edges (1, 3), shells on tet faces (2, 3) -- the curve and surface
/// connections of thesis ch. 5 are found from these.
template <int J, int K>
requires SimplexDimension<J> && SimplexDimension<K> &&
    (J < K) std::vector<int> embedded_simplices(const SimplicialComplex& c) {
  std::vector<int> out;
  for (int id : c.tagged<J>())
    for (int k : c.cofaces<J, K>(id))
      if (c.is_tagged<K>(k)) {
        out.push_back(id);
        break;
      }
  return out;
}

/// Vertices of at least one tagged J-simplex and at least one tagged K-simplex (J <= K; with J == K
/// every vertex of a tagged K-simplex): where two models meet (point connections, thesis ch. 5).
template <int J, int K>
requires SimplexDimension<J> && SimplexDimension<K> &&
    (J <= K) std::vector<int> touching_vertices(const SimplicialComplex& c) {
  std::vector<int> out;
  for (int v = 0; v < c.vertex_count(); ++v) {
    auto any_tagged = [&]<int M>(std::integral_constant<int, M>) {
      for (int s : c.cofaces<0, M>(v))
        if (c.is_tagged<M>(s)) return true;
      return false;
    };
    if (any_tagged(std::integral_constant<int, J>{}) && any_tagged(std::integral_constant<int, K>{}))
      out.push_back(v);
  }
  return out;
}

/// The K-simplices `ids` of c as a complex of their own, with vertices renumbered compactly
/// (vertex_of[new] = old id) and materials and tags carried over.
struct Submesh {
  SimplicialComplex mesh;
  std::vector<int> vertex_of;
};
template <int K>
requires SimplexDimension<K> Submesh extract_simplices(const SimplicialComplex& c,
                                                       const std::vector<int>& ids) {
  Submesh out;
  for (const auto& m : c.material_table())
    out.mesh.add_material(m);
  std::vector<int> fresh(static_cast<std::size_t>(c.vertex_count()), -1);
  for (int id : ids) {
    Simplex<K> s = c.simplex<K>(id);
    for (auto& v : s) {
      int& n = fresh[static_cast<std::size_t>(v)];
      if (n < 0) {
        n = out.mesh.add_vertex(c.position(v));
        out.vertex_of.push_back(v);
      }
      v = n;
    }
    const int nid = out.mesh.add<K>(s);
    if (c.is_tagged<K>(id)) out.mesh.tag<K>(nid, c.material<K>(id));
  }
  return out;
}

/// Euler characteristic V - E + F - T of the complex (every simplex counted once).
inline int euler_characteristic(const SimplicialComplex& c) {
  return c.vertex_count() - c.count<1>() + c.count<2>() - c.count<3>();
}

/// A (K-1)-face shared by exactly two K-simplices; `local[i]` is the face's position in
/// faces<K, K-1>(simplex[i]). For K >= 2 that is the local vertex of simplex[i] opposite the face
/// (the hinge's wing vertex simplex<K>(simplex[i])[local[i]] for K = 2); for K = 1 it is the shared
/// vertex's position in edge simplex[i] (0: its tail, 1: its head).
struct FacePair {
  int face;
  std::array<int, 2> simplex;
  std::array<int, 2> local;
};

template <int K>
requires SimplexDimension<K> std::vector<FacePair> manifold_face_pairs(const SimplicialComplex& c,
                                                                       SimplexFilter f = SimplexFilter::all) {
  std::vector<FacePair> out;
  for (int j = 0; j < c.count<K - 1>(); ++j) {
    FacePair p{j, {-1, -1}, {-1, -1}};
    int n = 0;
    for (int k : c.cofaces<K - 1, K>(j)) {
      if (!detail::selected<K>(c, k, f)) continue;
      if (n < 2) {
        p.simplex[static_cast<std::size_t>(n)] = k;
        const auto fs = c.faces<K, K - 1>(k);
        for (int i = 0; i <= K; ++i)
          if (fs[static_cast<std::size_t>(i)] == j) p.local[static_cast<std::size_t>(n)] = i;
      }
      ++n;
    }
    if (n == 2) out.push_back(p);
  }
  return out;
}

/// Connected components of the (selected) K-simplices.
struct Components {
  std::vector<int> of; // component id per K-simplex, -1 for unselected ones
  int count = 0;
  /// Ids of the simplices in component i.
  [[nodiscard]] std::vector<int> members(int i) const {
    std::vector<int> out;
    for (std::size_t k = 0; k < of.size(); ++k)
      if (of[k] == i) out.push_back(static_cast<int>(k));
    return out;
  }
};

template <int K>
requires SimplexDimension<K> Components components(const SimplicialComplex& c,
                                                   SimplexFilter f = SimplexFilter::tagged,
                                                   Adjacency adj = Adjacency::through_faces) {
  const int n = c.count<K>();
  detail::UnionFind uf(n);
  auto join_rows = [&](std::span<const int> row) {
    int first = -1;
    for (int k : row) {
      if (!detail::selected<K>(c, k, f)) continue;
      if (first < 0)
        first = k;
      else
        uf.join(first, k);
    }
  };
  if (adj == Adjacency::through_faces)
    for (int j = 0; j < c.count<K - 1>(); ++j)
      join_rows(c.cofaces<K - 1, K>(j));
  else
    for (int v = 0; v < c.vertex_count(); ++v)
      join_rows(c.cofaces<0, K>(v));
  Components out;
  out.of.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  for (int k = 0; k < n; ++k) {
    if (!detail::selected<K>(c, k, f)) continue;
    int& l = label[static_cast<std::size_t>(uf.root(k))];
    if (l < 0) l = out.count++;
    out.of[static_cast<std::size_t>(k)] = l;
  }
  return out;
}

/// Vertices whose incident (selected) K-simplices form more than one fan, joined through the
/// (K-1)-faces that contain the vertex.
template <int K>
requires SimplexDimension<K> std::vector<int> non_manifold_vertices(const SimplicialComplex& c,
                                                                    SimplexFilter f = SimplexFilter::all) {
  std::vector<int> out;
  for (int v = 0; v < c.vertex_count(); ++v) {
    if constexpr (K == 1) {
      int n = 0;
      for (int e : c.cofaces<0, 1>(v))
        n += detail::selected<1>(c, e, f) ? 1 : 0;
      if (n > 2) out.push_back(v);
    } else {
      std::vector<int> star;
      for (int k : c.cofaces<0, K>(v))
        if (detail::selected<K>(c, k, f)) star.push_back(k);
      if (star.size() < 2) continue;
      detail::UnionFind uf(static_cast<int>(star.size()));
      auto pos = [&](int k) {
        return static_cast<int>(std::lower_bound(star.begin(), star.end(), k) - star.begin());
      };
      for (std::size_t a = 0; a < star.size(); ++a)
        for (int face : c.faces<K, K - 1>(star[a])) {
          const auto& fv = c.simplex<K - 1>(face);
          if (std::find(fv.begin(), fv.end(), v) == fv.end()) continue;
          for (int k : c.cofaces<K - 1, K>(face))
            if (k != star[a] && detail::selected<K>(c, k, f)) uf.join(static_cast<int>(a), pos(k));
        }
      int roots = 0;
      for (int a = 0; a < static_cast<int>(star.size()); ++a)
        roots += uf.root(a) == a ? 1 : 0;
      if (roots > 1) out.push_back(v);
    }
  }
  return out;
}

/// Result of orient_consistently<K>().
struct OrientationReport {
  int components = 0;              // components through manifold (K-1)-faces
  std::vector<int> flipped;        // K-simplices whose orientation was reversed
  std::vector<int> non_orientable; // component ids with no consistent orientation
  Components component_of;         // which component each K-simplex is in
};

/// Flips (selected) K-simplices so that, within each component joined through manifold (K-1)-faces
/// (exactly two selected cofaces), neighbours induce opposite orientations on their shared face. The
/// lowest-id simplex of each component keeps its orientation. Non-manifold faces do not propagate.
template <int K>
requires SimplexDimension<K> OrientationReport orient_consistently(SimplicialComplex& c,
                                                                   SimplexFilter f = SimplexFilter::tagged) {
  const int n = c.count<K>();
  OrientationReport rep;
  rep.component_of.of.assign(static_cast<std::size_t>(n), -1);
  std::vector<signed char> flip(static_cast<std::size_t>(n), 0);
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (int start = 0; start < n; ++start) {
    if (seen[static_cast<std::size_t>(start)] || !detail::selected<K>(c, start, f)) continue;
    const int comp = rep.components++;
    bool orientable = true;
    std::queue<int> q;
    q.push(start);
    seen[static_cast<std::size_t>(start)] = 1;
    while (!q.empty()) {
      const int a = q.front();
      q.pop();
      rep.component_of.of[static_cast<std::size_t>(a)] = comp;
      const auto fs = c.faces<K, K - 1>(a);
      for (int i = 0; i <= K; ++i) {
        const int face = fs[static_cast<std::size_t>(i)];
        if (detail::selected_coface_count<K>(c, face, f) != 2) continue;
        int b = -1;
        for (int k : c.cofaces<K - 1, K>(face))
          if (k != a && detail::selected<K>(c, k, f)) b = k;
        int ib = 0;
        const auto fb = c.faces<K, K - 1>(b);
        while (fb[static_cast<std::size_t>(ib)] != face)
          ++ib;
        const int sa = c.induced_sign<K>(a, i) * (flip[static_cast<std::size_t>(a)] ? -1 : 1);
        const int sb0 = c.induced_sign<K>(b, ib);
        const bool want_flip = (sb0 == sa); // consistent iff opposite induced signs
        if (!seen[static_cast<std::size_t>(b)]) {
          seen[static_cast<std::size_t>(b)] = 1;
          flip[static_cast<std::size_t>(b)] = want_flip ? 1 : 0;
          q.push(b);
        } else if ((flip[static_cast<std::size_t>(b)] != 0) != want_flip) {
          orientable = false;
        }
      }
    }
    if (!orientable) rep.non_orientable.push_back(comp);
  }
  rep.component_of.count = rep.components;
  for (int k = 0; k < n; ++k)
    if (flip[static_cast<std::size_t>(k)]) {
      c.flip<K>(k);
      rep.flipped.push_back(k);
    }
  return rep;
}

} // namespace anydim
