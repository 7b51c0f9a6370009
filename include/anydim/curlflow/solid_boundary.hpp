#pragma once
// SolidBoundary<D>: the simplicial solid surface that Curl-Flow's exact solid boundaries ramp to
// (thesis §11.2.3, §12.3.2; DESIGN 1.5), one code path over D: (D-1)-simplices -- segments of a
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
// velocity Jacobian of the ramp needs (curlflow/solid_ramp.hpp). Candidates come from a bucket grid
// over a lattice: every cell lists the simplices whose bounding box comes within the search radius r
// of the cell. A query whose cell lists nothing is farther than r from every solid and does no
// closest-point work at all (DESIGN 1.9: particles far from solids skip the query; the lists are a
// conservative sampled distance bound, like a narrow-band level set). Queries are thread safe.
// Marker for the DESIGN 1.9 compile check (tests/compile/test_curlflow_concepts.cpp).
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
#include <numeric>
#include <unordered_map>
#include <utility>
#include <vector>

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

template <int D>
requires GridDimension<D>
class SolidProximity {
public:
  static constexpr int dimension = D;

  SolidProximity() = default;
  /// Bucket grid over `domain`'s cells for queries within `radius` of the solids (queries are
  /// clamped to the domain box). Throws input_error for a non-positive radius.
  SolidProximity(const SolidBoundary<D>& solids, const Lattice<D>& domain, double radius)
      : b_(&solids), lat_(domain), r_(radius) {
    if (!(radius > 0.0) || !std::isfinite(radius))
      raise<input_error>("SolidProximity: search radius ", radius, " must be positive and finite");
    std::int64_t cells = 1;
    for (int a = 0; a < D; ++a)
      cells *= lat_.cells(a);
    start_.assign(static_cast<std::size_t>(cells) + 1, 0);
    box_.resize(solids.simplex_count());
    for (std::size_t t = 0; t < solids.simplex_count(); ++t) {
      const auto c = solids.corners(t);
      box_[t] = {c[0], c[0]};
      for (const auto& p : c)
        box_[t][0] = box_[t][0].cwiseMin(p), box_[t][1] = box_[t][1].cwiseMax(p);
    }
    // Two passes: count, then fill (CSR).
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::int64_t> fill;
      if (pass == 1) {
        for (std::size_t c = 0; c < static_cast<std::size_t>(cells); ++c)
          start_[c + 1] += start_[c];
        list_.resize(static_cast<std::size_t>(start_.back()));
        fill.assign(start_.begin(), start_.end() - 1);
      }
      for (std::size_t t = 0; t < solids.simplex_count(); ++t) {
        IVec<D> lo{}, hi{};
        bool empty = false;
        const auto c = solids.corners(t);
        for (int a = 0; a < D; ++a) {
          double mn = c[0][a], mx = c[0][a];
          for (const auto& p : c)
            mn = std::min(mn, p[a]), mx = std::max(mx, p[a]);
          const double g0 = (mn - r_ - lat_.origin()[a]) / lat_.h(),
                       g1 = (mx + r_ - lat_.origin()[a]) / lat_.h();
          lo[a] = static_cast<int>(std::max(0.0, std::floor(g0)));
          hi[a] = static_cast<int>(std::min(double(lat_.cells(a)), std::floor(g1) + 1.0));
          empty = empty || lo[a] >= hi[a];
        }
        if (empty) continue;
        for_each_index<D>(lo, hi, [&](const IVec<D>& i) {
          const std::int64_t o = cell_offset(i);
          if (pass == 0)
            ++start_[static_cast<std::size_t>(o) + 1];
          else
            list_[static_cast<std::size_t>(fill[static_cast<std::size_t>(o)]++)] = static_cast<int>(t);
        });
      }
    }
    // Nearest bounding boxes (to the cell centre) first: closest() then finds a small distance
    // early and its bounding-box lower bound skips most of the remaining candidates. The order
    // does not change the result (the search is exhaustive over the list).
    parallel_for(
        0, cells,
        [&](std::int64_t o) {
          const auto b = list_.begin() + start_[static_cast<std::size_t>(o)],
                     e = list_.begin() + start_[static_cast<std::size_t>(o) + 1];
          if (e - b < 2) return;
          Vec<D> c;
          std::int64_t r = o;
          for (int a = 0; a < D; ++a) {
            c[a] = lat_.origin()[a] + (static_cast<double>(r % lat_.cells(a)) + 0.5) * lat_.h();
            r /= lat_.cells(a);
          }
          std::sort(b, e, [&](int s, int t) { return box_gap(c, s) < box_gap(c, t); });
        },
        64);
  }
  /// The proximity refers to the boundary: a temporary would dangle.
  SolidProximity(SolidBoundary<D>&&, const Lattice<D>&, double) = delete;

  [[nodiscard]] double radius() const { return r_; }
  [[nodiscard]] const Lattice<D>& lattice() const { return lat_; }
  [[nodiscard]] const SolidBoundary<D>& boundary() const { return *b_; }

  /// False when x is certainly farther than the radius from every solid (no simplex listed).
  [[nodiscard]] bool near(const Vec<D>& x) const {
    const std::int64_t o = cell_offset(cell_of(x));
    return start_[static_cast<std::size_t>(o) + 1] > start_[static_cast<std::size_t>(o)];
  }

  /// Closest point on the solids among the simplices listed for x's cell: exact whenever the true
  /// distance is below the radius; found() is false when nothing is listed. Candidates whose
  /// bounding box is farther than the best distance so far are skipped, and the derivative data
  /// are computed for the winner only.
  [[nodiscard]] ClosestPoint<D> closest(const Vec<D>& x) const {
    const std::int64_t o = cell_offset(cell_of(x));
    double best = std::numeric_limits<double>::infinity();
    int arg = -1;
    for (auto k = start_[static_cast<std::size_t>(o)]; k < start_[static_cast<std::size_t>(o) + 1]; ++k) {
      const int t = list_[static_cast<std::size_t>(k)];
      if (box_gap(x, t) >= best * best) continue;
      ClosestPoint<D> c;
      search<D>(x, b_->corners(static_cast<std::size_t>(t)), false, c);
      if (c.distance < best) best = c.distance, arg = t;
    }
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
  /// Simplices listed for cell i.
  [[nodiscard]] std::int64_t listed(const IVec<D>& i) const {
    const std::int64_t o = cell_offset(i);
    return start_[static_cast<std::size_t>(o) + 1] - start_[static_cast<std::size_t>(o)];
  }

private:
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
    const auto& bb = box_[static_cast<std::size_t>(t)];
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
  const SolidBoundary<D>* b_ = nullptr;
  Lattice<D> lat_;
  double r_ = 0.0;
  std::vector<std::int64_t> start_;
  std::vector<int> list_;
  std::vector<std::array<Vec<D>, 2>> box_; // bounding box per simplex
};

} // namespace anydim
