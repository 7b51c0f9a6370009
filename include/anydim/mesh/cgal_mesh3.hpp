#pragma once
// Tetrahedral meshes from CGAL Mesh_3 (requires anydim::cgal, i.e. ANYDIM_HAS_CGAL): of an implicit
// solid (ImplicitFunction, negative inside) or of the interior of a closed, consistently oriented
// triangle surface. Kept out of <anydim/mesh.hpp>: a translation unit including it takes about a
// minute and 3-4 GB to compile.
//
//   SimplicialComplex mesh_implicit(f, center, bounding_radius, Mesh3Sizing, GenerateOptions = {});
//   SimplicialComplex mesh_surface_interior(closed_surface, Mesh3Sizing, GenerateOptions = {});
// The result holds the tets of the complex (positively oriented, tagged with material 0 unless
// options.tag is false) and only the vertices they use.
#include <anydim/mesh/generate.hpp>
#include <anydim/mesh/implicit_concepts.hpp>
#include <anydim/mesh/simplicial_complex.hpp>
#include <anydim/mesh/topology.hpp>

namespace anydim {

/// Mesh_3 criteria (CGAL names): sizes are absolute lengths; <= 0 means "no bound".
struct Mesh3Sizing {
  double facet_angle = 25;            // lower bound on surface triangle angles [degrees] (<= 30 terminates)
  double facet_size = 0.1;            // upper bound on surface Delaunay ball radii
  double facet_distance = 0.01;       // upper bound on surface approximation error (centre-to-surface)
  double cell_radius_edge_ratio = 3;  // upper bound on circumradius / shortest edge (>= 2 terminates)
  double cell_size = 0.1;             // upper bound on tet circumradii
  bool perturb = true;                // sliver perturbation after refinement
  bool exude = true;                  // sliver exudation after refinement
  double relative_error_bound = 1e-6; // implicit surface location accuracy (relative to the bounding radius)
};

} // namespace anydim

#if defined(ANYDIM_HAS_CGAL)

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_3.h>
#include <CGAL/Surface_mesh.h>

#include <map>

namespace anydim {

namespace detail {
using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;

template <class C3t3>
SimplicialComplex c3t3_to_complex(const C3t3& c3t3, const GenerateOptions& o) {
  auto c = start_mesh(o);
  std::map<typename C3t3::Vertex_handle, int> id;
  auto vertex = [&](typename C3t3::Vertex_handle v) {
    auto [it, fresh] = id.try_emplace(v, c.vertex_count());
    if (fresh) {
      const auto& p = v->point();
      c.add_vertex(Vec3(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
    }
    return it->second;
  };
  for (auto cell = c3t3.cells_in_complex_begin(); cell != c3t3.cells_in_complex_end(); ++cell) {
    Tet t{vertex(cell->vertex(0)), vertex(cell->vertex(1)), vertex(cell->vertex(2)), vertex(cell->vertex(3))};
    Eigen::Matrix3d E;
    for (int a = 0; a < 3; ++a)
      E.col(a) = c.position(t[static_cast<std::size_t>(a) + 1]) - c.position(t[0]);
    if (E.determinant() < 0) std::swap(t[2], t[3]); // CGAL cells are positive already; make sure
    add_tagged<3>(c, t, o);
  }
  return c;
}

template <class Domain>
SimplicialComplex run_mesh3(const Domain& domain, const Mesh3Sizing& s, const GenerateOptions& o) {
  using Tr = typename CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
  using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
  using Criteria = CGAL::Mesh_criteria_3<Tr>;
  namespace params = CGAL::parameters;
  auto bound = [](double v) { return v > 0 ? v : 0.0; }; // CGAL: 0 = no bound
  const Criteria criteria(params::facet_angle = s.facet_angle, params::facet_size = bound(s.facet_size),
                          params::facet_distance = bound(s.facet_distance),
                          params::cell_radius_edge_ratio = bound(s.cell_radius_edge_ratio),
                          params::cell_size = bound(s.cell_size));
  C3t3 c3t3;
  if (s.perturb && s.exude)
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria);
  else if (s.perturb)
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_exude());
  else if (s.exude)
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_perturb());
  else
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_perturb(), params::no_exude());
  SimplicialComplex out = c3t3_to_complex(c3t3, o);
  if (out.count<3>() == 0) raise<input_error>("Mesh_3 produced no tets (empty domain or sizing too coarse)");
  return out;
}
} // namespace detail

/// Tets of the solid {x : f(x) < 0} inside the ball (center, bounding_radius), which must contain it
/// and whose centre must be inside (CGAL's implicit-domain requirement: f(center) < 0).
template <ImplicitFunction F>
SimplicialComplex mesh_implicit(const F& f, const Vec3& center, double bounding_radius, const Mesh3Sizing& s,
                                const GenerateOptions& o = {}) {
  using K = detail::CgalKernel;
  if (!(bounding_radius > 0))
    raise<input_error>("mesh_implicit: bounding radius must be > 0 (got ", bounding_radius, ")");
  if (!(static_cast<double>(f(center)) < 0))
    raise<input_error>("mesh_implicit: the bounding sphere's centre (", center.transpose(),
                       ") must be inside the solid (f = ", static_cast<double>(f(center)), ")");
  auto fn = [&f](const K::Point_3& p) { return K::FT(static_cast<double>(f(Vec3(p.x(), p.y(), p.z())))); };
  using Domain = CGAL::Labeled_mesh_domain_3<K>;
  namespace params = CGAL::parameters;
  const Domain domain = Domain::create_implicit_mesh_domain(
      fn, K::Sphere_3(K::Point_3(center[0], center[1], center[2]), bounding_radius * bounding_radius),
      params::relative_error_bound = s.relative_error_bound);
  return detail::run_mesh3(domain, s, o);
}

/// Tets filling the inside of a closed, consistently oriented triangle surface (its triangles; edges
/// and tets of `surface` are ignored). A template only so that a TU including this header compiles
/// CGAL's polyhedral Mesh_3 when it calls it (docs/compile_cost.md: eager instantiation).
template <class = void>
SimplicialComplex mesh_surface_interior(const SimplicialComplex& surface, const Mesh3Sizing& s,
                                        const GenerateOptions& o = {}) {
  using K = detail::CgalKernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  const auto open = boundary_faces<2>(surface, SimplexFilter::all);
  if (!open.empty())
    raise<input_error>(
        "mesh_surface_interior: the surface is not closed: ", surface.describe<1>(open.front()),
        " has a single triangle (", open.size(), " such edges)");
  const auto bad = non_manifold_faces<2>(surface, SimplexFilter::all);
  if (!bad.empty())
    raise<input_error>("mesh_surface_interior: ", surface.describe<1>(bad.front()), " is non-manifold");
  for (const auto& p : manifold_face_pairs<2>(surface, SimplexFilter::all))
    if (surface.induced_sign<2>(p.simplex[0], p.local[0]) ==
        surface.induced_sign<2>(p.simplex[1], p.local[1]))
      raise<input_error>("mesh_surface_interior: ", surface.describe<2>(p.simplex[0]), " and ",
                         surface.describe<2>(p.simplex[1]),
                         " are inconsistently oriented (orient_consistently<2>)");
  Mesh m;
  std::vector<Mesh::Vertex_index> vi;
  for (const auto& x : surface.positions())
    vi.push_back(m.add_vertex(K::Point_3(x[0], x[1], x[2])));
  for (const auto& t : surface.simplices<2>())
    if (m.add_face(vi[static_cast<std::size_t>(t[0])], vi[static_cast<std::size_t>(t[1])],
                   vi[static_cast<std::size_t>(t[2])]) == Mesh::null_face())
      raise<input_error>("mesh_surface_interior: CGAL rejected triangle (", t[0], " ", t[1], " ", t[2], ")");
  using Domain = CGAL::Polyhedral_mesh_domain_3<Mesh, K>;
  const Domain domain(m);
  return detail::run_mesh3(domain, s, o);
}

} // namespace anydim

#endif // ANYDIM_HAS_CGAL
