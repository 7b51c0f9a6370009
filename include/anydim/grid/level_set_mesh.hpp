#pragma once
// A closed triangle mesh as a SignedDistance in 3D (thesis ch. 10 and §13.3: solid obstacles given
// as triangle meshes, e.g. the dragon): unsigned distance from a CGAL AABB tree of the triangles,
// sign from CGAL::Side_of_triangle_mesh (ray shooting with exact predicates). The original mesh is
// kept (mesh()): Curl-Flow's exact 3D boundaries (§12.3, eq. 12.10-12.11) need its vertices and
// closest points on it (closest_point()).
//
// Only with CGAL (ANYDIM_HAS_CGAL, target anydim::cgal). read_obj_triangles() needs nothing.
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace anydim {

/// An indexed triangle mesh (vertex positions, triangles as vertex index triples, 0-based).
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Reads the vertices ("v x y z") and faces ("f a b c ...", 1-based or negative relative indices,
/// "a/t/n" forms accepted; polygons are fan-triangulated) of a Wavefront OBJ file. Other records
/// are ignored. Throws io_error naming the file and line for a missing file, a malformed record or
/// an index out of range.
inline TriangleMesh read_obj_triangles(const std::string& path) {
  std::ifstream in(path);
  if (!in) raise<io_error>("read_obj_triangles: cannot open '", path, "'");
  TriangleMesh m;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag)) continue;
    if (tag == "v") {
      Vec3 p;
      if (!(s >> p[0] >> p[1] >> p[2]))
        raise<io_error>(path, ":", ln, ": malformed vertex record '", line, "'");
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(p[a])) raise<io_error>(path, ":", ln, ": vertex coordinate is not finite");
      m.vertices.push_back(p);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (s >> tok) {
        const std::string head = tok.substr(0, tok.find('/'));
        int k = 0;
        try {
          std::size_t used = 0;
          k = std::stoi(head, &used);
          if (used != head.size()) throw std::invalid_argument(head);
        } catch (const std::exception&) {
          raise<io_error>(path, ":", ln, ": malformed face index '", tok, "'");
        }
        const int nv = static_cast<int>(m.vertices.size());
        const int i = k > 0 ? k - 1 : nv + k;
        if (k == 0 || i < 0 || i >= nv)
          raise<io_error>(path, ":", ln, ": face index ", k, " out of range (", nv, " vertices so far)");
        idx.push_back(i);
      }
      if (idx.size() < 3) raise<io_error>(path, ":", ln, ": face with ", idx.size(), " vertices");
      for (std::size_t j = 1; j + 1 < idx.size(); ++j)
        m.triangles.push_back({idx[0], idx[j], idx[j + 1]});
    }
  }
  if (m.triangles.empty()) raise<io_error>("read_obj_triangles: '", path, "' has no faces");
  return m;
}

/// Throws input_error unless every edge of the mesh is shared by exactly two triangles with
/// opposite orientation (a closed, consistently oriented 2-manifold: inside/outside is defined).
inline void require_closed_oriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& f = m.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int a = f[static_cast<std::size_t>(k)], b = f[static_cast<std::size_t>((k + 1) % 3)];
      if (a < 0 || b < 0 || a >= static_cast<int>(m.vertices.size()) ||
          b >= static_cast<int>(m.vertices.size()))
        raise<input_error>("TriangleMesh: triangle ", t, " has a vertex index out of range");
      if (a == b)
        raise<input_error>("TriangleMesh: triangle ", t, " is degenerate (repeated vertex ", a, ")");
      if (++directed[{a, b}] > 1)
        raise<input_error>("TriangleMesh: directed edge (", a, ", ", b,
                           ") is used twice (non-manifold or inconsistently oriented)");
    }
  }
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first}))
      raise<input_error>("TriangleMesh: edge (", e.first, ", ", e.second,
                         ") has only one triangle (the mesh is not closed)");
}

} // namespace anydim

#if defined(ANYDIM_HAS_CGAL)
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <memory>

namespace anydim {

/// Signed distance to a closed triangle mesh (negative inside). Models SignedDistance (D = 3).
/// Queries are thread-safe (const AABB tree and side-of-mesh functor).
class MeshSignedDistance {
public:
  static constexpr int dimension = 3;
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  using Mesh = CGAL::Surface_mesh<Point>;
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  using Side = CGAL::Side_of_triangle_mesh<Mesh, Kernel>;

  /// Throws input_error for an open / non-manifold / inconsistently oriented mesh or NaN vertices.
  explicit MeshSignedDistance(TriangleMesh mesh) : tri_(std::move(mesh)), data_(std::make_unique<Data>()) {
    for (std::size_t v = 0; v < tri_.vertices.size(); ++v)
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(tri_.vertices[v][a]))
          raise<input_error>("MeshSignedDistance: vertex ", v, " is not finite");
    require_closed_oriented(tri_);
    std::vector<Mesh::Vertex_index> vi;
    vi.reserve(tri_.vertices.size());
    for (const auto& p : tri_.vertices)
      vi.push_back(data_->mesh.add_vertex(Point(p[0], p[1], p[2])));
    for (std::size_t t = 0; t < tri_.triangles.size(); ++t) {
      const auto& f = tri_.triangles[t];
      if (data_->mesh.add_face(vi[static_cast<std::size_t>(f[0])], vi[static_cast<std::size_t>(f[1])],
                               vi[static_cast<std::size_t>(f[2])]) == Mesh::null_face())
        raise<input_error>("MeshSignedDistance: triangle ", t, " makes the mesh non-manifold");
    }
    if (!CGAL::is_closed(data_->mesh))
      raise<input_error>("MeshSignedDistance: the triangle mesh is not closed");
    data_->tree.insert(faces(data_->mesh).first, faces(data_->mesh).second, data_->mesh);
    data_->tree.accelerate_distance_queries();
    data_->side = std::make_unique<Side>(data_->tree);
  }
  /// Reads an OBJ file (read_obj_triangles) and builds the distance.
  static MeshSignedDistance from_obj(const std::string& path) {
    return MeshSignedDistance(read_obj_triangles(path));
  }

  [[nodiscard]] double distance(const Vec3& x) const {
    const Point q(x[0], x[1], x[2]);
    const double d = std::sqrt(CGAL::to_double(data_->tree.squared_distance(q)));
    return (*data_->side)(q) == CGAL::ON_BOUNDED_SIDE ? -d : d;
  }
  [[nodiscard]] bool inside(const Vec3& x) const {
    return (*data_->side)(Point(x[0], x[1], x[2])) != CGAL::ON_UNBOUNDED_SIDE;
  }
  /// Closest point on the surface.
  [[nodiscard]] Vec3 closest_point(const Vec3& x) const {
    const Point c = data_->tree.closest_point(Point(x[0], x[1], x[2]));
    return Vec3(CGAL::to_double(c.x()), CGAL::to_double(c.y()), CGAL::to_double(c.z()));
  }
  /// The original triangle mesh (vertex and triangle order as given).
  [[nodiscard]] const TriangleMesh& mesh() const { return tri_; }
  [[nodiscard]] const Tree& tree() const { return data_->tree; }

private:
  struct Data { // heap-allocated: the tree refers to the mesh by address
    Mesh mesh;
    Tree tree;
    std::unique_ptr<Side> side;
  };
  TriangleMesh tri_;
  std::shared_ptr<Data> data_;
};

} // namespace anydim
#endif
