#pragma once
// SolidBoundary<D>: the simplicial solid surface that Curl-Flow's exact solid boundaries ramp to
// (thesis §11.2.3, §12.3.2; docs/design.md §1.5), one code path over D: (D-1)-simplices -- segments of a
// polygon in 2D, triangles of the ORIGINAL solid mesh in 3D (not marching-cubes output, §12.3.2) --
// with vertex positions, unit normals and connected components, plus SolidProximity<D>, the
// closest-point queries the ramp needs.
//
// Sources: any vertex / simplex list; a closed polygon (2D, counter-clockwise around the solid); a
// triangle mesh (3D, anything with .vertices and .triangles, e.g. TriangleMesh); the polygonal zero
// set of a NodeLevelSet (2D, marching squares through the same edge crossings as the cut cells of
// grid/cut_cell.hpp; saddle cells are split at the centre point of their crossings, like the cut
// cells). Orientation: the right-hand normal of a segment (a, b) is (e_y, -e_x), of a triangle
// (a, b, c) it is (b - a) x (c - a); both point out of the solid for a counter-clockwise polygon / an
// outward-oriented mesh (from_level_set orients its segments so).
//
// Closest points (SolidProximity). The closest point of x on one simplex lies in the relative interior
// of exactly one of its faces (the simplex, an edge, a vertex); each face is tried by projecting x
// onto its affine hull (barycentric coordinates mu = G^-1 E^T (x - v0), G = E^T E) and the nearest
// projection with all mu >= 0 wins -- a generic rule for any simplex dimension. Within that region
// cp(x) = v0 + P (x - v0) is affine with P = E G^-1 E^T the projector onto the face's span (P = 0 at a
// vertex), so the Jacobian of cp is P and its second derivative vanishes: everything the analytic
// velocity Jacobian of the ramp needs (curlflow/solid_ramp.hpp).
//
// Candidates come from a sparse two-level bucket grid over a lattice (ProximityOptions): every cell
// near a solid owns k^D sub-buckets, each listing only the simplices that can be closest to one of
// its points closer than the search radius r (a 1-Lipschitz bound from the exact distance at its
// centre; build() documents the rule), sorted by their bounding-box distance from the centre. A
// query whose sub-bucket lists nothing is farther than r from every solid and does no closest-point
// work at all (docs/design.md §1.9: particles far from solids skip the query; the lists are a conservative
// sampled distance bound, like a narrow-band level set). A listed query scans its list with two
// lower bounds (the sorted key, the bounding box) and a cheap squared point-simplex distance
// (Ericson's region walk), and computes the derivative data for the winner only. Optionally
// (ProximityBackend::cgal_aabb, 3D with ANYDIM_HAS_CGAL) CGAL's AABB tree answers the listed queries
// instead; bench/bench_closest_point measures both (5120-triangle icosphere, d0 = h, ramp-zone
// queries, loaded 2-core machine: 0.6-1.2 us per query for the buckets, 2.7-3.9 us for CGAL -- the
// buckets are 2.5-4.5x faster, so they are the default). Queries are thread safe.
// Marker for the docs/design.md §1.9 compile check (tests/compile/test_curlflow_concepts.cpp).
#define ANYDIM_CURLFLOW_SOLID_BOUNDARY_INCLUDED 1
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/grid/cut_cell.hpp>
#include <anydim/grid/lattice.hpp>
#include <anydim/grid/level_set.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/LU> // determinant() / inverse() of the small Gram matrices

#if defined(ANYDIM_HAS_CGAL)
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#endif

namespace anydim {

template <int D>
requires GridDimension<D>
class SolidBoundary {
public:
  static constexpr int dimension = D;
  /// A (D-1)-simplex: D vertex indices.
  using Simplex = std::array<int, D>;

  SolidBoundary() = default;
  /// Throws input_error for a non-finite vertex, an index out of range or a simplex with a repeated
  /// vertex (naming the simplex).
  SolidBoundary(std::vector<Vec<D>> vertices, std::vector<Simplex> simplices)
      : x_(std::move(vertices)), s_(std::move(simplices)) {
    for (std::size_t v = 0; v < x_.size(); ++v)
      for (int a = 0; a < D; ++a)
        if (!std::isfinite(x_[v][a]))
          raise<input_error>("SolidBoundary: vertex ", v, " coordinate ", a, " is not finite (", x_[v][a],
                             ")");
    const int nv = static_cast<int>(x_.size());
    for (std::size_t t = 0; t < s_.size(); ++t)
      for (int k = 0; k < D; ++k) {
        const int i = s_[t][static_cast<std::size_t>(k)];
        if (i < 0 || i >= nv)
          raise<input_error>("SolidBoundary: simplex ", t, " refers to vertex ", i, " (", nv, " vertices)");
        for (int m = 0; m < k; ++m)
          if (s_[t][static_cast<std::size_t>(m)] == i)
            raise<input_error>("SolidBoundary: simplex ", t, " repeats vertex ", i);
      }
    setup();
  }

  /// A closed polygon (2D), counter-clockwise around the solid (normals point out of it).
  static SolidBoundary polygon(std::vector<Vec<D>> points) requires(D == 2) {
    if (points.size() < 3) raise<input_error>("SolidBoundary::polygon: ", points.size(), " points (need 3)");
    std::vector<Simplex> s;
    const int n = static_cast<int>(points.size());
    for (int i = 0; i < n; ++i)
      s.push_back({i, (i + 1) % n});
    return SolidBoundary(std::move(points), std::move(s));
  }

  /// A triangle mesh (3D): m.vertices (Vec3) and m.triangles (3 indices), e.g. TriangleMesh of
  /// grid/level_set_mesh.hpp. Outward orientation expected.
  template <class Mesh>
  requires(D == 3) static SolidBoundary mesh(const Mesh& m) {
    std::vector<Vec<D>> x(m.vertices.begin(), m.vertices.end());
    std::vector<Simplex> s;
    s.reserve(m.triangles.size());
    for (const auto& t : m.triangles)
      s.push_back({static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
    return SolidBoundary(std::move(x), std::move(s));
  }

  /// The polygonal zero set of a node level set (2D marching squares; see the file comment). A
  /// crossing on a node (phi = 0 there) is shared by the edges meeting at the node; segments of
  /// zero length are dropped. Open chains end on the box walls where a solid leaves the box.
  static SolidBoundary from_level_set(const NodeLevelSet<D>& ls) requires(D == 2) {
    const Field<D>& phi = ls.values();
    const IVec<D> ne = phi.extents();
    const std::int64_t nodes = static_cast<std::int64_t>(ne[0]) * ne[1];
    auto node_id = [&](const IVec<D>& i) {
      return static_cast<std::int64_t>(i[0]) + static_cast<std::int64_t>(ne[0]) * i[1];
    };
    std::vector<Vec<D>> x;
    std::vector<Simplex> s;
    std::unordered_map<std::int64_t, int> ids;
    const Lattice<D>& lat = ls.lattice();
    auto pos = [&](const IVec<D>& i) {
      Vec<D> p;
      for (int a = 0; a < D; ++a)
        p[a] = lat.origin()[a] + lat.h() * i[a];
      return p;
    };
    // Vertex of the crossing on the edge from node i along axis a (phi changes sign on it).
    auto crossing = [&](const IVec<D>& i, int a) {
      IVec<D> j = i;
      j[a] += 1;
      const double p0 = phi(i), p1 = phi(j);
      const double t = std::clamp(p0 / (p0 - p1), 0.0, 1.0);
      std::int64_t key = t == 0.0 ? node_id(i) : t == 1.0 ? node_id(j) : nodes * (1 + a) + node_id(i);
      auto [it, fresh] = ids.try_emplace(key, static_cast<int>(x.size()));
      if (fresh) {
        Vec<D> p = pos(i);
        p[a] += t * lat.h();
        x.push_back(p);
      }
      return it->second;
    };
    auto fluid = [&](const IVec<D>& i) { return phi(i) > 0.0; };
    // Adds segment (a, b) oriented so that its right-hand normal points to the fluid point f.
    auto add = [&](int a, int b, const Vec<D>& f) {
      if (a == b) return;
      const Vec<D> e = x[static_cast<std::size_t>(b)] - x[static_cast<std::size_t>(a)];
      const Vec<D> n(e[1], -e[0]);
      if (n.dot(f - x[static_cast<std::size_t>(a)]) < 0.0) std::swap(a, b);
      s.push_back({a, b});
    };
    for (int j = 0; j + 1 < ne[1]; ++j)
      for (int i = 0; i + 1 < ne[0]; ++i) {
        // Cell edges: (start node, axis) bottom, right, top, left (counter-clockwise).
        const std::array<std::pair<IVec<D>, int>, 4> edges{
            {{IVec<D>{i, j}, 0}, {IVec<D>{i + 1, j}, 1}, {IVec<D>{i, j + 1}, 0}, {IVec<D>{i, j}, 1}}};
        std::array<int, 4> c{};
        std::array<Vec<D>, 4> fl{};
        int n = 0;
        for (const auto& [i0, a] : edges) {
          IVec<D> i1 = i0;
          i1[a] += 1;
          if (fluid(i0) == fluid(i1)) continue;
          fl[static_cast<std::size_t>(n)] = pos(fluid(i0) ? i0 : i1);
          c[static_cast<std::size_t>(n++)] = crossing(i0, a);
        }
        if (n == 2) {
          // The fluid end of the first crossing's edge lies on the fluid side of the segment, unless
          // it is collinear with it (both crossings on one edge line): then use the second one.
          const Vec<D> e = x[static_cast<std::size_t>(c[1])] - x[static_cast<std::size_t>(c[0])];
          const Vec<D> nn(e[1], -e[0]);
          const Vec<D> f = std::abs(nn.dot(fl[0] - x[static_cast<std::size_t>(c[0])])) > 0.0 ? fl[0] : fl[1];
          add(c[0], c[1], f);
        } else if (n == 4) {
          // Saddle: the fluid corners meet at the centre point (as in the cut cells).
          Vec<D> m = Vec<D>::Zero();
          for (int k = 0; k < 4; ++k)
            m += x[static_cast<std::size_t>(c[static_cast<std::size_t>(k)])];
          const int mid = static_cast<int>(x.size());
          x.push_back(m / 4.0);
          for (int k = 0; k < 4; ++k)
            add(mid, c[static_cast<std::size_t>(k)], fl[static_cast<std::size_t>(k)]);
        }
      }
    return SolidBoundary(std::move(x), std::move(s));
  }

  /// Union of two boundaries (vertex indices of b shifted).
  [[nodiscard]] SolidBoundary merged(const SolidBoundary& b) const {
    std::vector<Vec<D>> x = x_;
    std::vector<Simplex> s = s_;
    const int off = static_cast<int>(x.size());
    x.insert(x.end(), b.x_.begin(), b.x_.end());
    for (Simplex t : b.s_) {
      for (auto& v : t)
        v += off;
      s.push_back(t);
    }
    return SolidBoundary(std::move(x), std::move(s));
  }

  [[nodiscard]] const std::vector<Vec<D>>& vertices() const { return x_; }
  [[nodiscard]] const std::vector<Simplex>& simplices() const { return s_; }
  [[nodiscard]] std::size_t vertex_count() const { return x_.size(); }
  [[nodiscard]] std::size_t simplex_count() const { return s_.size(); }
  [[nodiscard]] bool empty() const { return s_.empty(); }
  [[nodiscard]] const Vec<D>& vertex(std::size_t v) const { return x_[v]; }
  [[nodiscard]] const Simplex& simplex(std::size_t t) const { return s_[t]; }
  /// Unit normal of simplex t (zero for a degenerate simplex).
  [[nodiscard]] const Vec<D>& normal(std::size_t t) const { return n_[t]; }
  /// (D-1)-measure of simplex t: segment length, triangle area.
  [[nodiscard]] double measure(std::size_t t) const { return area_[t]; }
  /// Connected component of simplex t (simplices sharing a vertex are connected).
  [[nodiscard]] int component(std::size_t t) const { return comp_[t]; }
  [[nodiscard]] int components() const { return ncomp_; }
  /// Vertex positions of simplex t.
  [[nodiscard]] std::array<Vec<D>, D> corners(std::size_t t) const {
    std::array<Vec<D>, D> c;
    for (int k = 0; k < D; ++k)
      c[static_cast<std::size_t>(k)] = x_[static_cast<std::size_t>(s_[t][static_cast<std::size_t>(k)])];
    return c;
  }

private:
  void setup() {
    n_.resize(s_.size());
    area_.resize(s_.size());
    for (std::size_t t = 0; t < s_.size(); ++t) {
      const auto c = corners(t);
      std::array<Vec<D>, D> e;
      for (int k = 0; k < D; ++k)
        e[static_cast<std::size_t>(k)] = c[static_cast<std::size_t>(k)] - c[0];
      // Area vector of the simplex (c0, ..., c_{D-1}) in R^D (grid/cut_cell.hpp's helper).
      const Vec<D> A = detail::simplex_area_vector<D>(c);
      area_[t] = A.norm();
      n_[t] = area_[t] > 0.0 ? Vec<D>(A / area_[t]) : Vec<D>(Vec<D>::Zero());
    }
    // Components by union-find over shared vertices.
    std::vector<int> parent(x_.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int v) {
      while (parent[static_cast<std::size_t>(v)] != v)
        v = parent[static_cast<std::size_t>(v)] =
            parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      return v;
    };
    for (const auto& t : s_)
      for (int k = 1; k < D; ++k)
        parent[static_cast<std::size_t>(find(t[static_cast<std::size_t>(k)]))] = find(t[0]);
    std::unordered_map<int, int> label;
    comp_.resize(s_.size());
    for (std::size_t t = 0; t < s_.size(); ++t) {
      auto [it, fresh] = label.try_emplace(find(s_[t][0]), static_cast<int>(label.size()));
      comp_[t] = it->second;
    }
    ncomp_ = static_cast<int>(label.size());
  }

  std::vector<Vec<D>> x_;
  std::vector<Simplex> s_;
  std::vector<Vec<D>> n_;
  std::vector<double> area_;
  std::vector<int> comp_;
  int ncomp_ = 0;
};

/// The closest point of a query on a SolidBoundary, with what the analytic ramp derivatives need.
template <int D>
struct ClosestPoint {
  Vec<D> point = Vec<D>::Zero(); ///< cp(x)
  double distance = std::numeric_limits<double>::infinity();
  int simplex = -1;           ///< the simplex it lies on (-1: none within the search radius)
  unsigned face = 0;          ///< bit k: vertex k of the simplex spans the face whose interior holds cp
  std::array<double, D> mu{}; ///< barycentric coordinates of cp in the simplex (0 off the face)
  std::array<Vec<D>, D> mu_gradient{}; ///< d mu_k / dx within the region (zero off the face)
  Eigen::Matrix<double, D, D> projector = Eigen::Matrix<double, D, D>::Zero(); ///< d cp / dx (symmetric)
  [[nodiscard]] bool found() const { return simplex >= 0; }
};

/// Which structure answers SolidProximity::closest (the bucket lists always answer near()).
enum class ProximityBackend {
  buckets,  ///< our own sparse two-level bucket grid (the default: measured faster, see the file comment)
  cgal_aabb ///< CGAL's AABB tree with its kd-tree hint (3D only, needs ANYDIM_HAS_CGAL)
};

struct ProximityOptions {
  /// Sub-buckets per lattice cell and axis in cells near a solid (1: cell-size lists).
  int subdivision = 2;
  ProximityBackend backend = ProximityBackend::buckets;
};

namespace detail::cf {
/// Squared distance from x to the simplex with corners v (a segment in 2D, a triangle in 3D): the
/// Voronoi-region walk of Ericson, Real-Time Collision Detection §5.1.5 (a handful of dot products;
/// the candidate filter of SolidProximity::closest). Negative for a degenerate simplex whose
/// interior region cannot be decided (the caller falls back to the generic face search).
template <int D>
double simplex_distance2(const Vec<D>& x, const std::array<Vec<D>, D>& v) {
  if constexpr (D == 2) {
    const Vec<D> ab = v[1] - v[0], ap = x - v[0];
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0.0 ? std::clamp(ap.dot(ab) / l2, 0.0, 1.0) : 0.0;
    return (ap - t * ab).squaredNorm();
  } else {
    const Vec<D>&a = v[0], &b = v[1], &c = v[2];
    const Vec<D> ab = b - a, ac = c - a, ap = x - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();
    const Vec<D> bp = x - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (ap - (d1 / (d1 - d3)) * ab).squaredNorm();
    const Vec<D> cp = x - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (ap - (d2 / (d2 - d6)) * ac).squaredNorm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
      return (bp - ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b)).squaredNorm();
    const double sum = va + vb + vc;
    if (!(sum > 0.0)) return -1.0;
    return (ap - (vb / sum) * ab - (vc / sum) * ac).squaredNorm();
  }
}

#if defined(ANYDIM_HAS_CGAL)
/// The triangles of a 3D SolidBoundary in a CGAL AABB tree (built once, queried read-only).
struct CgalTriangleTree {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Triangle = Kernel::Triangle_3;
  using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  std::vector<Triangle> triangles;
  Tree tree;
  explicit CgalTriangleTree(const SolidBoundary<3>& b) {
    triangles.reserve(b.simplex_count());
    for (std::size_t t = 0; t < b.simplex_count(); ++t) {
      const auto c = b.corners(t);
      triangles.emplace_back(Kernel::Point_3(c[0][0], c[0][1], c[0][2]),
                             Kernel::Point_3(c[1][0], c[1][1], c[1][2]),
                             Kernel::Point_3(c[2][0], c[2][1], c[2][2]));
    }
    tree.insert(triangles.cbegin(), triangles.cend());
    tree.build();
    tree.accelerate_distance_queries();
    // Force the lazy kd-tree hint now: later queries are then read-only (thread safe).
    if (!triangles.empty()) (void)tree.closest_point_and_primitive(Kernel::Point_3(0, 0, 0));
  }
  [[nodiscard]] int closest(const Vec<3>& x) const {
    const auto r = tree.closest_point_and_primitive(Kernel::Point_3(x[0], x[1], x[2]));
    return static_cast<int>(r.second - triangles.cbegin());
  }
};
#endif
} // namespace detail::cf

template <int D>
requires GridDimension<D>
class SolidProximity {
public:
  static constexpr int dimension = D;

  SolidProximity() = default;
  /// Bucket grid over `domain`'s cells for queries within `radius` of the solids (queries are
  /// clamped to the domain box). Throws input_error for a non-positive radius, a subdivision below 1
  /// and the CGAL backend in 2D or in a build without CGAL.
  SolidProximity(const SolidBoundary<D>& solids, const Lattice<D>& domain, double radius,
                 ProximityOptions options = {})
      : b_(&solids), lat_(domain), r_(radius), opt_(options) {
    build();
  }
  /// The same, sharing ownership of the boundary (the proximity can then outlive the caller's copy).
  SolidProximity(std::shared_ptr<const SolidBoundary<D>> solids, const Lattice<D>& domain, double radius,
                 ProximityOptions options = {})
      : keep_(std::move(solids)), b_(keep_.get()), lat_(domain), r_(radius), opt_(options) {
    if (!b_) raise<input_error>("SolidProximity: null boundary");
    build();
  }
  /// The proximity refers to the boundary: a temporary would dangle.
  SolidProximity(SolidBoundary<D>&&, const Lattice<D>&, double, ProximityOptions = {}) = delete;

  [[nodiscard]] double radius() const { return r_; }
  [[nodiscard]] const Lattice<D>& lattice() const { return lat_; }
  [[nodiscard]] const SolidBoundary<D>& boundary() const { return *b_; }
  [[nodiscard]] const ProximityOptions& options() const { return opt_; }

  /// False when x is certainly farther than the radius from every solid: no simplex listed for its
  /// sub-bucket, or d(c) - |x - c| >= r with c the sub-bucket centre (d is 1-Lipschitz).
  [[nodiscard]] bool near(const Vec<D>& x) const { return near_leaf(x) >= 0; }

  /// Closest point on the solids: exact whenever the true distance is below the radius; found() is
  /// false when nothing is listed for x. Buckets: among the simplices listed for x's sub-bucket,
  /// skipping those whose bounding box or supporting plane is farther than the best distance so far;
  /// the derivative data are computed for the winner only. CGAL: the AABB tree's closest primitive.
  [[nodiscard]] ClosestPoint<D> closest(const Vec<D>& x) const {
    const std::int64_t l = near_leaf(x);
    if (l < 0) return ClosestPoint<D>{};
#if defined(ANYDIM_HAS_CGAL)
    if constexpr (D == 3)
      if (cgal_) return on_simplex(x, cgal_->closest(x));
#endif
    const int arg = nearest(x, l);
    if (arg < 0) return ClosestPoint<D>{};
    return on_simplex(x, arg);
  }

  /// Closest point of x on simplex t with its derivative data (see the file comment).
  [[nodiscard]] ClosestPoint<D> on_simplex(const Vec<D>& x, int t) const {
    ClosestPoint<D> c;
    search<D>(x, b_->corners(static_cast<std::size_t>(t)), true, c);
    c.simplex = t;
    return c;
  }

  [[nodiscard]] IVec<D> cell_of(const Vec<D>& x) const {
    IVec<D> i;
    for (int a = 0; a < D; ++a) {
      const double g = std::floor((x[a] - lat_.origin()[a]) / lat_.h());
      i[a] = static_cast<int>(std::clamp(g, 0.0, double(lat_.cells(a) - 1)));
    }
    return i;
  }
  /// Simplices listed for the sub-bucket holding x.
  [[nodiscard]] std::int64_t listed(const Vec<D>& x) const {
    const std::int64_t l = leaf_of(x);
    return l < 0 ? 0 : start_[static_cast<std::size_t>(l) + 1] - start_[static_cast<std::size_t>(l)];
  }
  /// Memory of the lists (entries), for benchmarks.
  [[nodiscard]] std::size_t list_entries() const {
    return list_.size();
  }

private:
  /// Two levels: lattice cells whose neighbourhood of radius rc = r + a meets a simplex's bounding
  /// box own a block of k^D sub-buckets (a: the sub-bucket half-diagonal). For a sub-bucket of centre
  /// c, d(c) over the cell's list is exact whenever d(c) < rc (every simplex within rc of c is
  /// listed). d is 1-Lipschitz, so d(x) >= d(c) - a in the sub-bucket: d(c) - a >= r leaves it
  /// empty (near() false: no search). Otherwise d(x) <= bound = min(d(c) + a, r) for every x that
  /// needs an exact answer, and simplex t can be closest for such an x only if dist(c, t) - a <=
  /// bound and its bounding box lies within bound of the sub-bucket: the list keeps those.
  void build() {
    const int k = opt_.subdivision;
    if (k < 1) raise<input_error>("SolidProximity: subdivision ", k, " must be at least 1");
    if (!(r_ > 0.0) || !std::isfinite(r_))
      raise<input_error>("SolidProximity: search radius ", r_, " must be positive and finite");
    const auto& solids = *b_;
    std::int64_t cells = 1;
    for (int a = 0; a < D; ++a)
      cells *= lat_.cells(a);
    data_.resize(solids.simplex_count());
    for (std::size_t t = 0; t < solids.simplex_count(); ++t) {
      const auto c = solids.corners(t);
      auto& bb = data_[t].box;
      bb = {c[0], c[0]};
      for (const auto& p : c)
        bb[0] = bb[0].cwiseMin(p), bb[1] = bb[1].cwiseMax(p);
      data_[t].v = c;
    }
    // Cell lists (CSR) of the simplices whose bounding box comes within rc = r + a of the cell, a the
    // sub-bucket half-diagonal: two passes, count then fill.
    const double s = lat_.h() / k, half_diag = 0.5 * s * std::sqrt(double(D)), rc = r_ + half_diag;
    std::vector<std::int64_t> cstart(static_cast<std::size_t>(cells) + 1, 0);
    std::vector<int> clist;
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::int64_t> fill;
      if (pass == 1) {
        for (std::size_t c = 0; c < static_cast<std::size_t>(cells); ++c)
          cstart[c + 1] += cstart[c];
        clist.resize(static_cast<std::size_t>(cstart.back()));
        fill.assign(cstart.begin(), cstart.end() - 1);
      }
      for (std::size_t t = 0; t < solids.simplex_count(); ++t) {
        IVec<D> lo{}, hi{};
        bool empty = false;
        for (int a = 0; a < D; ++a) {
          const double g0 = (data_[t].box[0][a] - rc - lat_.origin()[a]) / lat_.h(),
                       g1 = (data_[t].box[1][a] + rc - lat_.origin()[a]) / lat_.h();
          lo[a] = static_cast<int>(std::max(0.0, std::floor(g0)));
          hi[a] = static_cast<int>(std::min(double(lat_.cells(a)), std::floor(g1) + 1.0));
          empty = empty || lo[a] >= hi[a];
        }
        if (empty) continue;
        for_each_index<D>(lo, hi, [&](const IVec<D>& i) {
          const std::int64_t o = cell_offset(i);
          if (pass == 0)
            ++cstart[static_cast<std::size_t>(o) + 1];
          else
            clist[static_cast<std::size_t>(fill[static_cast<std::size_t>(o)]++)] = static_cast<int>(t);
        });
      }
    }
    // Blocks of sub-buckets for the listed cells.
    block_.assign(static_cast<std::size_t>(cells), -1);
    std::vector<std::int64_t>& owner = owner_;
    owner.clear();
    for (std::int64_t o = 0; o < cells; ++o)
      if (cstart[static_cast<std::size_t>(o) + 1] > cstart[static_cast<std::size_t>(o)]) {
        block_[static_cast<std::size_t>(o)] = static_cast<std::int64_t>(owner.size());
        owner.push_back(o);
      }
    sub_ = 1;
    for (int a = 0; a < D; ++a)
      sub_ *= k;
    const auto nb = static_cast<std::int64_t>(owner.size());
    std::vector<std::vector<int>> lists(static_cast<std::size_t>(nb * sub_));
    lower_.assign(lists.size(), 0.0);
    parallel_for(
        0, nb,
        [&](std::int64_t bi) {
          const std::int64_t o = owner[static_cast<std::size_t>(bi)];
          const int* cb = clist.data() + cstart[static_cast<std::size_t>(o)];
          const int* ce = clist.data() + cstart[static_cast<std::size_t>(o) + 1];
          const IVec<D> ci = cell_index(o);
          std::vector<double> dc(static_cast<std::size_t>(ce - cb));
          for (std::int64_t j = 0; j < sub_; ++j) {
            Vec<D> lo, c;
            std::int64_t r = j;
            for (int a = 0; a < D; ++a) {
              lo[a] = lat_.origin()[a] + ci[a] * lat_.h() + static_cast<double>(r % k) * s;
              c[a] = lo[a] + 0.5 * s;
              r /= k;
            }
            double dmin = std::numeric_limits<double>::infinity();
            for (const int* p = cb; p != ce; ++p) {
              const double q = distance(c, *p);
              dc[static_cast<std::size_t>(p - cb)] = q;
              dmin = std::min(dmin, q);
            }
            // A lower bound of d(c): exact below rc, and d(c) >= rc otherwise.
            lower_[static_cast<std::size_t>(bi * sub_ + j)] = std::min(dmin, rc);
            // Farther than r everywhere in the sub-bucket: no list (near() is false there).
            if (dmin - half_diag >= r_) continue;
            const double bound = std::min(dmin + half_diag, r_);
            auto& L = lists[static_cast<std::size_t>(bi * sub_ + j)];
            for (const int* p = cb; p != ce; ++p)
              if (dc[static_cast<std::size_t>(p - cb)] - half_diag <= bound &&
                  box_box_gap(lo, s, *p) <= bound * bound)
                L.push_back(*p);
            // Nearest first: closest() then finds a small distance early and its lower bounds skip
            // most of the remaining candidates (the search stays exhaustive over the list).
            std::sort(L.begin(), L.end(), [&](int u, int v) { return box_gap(c, u) < box_gap(c, v); });
          }
        },
        1);
    start_.assign(lists.size() + 1, 0);
    for (std::size_t l = 0; l < lists.size(); ++l)
      start_[l + 1] = start_[l] + static_cast<std::int64_t>(lists[l].size());
    list_.resize(static_cast<std::size_t>(start_.back()));
    parallel_for(
        0, static_cast<std::int64_t>(lists.size()),
        [&](std::int64_t l) {
          const Vec<D> c = leaf_centre(l);
          auto k0 = static_cast<std::size_t>(start_[static_cast<std::size_t>(l)]);
          for (const int t : lists[static_cast<std::size_t>(l)]) {
            // The key as a float rounded down: still a lower bound, half the memory traffic.
            const double key = std::sqrt(box_gap(c, t));
            float kf = static_cast<float>(key);
            if (static_cast<double>(kf) > key) kf = std::nextafter(kf, 0.0f);
            list_[k0++] = Entry{t, kf};
          }
        },
        256);
    if (opt_.backend == ProximityBackend::cgal_aabb) {
#if defined(ANYDIM_HAS_CGAL)
      if constexpr (D == 3)
        cgal_ = std::make_shared<const detail::cf::CgalTriangleTree>(solids);
      else
        raise<input_error>("SolidProximity: the CGAL AABB backend is 3D only");
#else
      raise<input_error>("SolidProximity: the CGAL AABB backend needs a build with CGAL (ANYDIM_HAS_CGAL)");
#endif
    }
  }

  /// The nearest simplex to x among sub-bucket l's list (-1: none). Exhaustive with lower-bound
  /// skips: the list is sorted by the bounding-box distance key from the sub-bucket centre c, and
  /// |x - t's box| >= key - |x - c| (distance to a convex set is 1-Lipschitz), so the scan stops at
  /// the first key beyond best + |x - c|; a bounding box farther than the best distance is skipped.
  [[nodiscard]] int nearest(const Vec<D>& x, std::int64_t l) const {
    const auto b = static_cast<std::size_t>(start_[static_cast<std::size_t>(l)]),
               e = static_cast<std::size_t>(start_[static_cast<std::size_t>(l) + 1]);
    const double dxc = (x - leaf_centre(l)).norm();
    double best = std::numeric_limits<double>::infinity(), best2 = best;
    int arg = -1;
    for (std::size_t k = b; k < e; ++k) {
      if (static_cast<double>(list_[k].key) - dxc >= best) break;
      const int t = list_[k].simplex;
      if (box_gap(x, t) >= best2) continue;
      const double d2 = distance2(x, t);
      if (d2 < best2) best2 = d2, best = std::sqrt(d2), arg = t;
    }
    return arg;
  }

  /// Squared distance from x to simplex t (fast path; the generic face search for degenerate ones).
  [[nodiscard]] double distance2(const Vec<D>& x, int t) const {
    const auto& v = data_[static_cast<std::size_t>(t)].v;
    const double d2 = detail::cf::simplex_distance2<D>(x, v);
    if (d2 >= 0.0) return d2;
    ClosestPoint<D> c;
    search<D>(x, v, false, c);
    return c.distance * c.distance;
  }
  [[nodiscard]] double distance(const Vec<D>& x, int t) const {
    return std::sqrt(distance2(x, t));
  }

  /// Centre of sub-bucket l.
  [[nodiscard]] Vec<D> leaf_centre(std::int64_t l) const {
    const int k = opt_.subdivision;
    const IVec<D> ci = cell_index(owner_[static_cast<std::size_t>(l / sub_)]);
    std::int64_t r = l % sub_;
    Vec<D> c;
    const double s = lat_.h() / k;
    for (int a = 0; a < D; ++a) {
      c[a] = lat_.origin()[a] + ci[a] * lat_.h() + (static_cast<double>(r % k) + 0.5) * s;
      r /= k;
    }
    return c;
  }

  /// x's sub-bucket when it lists something and x may be closer than r to a solid, else -1.
  [[nodiscard]] std::int64_t near_leaf(const Vec<D>& x) const {
    const std::int64_t l = leaf_of(x);
    if (l < 0 || start_[static_cast<std::size_t>(l) + 1] == start_[static_cast<std::size_t>(l)]) return -1;
    if (lower_[static_cast<std::size_t>(l)] - (x - leaf_centre(l)).norm() >= r_) return -1;
    return l;
  }

  /// The sub-bucket of x (-1: its cell lists nothing).
  [[nodiscard]] std::int64_t leaf_of(const Vec<D>& x) const {
    IVec<D> i, j;
    const int k = opt_.subdivision;
    for (int a = 0; a < D; ++a) {
      const double g = (x[a] - lat_.origin()[a]) / lat_.h();
      const double gi = std::clamp(std::floor(g), 0.0, double(lat_.cells(a) - 1));
      i[a] = static_cast<int>(gi);
      j[a] = static_cast<int>(std::clamp(std::floor((g - gi) * k), 0.0, double(k - 1)));
    }
    const std::int64_t blk = block_[static_cast<std::size_t>(cell_offset(i))];
    if (blk < 0) return -1;
    std::int64_t s = 0;
    for (int a = D - 1; a >= 0; --a)
      s = s * k + j[a];
    return blk * sub_ + s;
  }

  /// Faces with K vertices, then K - 1, ... 1 (so that on ties the larger face wins).
  template <int K>
  static void search(const Vec<D>& x, const std::array<Vec<D>, D>& v, bool full, ClosestPoint<D>& best) {
    [[maybe_unused]] bool interior = false;
    for (unsigned F = 1; F < (1u << D); ++F) {
      if (std::popcount(F) != K) continue;
      std::array<int, K> idx{};
      int m = 0;
      for (int j = 0; j < D; ++j)
        if ((F >> j) & 1u) idx[static_cast<std::size_t>(m++)] = j;
      const Vec<D>& v0 = v[static_cast<std::size_t>(idx[0])];
      Vec<D> q = v0;
      std::array<double, K> mu{};
      mu[0] = 1.0;
      Eigen::Matrix<double, K - 1, D> R;
      Eigen::Matrix<double, D, K - 1> E;
      if constexpr (K > 1) {
        for (int j = 1; j < K; ++j)
          E.col(j - 1) = v[static_cast<std::size_t>(idx[static_cast<std::size_t>(j)])] - v0;
        const Eigen::Matrix<double, K - 1, K - 1> G = E.transpose() * E;
        const double det = G.determinant(), tr = G.trace();
        // Skip (near-)degenerate faces: their lower faces cover them.
        if (!(std::abs(det) > (K == 2 ? 1e-300 : 1e-24 * tr * tr))) continue;
        if constexpr (K == 3 && D == 3) {
          // A triangle: d c_1 / dx = (e2 x N) / |N|^2, d c_2 / dx = (N x e1) / |N|^2 with N = e1 x e2.
          // Unlike G^-1 E^T this does not square the condition number of a sliver's edge matrix.
          const Vec<3> e1 = E.col(0), e2 = E.col(1), N = e1.cross(e2);
          const double n2 = N.squaredNorm();
          R.row(0) = (e2.cross(N) / n2).transpose();
          R.row(1) = (N.cross(e1) / n2).transpose();
        } else {
          R = G.inverse() * E.transpose(); // rows: d c_j / dx (G is 1 x 1 for an edge)
        }
        const Eigen::Matrix<double, K - 1, 1> cj = R * (x - v0);
        bool inside = true;
        for (int j = 0; j + 1 < K; ++j) {
          mu[0] -= cj[j];
          mu[static_cast<std::size_t>(j) + 1] = cj[j];
          inside = inside && cj[j] >= 0.0;
        }
        if (!inside || mu[0] < 0.0) continue;
        q = v0 + E * cj;
        // The projection onto the whole simplex's hull lies in the simplex: it is the closest point
        // of the simplex, no lower face can be closer (and on ties the larger face wins anyway).
        if constexpr (K == D) interior = true;
      }
      const double dist = (x - q).norm();
      if (!(dist < best.distance)) continue;
      best.distance = dist;
      best.point = q;
      best.face = F;
      if (!full) continue;
      best.mu.fill(0.0);
      for (auto& g : best.mu_gradient)
        g.setZero();
      best.projector.setZero();
      for (int j = 0; j < K; ++j)
        best.mu[static_cast<std::size_t>(idx[static_cast<std::size_t>(j)])] = mu[static_cast<std::size_t>(j)];
      if constexpr (K > 1) {
        Vec<D> g0 = Vec<D>::Zero();
        for (int j = 1; j < K; ++j) {
          const Vec<D> gj = R.row(j - 1).transpose();
          best.mu_gradient[static_cast<std::size_t>(idx[static_cast<std::size_t>(j)])] = gj;
          g0 -= gj;
        }
        best.mu_gradient[static_cast<std::size_t>(idx[0])] = g0;
        Eigen::Matrix<double, D, D> P = E * R;
        if constexpr (K == 3 && D == 3) {
          const Vec<3> N = E.col(0).cross(E.col(1));
          P = Eigen::Matrix3d::Identity() - N * N.transpose() / N.squaredNorm();
        }
        best.projector = 0.5 * (P + P.transpose());
      }
    }
    if constexpr (K > 1)
      if (!interior) search<K - 1>(x, v, full, best);
  }

  /// Squared distance from x to the bounding box of simplex t (0 inside it).
  [[nodiscard]] double box_gap(const Vec<D>& x, int t) const {
    const auto& bb = data_[static_cast<std::size_t>(t)].box;
    double g2 = 0.0;
    for (int a = 0; a < D; ++a) {
      const double g = std::max({bb[0][a] - x[a], 0.0, x[a] - bb[1][a]});
      g2 += g * g;
    }
    return g2;
  }

  [[nodiscard]] std::int64_t cell_offset(const IVec<D>& i) const {
    std::int64_t o = 0;
    for (int a = D - 1; a >= 0; --a)
      o = o * lat_.cells(a) + i[a];
    return o;
  }
  [[nodiscard]] IVec<D> cell_index(std::int64_t o) const {
    IVec<D> i;
    for (int a = 0; a < D; ++a) {
      i[a] = static_cast<int>(o % lat_.cells(a));
      o /= lat_.cells(a);
    }
    return i;
  }
  /// Squared gap between the cube [lo, lo + s]^D and the bounding box of simplex t.
  [[nodiscard]] double box_box_gap(const Vec<D>& lo, double s, int t) const {
    const auto& bb = data_[static_cast<std::size_t>(t)].box;
    double g2 = 0.0;
    for (int a = 0; a < D; ++a) {
      const double g = std::max({bb[0][a] - (lo[a] + s), 0.0, lo[a] - bb[1][a]});
      g2 += g * g;
    }
    return g2;
  }

  std::shared_ptr<const SolidBoundary<D>> keep_;
  const SolidBoundary<D>* b_ = nullptr;
  Lattice<D> lat_;
  double r_ = 0.0;
  ProximityOptions opt_{};
  std::int64_t sub_ = 1;            // sub-buckets per block (k^D)
  std::vector<std::int64_t> block_; // per lattice cell: its block of sub-buckets, -1 for none
  std::vector<std::int64_t> start_; // CSR over sub-buckets
  struct Entry {
    int simplex;
    float key; // bounding-box distance from the sub-bucket centre (rounded down)
  };
  struct SimplexData {
    std::array<Vec<D>, 2> box; // bounding box
    std::array<Vec<D>, D> v;   // corners (packed: one stream per candidate)
  };
  std::vector<Entry> list_;
  std::vector<double> lower_;       // per sub-bucket: a lower bound of d at its centre
  std::vector<std::int64_t> owner_; // per block: its lattice cell
  std::vector<SimplexData> data_;
#if defined(ANYDIM_HAS_CGAL)
  std::shared_ptr<const detail::cf::CgalTriangleTree> cgal_;
#endif
};

} // namespace anydim
