#pragma once
// Cut-cell geometry from a node-based level set (thesis ch. 10, §9.2.1, Fig. 9.2-9.3, eq. 9.9-9.10),
// one code path over D and over the dimension K of the cut k-cell.
//
// Reconstruction. On every lattice edge the level set is linear: its crossing is
// t = phi0 / (phi0 - phi1) (the signs differ, so the denominator is never 0 and |t| <= 1). A
// k-cube's fluid region is defined recursively: for K = 1 the fluid part of the edge; for K >= 2 the
// cone from the cube's centre point c (the mean of the crossings on its edges) over the fluid parts
// of its 2K faces. Hence
//   measure(Q) = (1/K) sum_faces f  dist(c, plane of f) * measure(f)          (cone volumes)
// and the fluid/solid interface of Q is the cone from c over the interfaces of its faces (segments
// in 2D, triangle fans in 3D; Fig. 9.2-9.3 "marching squares / cubes"). For a planar interface every
// crossing lies on the plane, so c does and the reconstruction is exact. Saddle faces (4 crossings)
// are split at their centre point instead of by a case table: the two fluid corners meet at c.
// Fractions lie in [0, 1] by construction (c in the cube, sum of opposite distances = 1); they are
// clamped to [0, 1] against round-off. Nothing divides by a fraction; fractions down to 1e-300 and
// solids thinner than a cell give valid (possibly zero) fractions, never NaN.
//
// Stored per lattice: face fractions W (the fluid area fraction of every face: edge-length
// fractions in 2D, face-area fractions in 3D), edge-length fractions L (Form<D,1>, for the
// "stretched edges" of Curl-Flow's 3D cut-cell sweep, §12.2.1), cell fluid fractions V, and per
// cell the solid face's area vector A_s n_s (n_s pointing from the fluid into the solid), summed
// over the reconstructed interface simplices. By the divergence theorem on the fluid polytope,
//   A_s n_s = sum_faces (1 - W_f) h^{D-1} n_f          (n_f outward from the cell),
// which tests/grid/test_cut_cell.cpp checks to round-off.
#include <anydim/core/parallel.hpp>
#include <anydim/grid/level_set.hpp>
#include <anydim/grid/mac.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <functional>

namespace anydim {

namespace detail {

/// Area vector of the (K-1)-simplex with the given K vertices in R^K (magnitude = its (K-1)-volume;
/// the sign is fixed by the caller).
template <int K>
Vec<K> simplex_area_vector(const std::array<Vec<K>, K>& v) {
  if constexpr (K == 1) {
    return Vec<K>::Ones();
  } else if constexpr (K == 2) {
    const Vec<2> e = v[1] - v[0];
    return Vec<2>(e[1], -e[0]);
  } else {
    static_assert(K == 3, "cut cells exist for K = 1, 2, 3");
    const Vec<3> e = v[1] - v[0], f = v[2] - v[0];
    return 0.5 * Vec<3>(e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]);
  }
}

/// A K-cube [0,1]^K with level-set values at its 2^K corners (bit b of the corner number is the
/// local coordinate along axis b). Sub-cubes are (F, B): free axes F, fixed coordinates B.
template <int K>
requires(K >= 1 && K <= 3) class LocalCube {
public:
  static constexpr unsigned corners = 1u << K;
  static constexpr unsigned all = corners - 1u;
  using Point = Vec<K>;

  explicit LocalCube(const std::array<double, corners>& phi) : phi_(phi) {
    for (int b = 0; b < K; ++b)
      for (unsigned c = 0; c < corners; ++c) {
        t_[b][c] = -1.0;
        if (c & (1u << b)) continue;
        const double p0 = phi_[c], p1 = phi_[c | (1u << b)];
        if ((p0 > 0.0) != (p1 > 0.0))
          t_[b][c] = std::clamp(p0 / (p0 - p1), 0.0, 1.0); // signs differ: p0 != p1
      }
  }

  [[nodiscard]] bool fluid(unsigned c) const { return phi_[c] > 0.0; }
  [[nodiscard]] bool crosses(int b, unsigned c) const { return t_[b][c] >= 0.0; }
  [[nodiscard]] Point corner(unsigned c) const {
    Point p;
    for (int a = 0; a < K; ++a)
      p[a] = (c >> a) & 1u ? 1.0 : 0.0;
    return p;
  }
  [[nodiscard]] Point crossing(int b, unsigned c) const {
    Point p = corner(c);
    p[b] = t_[b][c];
    return p;
  }

  /// Mean of the crossings on the edges of sub-cube (F, B); false when there is none.
  bool centre(unsigned F, unsigned B, Point& out) const {
    Point s = Point::Zero();
    int n = 0;
    for_each_edge(F, B, [&](int b, unsigned c) {
      if (crosses(b, c)) {
        s += crossing(b, c);
        ++n;
      }
    });
    if (n == 0) return false;
    out = s / n;
    return true;
  }

  /// Fluid measure of sub-cube (F, B) in units of the unit cube's |F|-volume, in [0, 1].
  [[nodiscard]] double measure(unsigned F, unsigned B) const {
    const int k = std::popcount(F);
    if (k == 0) return fluid(B) ? 1.0 : 0.0;
    if (k == 1) {
      const int b = std::countr_zero(F);
      if (!crosses(b, B)) return fluid(B) ? 1.0 : 0.0;
      return fluid(B) ? t_[b][B] : 1.0 - t_[b][B];
    }
    Point c;
    if (!centre(F, B, c)) return fluid(B) ? 1.0 : 0.0;
    double m = 0.0;
    for (int b = 0; b < K; ++b) {
      if (!(F & (1u << b))) continue;
      const unsigned Fb = F & ~(1u << b);
      m += c[b] * measure(Fb, B);                     // face at local coordinate 0 along b
      m += (1.0 - c[b]) * measure(Fb, B | (1u << b)); // face at 1
    }
    return std::clamp(m / k, 0.0, 1.0);
  }
  [[nodiscard]] double measure() const { return measure(all, 0u); }

  /// Area vector (in units of the unit cube's (K-1)-faces) of the reconstructed interface,
  /// oriented from the fluid into the solid: the sum over interface simplices (c_Q, c_f, ..., p).
  [[nodiscard]] Point interface_area() const {
    Point acc = Point::Zero();
    std::array<Point, K> verts{};
    interface(all, 0u, verts, 0, acc);
    return acc;
  }

private:
  template <class Fn>
  static void for_each_edge(unsigned F, unsigned B, Fn&& f) {
    for (int b = 0; b < K; ++b) {
      if (!(F & (1u << b))) continue;
      const unsigned rest = F & ~(1u << b);
      // every corner of the sub-cube with bit b clear: B | s for s a submask of rest
      unsigned s = 0;
      while (true) {
        f(b, B | s);
        if (s == rest) break;
        s = (s - rest) & rest; // next submask in increasing order
      }
    }
  }

  void interface(unsigned F, unsigned B, std::array<Point, K>& verts, int depth, Point& acc) const {
    if (std::popcount(F) == 1) {
      const int b = std::countr_zero(F);
      if (!crosses(b, B)) return;
      const Point p = crossing(b, B);
      verts[static_cast<std::size_t>(depth)] = p;
      Point n = simplex_area_vector<K>(verts);
      // The simplex is a facet of (verts..., q) inside the fluid, q = the fluid end of the edge:
      // the outward (fluid -> solid) normal points away from q.
      const Point q = corner(fluid(B) ? B : (B | (1u << b)));
      if (n.dot(q - p) > 0.0) n = -n;
      acc += n;
      return;
    }
    Point c;
    if (!centre(F, B, c)) return;
    verts[static_cast<std::size_t>(depth)] = c;
    for (int b = 0; b < K; ++b) {
      if (!(F & (1u << b))) continue;
      const unsigned Fb = F & ~(1u << b);
      interface(Fb, B, verts, depth + 1, acc);
      interface(Fb, B | (1u << b), verts, depth + 1, acc);
    }
  }

  std::array<double, corners> phi_{};
  std::array<std::array<double, corners>, K> t_{};
};

/// The nodal values at the 2^K corners of the k-cell (S, i), |S| = K (bit j = j-th axis of S).
template <int K, int D>
std::array<double, (1u << K)> kcell_corners(const Field<D>& phi, OrientationSet S, const IVec<D>& i) {
  std::array<int, K> axes{};
  int n = 0;
  for (int a = 0; a < D; ++a)
    if (contains(S, a)) axes[static_cast<std::size_t>(n++)] = a;
  std::array<double, (1u << K)> v{};
  for (unsigned c = 0; c < (1u << K); ++c) {
    IVec<D> j = i;
    for (int b = 0; b < K; ++b)
      if (c & (1u << b)) ++j[axes[static_cast<std::size_t>(b)]];
    v[c] = phi(j);
  }
  return v;
}

} // namespace detail

/// Fluid fraction of the k-cell (S, i) of phi's lattice (k = |S| = K >= 1), in [0, 1].
template <int K, int D>
requires GridDimension<D> &&
    (K >= 1 && K <= D) double kcell_fluid_fraction(const NodeLevelSet<D>& ls, OrientationSet S,
                                                   const IVec<D>& i) {
  return detail::LocalCube<K>(detail::kcell_corners<K, D>(ls.values(), S, i)).measure();
}

template <int D>
requires GridDimension<D>
class CutCellGeometry {
public:
  static constexpr int dimension = D;
  using Index = IVec<D>;

  CutCellGeometry() = default;

  /// No solid: every fraction 1, no solid faces.
  explicit CutCellGeometry(const Lattice<D>& lat)
      : lat_(lat), W_(lat, 0, 1.0), L_(lat, 0, 1.0), V_(lat, 0, 1.0), has_solid_(false) {
    for (auto& s : As_)
      s = Field<D>(lat, all_axes<D>, 0, 0.0);
  }

  /// Fractions and solid faces of the solid {phi <= 0} (see the file comment). Keeps no reference
  /// to the level set.
  explicit CutCellGeometry(const NodeLevelSet<D>& ls) : lat_(ls.lattice()), W_(lat_), L_(lat_), V_(lat_) {
    const Field<D>& phi = ls.values();
    for (int c = 0; c < FaceField<D>::components; ++c) {
      auto& w = W_[c];
      parallel_for_each_index<D>(w.extents(), [&](const Index& i) {
        w(i) = detail::LocalCube<D - 1>(detail::kcell_corners<D - 1, D>(phi, w.orientation(), i)).measure();
      });
    }
    for (int c = 0; c < Form<D, 1>::components; ++c) {
      auto& l = L_[c];
      parallel_for_each_index<D>(l.extents(), [&](const Index& i) {
        l(i) = detail::LocalCube<1>(detail::kcell_corners<1, D>(phi, l.orientation(), i)).measure();
      });
    }
    for (auto& s : As_)
      s = Field<D>(lat_, all_axes<D>, 0, 0.0);
    auto& v = V_[0];
    const double area_unit = std::pow(lat_.h(), D - 1);
    parallel_for_each_index<D>(v.extents(), [&](const Index& i) {
      const detail::LocalCube<D> cube(detail::kcell_corners<D, D>(phi, all_axes<D>, i));
      v(i) = cube.measure();
      const Vec<D> A = cube.interface_area() * area_unit; // zero when no edge of the cell crosses
      for (int a = 0; a < D; ++a)
        As_[static_cast<std::size_t>(a)](i) = A[a];
    });
    has_solid_ = false;
    v.for_each([&](const Index& i) { has_solid_ = has_solid_ || v(i) < 1.0; });
    for (int c = 0; c < FaceField<D>::components && !has_solid_; ++c)
      W_[c].for_each([&](const Index& i) { has_solid_ = has_solid_ || W_[c](i) < 1.0; });
  }

  [[nodiscard]] const Lattice<D>& lattice() const { return lat_; }
  [[nodiscard]] bool has_solid() const { return has_solid_; }

  /// Fluid area fraction of every face (edge-length fraction in 2D), in [0, 1].
  [[nodiscard]] const FaceField<D>& face_fractions() const { return W_; }
  [[nodiscard]] double face_fraction(int a, const Index& i) const { return normal_component(W_, a)(i); }
  /// Fluid length fraction of every lattice edge (Form<D, 1>; equals face_fractions() in 2D).
  [[nodiscard]] const Form<D, 1>& edge_fractions() const { return L_; }
  /// Fluid volume fraction of every cell.
  [[nodiscard]] const CellField<D>& cell_fractions() const { return V_; }
  [[nodiscard]] double cell_fraction(const Index& i) const { return V_[0](i); }

  /// Solid face of cell i: area vector A_s n_s (physical units, h^{D-1}), n_s from fluid into solid.
  [[nodiscard]] Vec<D> solid_area_vector(const Index& i) const {
    Vec<D> A;
    for (int a = 0; a < D; ++a)
      A[a] = As_[static_cast<std::size_t>(a)](i);
    return A;
  }
  [[nodiscard]] double solid_area(const Index& i) const { return solid_area_vector(i).norm(); }
  /// Unit normal of the solid face (fluid -> solid), zero for cells without one.
  [[nodiscard]] Vec<D> solid_normal(const Index& i) const {
    const Vec<D> A = solid_area_vector(i);
    const double n = A.norm();
    return n > 0.0 ? Vec<D>(A / n) : Vec<D>(Vec<D>::Zero());
  }

  /// Number of cells with some fluid (V > 0) and of cut cells (0 < V < 1).
  [[nodiscard]] std::int64_t fluid_cells() const {
    std::int64_t n = 0;
    V_[0].for_each([&](const Index& i) { n += V_[0](i) > 0.0 ? 1 : 0; });
    return n;
  }
  [[nodiscard]] std::int64_t cut_cells() const {
    std::int64_t n = 0;
    V_[0].for_each([&](const Index& i) { n += (V_[0](i) > 0.0 && V_[0](i) < 1.0) ? 1 : 0; });
    return n;
  }
  /// Total fluid volume (area in 2D): sum of V h^D.
  [[nodiscard]] double fluid_volume() const {
    double s = 0.0;
    V_[0].for_each([&](const Index& i) { s += V_[0](i); });
    return s * std::pow(lat_.h(), D);
  }

private:
  Lattice<D> lat_{};
  FaceField<D> W_;
  Form<D, 1> L_;
  CellField<D> V_;
  std::array<Field<D>, D> As_{};
  bool has_solid_ = true;
};

/// Cut-cell discrete divergence (eq. 9.9 in 2D, 9.10 in 3D), per cell:
///   [div u]_i = (1/h^D) ( sum_faces +- W_f h^{D-1} u_f + A_s V_s ),
/// with V_s = u_solid . n_s the solid's normal velocity at the cell centre (zero for static solids:
/// pass an empty solid_velocity). Fully solid cells have W = 0 on every face and get 0.
template <int D>
CellField<D> cut_cell_divergence(const FaceField<D>& u, const CutCellGeometry<D>& g,
                                 const std::function<Vec<D>(const Vec<D>&)>& solid_velocity = {}) {
  const Lattice<D>& lat = g.lattice();
  CellField<D> out(lat);
  auto& o = out[0];
  const double h = lat.h();
  parallel_for_each_index<D>(o.extents(), [&](const IVec<D>& i) {
    double s = 0.0;
    for (int a = 0; a < D; ++a) {
      const auto& ua = normal_component(u, a);
      const auto& wa = normal_component(g.face_fractions(), a);
      IVec<D> j = i;
      ++j[a];
      s += wa(j) * ua(j) - wa(i) * ua(i);
    }
    s /= h; // face area h^{D-1} W over cell volume h^D
    if (solid_velocity)
      s += g.solid_area_vector(i).dot(solid_velocity(lat.center(all_axes<D>, i))) / std::pow(h, D);
    o(i) = s;
  });
  return out;
}

} // namespace anydim
