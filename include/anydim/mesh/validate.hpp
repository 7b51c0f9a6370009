#pragma once
// Mesh validation with typed errors that say what and where (docs/design.md §3).
//
//   auto problems = check_mesh(c, opts);  // every problem found, in the order below
//   validate_mesh(c, opts);               // throws the typed error (mesh_defect<D>) for the first
//
// Checks, in order: non-finite coordinates; duplicate vertices (closer than duplicate_tolerance times
// the bounding-box diagonal); unreferenced vertices (in no simplex); tags naming a material that is not
// in the table; degenerate rest simplices (quality below min_quality, see quality.hpp, or an edge
// shorter than the duplicate tolerance); inverted rest tets (negative signed quality); non-conforming
// input: a vertex lying in the relative interior of a simplex it is not a vertex of (a T-junction on
// an edge, a vertex on a triangle or inside a tet). Tags on missing simplices are rejected when they
// are made (SimplicialComplex::tag, the readers' tag maps): missing_simplex_error.
#include <anydim/mesh/detail/point_hash.hpp>
#include <anydim/mesh/quality.hpp>
#include <anydim/mesh/simplicial_complex.hpp>

#include <Eigen/LU>

#include <string>
#include <vector>

namespace anydim {

struct ValidationOptions {
  double duplicate_tolerance = 1e-10; // relative to the bounding-box diagonal
  double min_quality = 1e-4;          // simplex_quality below this (in magnitude) is degenerate
  bool allow_unreferenced = false;
  bool check_orientation = true; // inverted rest tets are errors
  bool check_conformity = true;
  double conformity_tolerance = 1e-9; // distance (relative to the bbox diagonal) and barycentric margin
  std::size_t max_problems = 100;     // check_mesh stops collecting after this many
};

struct MeshProblem {
  MeshDefect defect;
  MeshLocation where;
  std::string message;
};

namespace detail {

template <int K>
void check_simplices(const SimplicialComplex& c, const ValidationOptions& o, double abs_tol,
                     std::vector<MeshProblem>& out) {
  for (int id = 0; id < c.count<K>() && out.size() < o.max_problems; ++id) {
    const double q = simplex_quality<K>(c, id);
    const double meas = c.rest_measure<K>(id);
    const bool short_edge = (K == 1 && meas <= abs_tol);
    if (std::abs(q) < o.min_quality || short_edge) {
      out.push_back(
          {MeshDefect::degenerate_simplex,
           {K, id, q, -1},
           concat(defect_name(MeshDefect::degenerate_simplex), ": ", c.describe<K>(id), " has rest quality ",
                  q, " (measure ", meas, ", minimum quality ", o.min_quality, ")")});
    } else if (K == 3 && o.check_orientation && q < 0) {
      out.push_back({MeshDefect::inverted_simplex,
                     {K, id, q, -1},
                     concat(defect_name(MeshDefect::inverted_simplex), ": ", c.describe<K>(id),
                            " is inverted at rest (signed quality ", q, ", signed volume ",
                            signed_volume(c, id), ")")});
    }
  }
}

/// Barycentric coordinates of the projection of p onto the affine hull of K-simplex id, and the
/// distance to it.
template <int K>
std::pair<Eigen::Matrix<double, K + 1, 1>, double> project(const SimplicialComplex& c, int id,
                                                           const Vec3& p) {
  const auto E = c.rest_edges<K>(id);
  const Vec3 x0 = c.position(c.simplex<K>(id)[0]);
  const Eigen::Matrix<double, K, K> g = E.transpose() * E;
  // g is K x K (K <= 3) and well conditioned (degenerate simplices are skipped before): Eigen's
  // closed-form fixed-size inverse (cofactors), not a pivoting LDLT -- the same numbers, and an
  // LDLT instantiation per K was ~1 s of every TU that includes this header
  const Eigen::Matrix<double, K, 1> lam = g.inverse() * (E.transpose() * (p - x0));
  Eigen::Matrix<double, K + 1, 1> b;
  b[0] = 1 - lam.sum();
  b.template tail<K>() = lam;
  return {b, (x0 + E * lam - p).norm()};
}

template <int K>
void check_conformity(const SimplicialComplex& c, const PointHash& grid, const ValidationOptions& o,
                      double abs_tol, std::vector<MeshProblem>& out) {
  for (int id = 0; id < c.count<K>() && out.size() < o.max_problems; ++id) {
    const auto& s = c.simplex<K>(id);
    Vec3 lo = c.position(s[0]), hi = lo;
    for (int v : s) {
      lo = lo.cwiseMin(c.position(v));
      hi = hi.cwiseMax(c.position(v));
    }
    if (std::abs(simplex_quality<K>(c, id)) < o.min_quality) continue; // reported as degenerate
    bool found = false;
    grid.for_each_in_box(lo - Vec3::Constant(abs_tol), hi + Vec3::Constant(abs_tol), [&](int v) {
      if (found || std::find(s.begin(), s.end(), v) != s.end()) return;
      const Vec3& p = c.position(v);
      if ((p.array() < lo.array() - abs_tol).any() || (p.array() > hi.array() + abs_tol).any()) return;
      const auto [b, dist] = project<K>(c, id, p);
      if (dist <= abs_tol && b.minCoeff() > o.conformity_tolerance) {
        found = true;
        out.push_back({MeshDefect::nonconforming,
                       {K, id, 0.0, v},
                       concat(defect_name(MeshDefect::nonconforming), ": vertex ", v, " at (", p.transpose(),
                              ") lies inside ", c.describe<K>(id), " (barycentric ", b.transpose(),
                              ", distance ", dist, ") without being one of its vertices (T-junction)")});
      }
    });
  }
}

template <int K>
void check_tags(const SimplicialComplex& c, const ValidationOptions& o, std::vector<MeshProblem>& out) {
  for (int id = 0; id < c.count<K>() && out.size() < o.max_problems; ++id) {
    const int m = c.material<K>(id);
    if (m >= c.material_count())
      out.push_back({MeshDefect::missing_material,
                     {K, id, 0.0, m},
                     concat(defect_name(MeshDefect::missing_material), ": ", c.describe<K>(id), " (",
                            model_name(model_of<K>), ") is tagged with material ", m, " but the table has ",
                            c.material_count(), " materials")});
  }
}

} // namespace detail

/// Every problem found (up to o.max_problems), in the order of the checks above. A template of
/// nothing (called as check_mesh(c)): an inline non-template would instantiate the per-dimension
/// checks in every TU that includes mesh.hpp, used or not (~1 s, clang 14 -O3).
template <int = 0>
std::vector<MeshProblem> check_mesh(const SimplicialComplex& c, const ValidationOptions& o = {}) {
  using detail::concat;
  std::vector<MeshProblem> out;
  const int nv = c.vertex_count();
  bool finite = true;
  for (int v = 0; v < nv && out.size() < o.max_problems; ++v)
    if (!c.position(v).allFinite()) {
      finite = false;
      out.push_back({MeshDefect::non_finite_coordinate,
                     {0, v, 0.0, -1},
                     concat(defect_name(MeshDefect::non_finite_coordinate), ": vertex ", v, " is at (",
                            c.position(v).transpose(), ")")});
    }
  if (!finite) return out; // geometric checks are meaningless with NaN/inf coordinates

  const double diag = detail::bounding_diagonal(c.positions());
  const double dup_tol = o.duplicate_tolerance * diag;
  {
    detail::PointHash grid(std::max(dup_tol, 1e-300));
    for (int v = 0; v < nv; ++v)
      grid.insert(c.position(v), v);
    for (int v = 0; v < nv && out.size() < o.max_problems; ++v) {
      int dup = -1;
      grid.for_each_near(c.position(v), dup_tol, [&](int w) {
        if (w < v && (dup < 0 || w < dup) && (c.position(w) - c.position(v)).norm() <= dup_tol) dup = w;
      });
      if (dup >= 0)
        out.push_back({MeshDefect::duplicate_vertex,
                       {0, v, (c.position(dup) - c.position(v)).norm(), dup},
                       concat(defect_name(MeshDefect::duplicate_vertex), ": vertex ", v, " at (",
                              c.position(v).transpose(), ") coincides with vertex ", dup, " (distance ",
                              (c.position(dup) - c.position(v)).norm(), ", tolerance ", dup_tol, ")")});
    }
  }
  if (!o.allow_unreferenced)
    for (int v = 0; v < nv && out.size() < o.max_problems; ++v)
      if (c.coface_count<0, 1>(v) == 0 && c.coface_count<0, 2>(v) == 0 && c.coface_count<0, 3>(v) == 0)
        out.push_back({MeshDefect::unreferenced_vertex,
                       {0, v, 0.0, -1},
                       concat(defect_name(MeshDefect::unreferenced_vertex), ": vertex ", v, " at (",
                              c.position(v).transpose(), ") is in no edge, triangle or tet")});
  detail::check_tags<1>(c, o, out);
  detail::check_tags<2>(c, o, out);
  detail::check_tags<3>(c, o, out);
  detail::check_simplices<3>(c, o, dup_tol, out);
  detail::check_simplices<2>(c, o, dup_tol, out);
  detail::check_simplices<1>(c, o, dup_tol, out);
  if (o.check_conformity && nv > 0) {
    // cell ~ the mean edge length: each simplex box overlaps O(1) cells
    double mean = 0;
    for (int e = 0; e < c.count<1>(); ++e)
      mean += c.rest_measure<1>(e);
    mean = c.count<1>() ? mean / c.count<1>() : diag;
    detail::PointHash grid(std::max(mean, diag * 1e-6));
    for (int v = 0; v < nv; ++v)
      grid.insert(c.position(v), v);
    const double tol = o.conformity_tolerance * diag;
    detail::check_conformity<1>(c, grid, o, tol, out);
    detail::check_conformity<2>(c, grid, o, tol, out);
    detail::check_conformity<3>(c, grid, o, tol, out);
  }
  if (out.size() > o.max_problems) out.resize(o.max_problems);
  return out;
}

/// Throws the typed error of p (mesh_defect<p.defect>).
[[noreturn]] inline void throw_problem(const MeshProblem& p) {
  switch (p.defect) {
  case MeshDefect::non_finite_coordinate:
    throw non_finite_coordinate_error(p.where, p.message);
  case MeshDefect::duplicate_vertex:
    throw duplicate_vertex_error(p.where, p.message);
  case MeshDefect::unreferenced_vertex:
    throw unreferenced_vertex_error(p.where, p.message);
  case MeshDefect::degenerate_simplex:
    throw degenerate_simplex_error(p.where, p.message);
  case MeshDefect::inverted_simplex:
    throw inverted_simplex_error(p.where, p.message);
  case MeshDefect::nonconforming:
    throw nonconforming_mesh_error(p.where, p.message);
  case MeshDefect::missing_simplex:
    throw missing_simplex_error(p.where, p.message);
  case MeshDefect::missing_material:
    throw missing_material_error(p.where, p.message);
  }
  throw mesh_error(p.defect, p.where, p.message);
}

/// Throws the typed error for the first problem check_mesh finds; returns normally for a valid mesh
/// (a template of nothing, as check_mesh).
template <int = 0>
void validate_mesh(const SimplicialComplex& c, const ValidationOptions& o = {}) {
  ValidationOptions first = o;
  first.max_problems = 1;
  const auto p = check_mesh(c, first);
  if (!p.empty()) throw_problem(p.front());
}

} // namespace anydim
