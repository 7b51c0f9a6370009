#pragma once
// LatticePoisson<D, T>: a weighted graph Laplacian on an index box, the one description of every
// scalar Poisson problem on a regular grid -- cell-centred pressure (fluid projection, eq. 9.9-9.10
// with cut-cell face fractions as weights) and node-based potentials (the Coulomb-gauge solve of
// eq. 12.7 with Dirichlet data) -- in 2D and 3D:
//
//   (A x)_i = sum_a [ w_a(i) (x_i - x_{i+e_a}) + w_a(i-e_a) (x_i - x_{i-e_a}) ] + c_i x_i
//
// over active samples i. w_a(i) >= 0 is the weight of the link i -- i+e_a (0 = no coupling: a
// solid face, a Neumann wall; a cut face with open fraction f has w = f / h^2, the finite-volume
// [div grad p] below eq. 9.9 and its 3D form with the face areas of eq. 9.10); c_i >= 0 collects Dirichlet
// neighbours folded into the diagonal (p = 0 beyond an open wall with weight w adds w to c_i). Inactive
// samples are not unknowns (solid cells, eliminated Dirichlet nodes): links touching them are ignored. A =
// -(weighted Laplacian) is symmetric positive semi-definite; it is singular exactly on connected components
// of active samples with c = 0 everywhere ("floating" components), where the null space is the constant on
// the component (components()).
//
// Vectors are over the full index box (size() entries, axis 0 fastest, offset() order); entries of
// inactive samples are ignored on input and written as 0 by apply().
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/grid/lattice.hpp>
#include <anydim/solver/solver_concepts.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace anydim {

/// Connected components of the active samples of a LatticePoisson (links with weight > 0).
struct LatticeComponents {
  std::vector<int> label;         ///< per box sample: component id, -1 for inactive samples
  std::vector<std::int64_t> size; ///< samples per component
  std::vector<char> floating;     ///< per component: 1 when c = 0 on all of it (constant null space)
  [[nodiscard]] int count() const { return static_cast<int>(size.size()); }
  [[nodiscard]] int floating_count() const {
    int n = 0;
    for (char f : floating)
      n += f ? 1 : 0;
    return n;
  }
};

template <int D, class T = double>
requires GridDimension<D> && Real<T>
class LatticePoisson {
public:
  static constexpr int dimension = D;
  using Scalar = T;
  using Index = IVec<D>;
  using Vector = DenseVector<T>;

  LatticePoisson() = default;
  /// Every sample active, every weight and diagonal term zero. Throws input_error for extent < 1.
  explicit LatticePoisson(const Index& extent) : n_(extent) {
    std::int64_t s = 1;
    for (int a = 0; a < D; ++a) {
      if (n_[a] < 1)
        raise<input_error>("LatticePoisson: extent along axis ", a, " is ", n_[a], " (need >= 1)");
      stride_[a] = s;
      s *= n_[a];
    }
    size_ = s;
    for (int a = 0; a < D; ++a)
      w_[a].assign(static_cast<std::size_t>(size_), T(0));
    c_.assign(static_cast<std::size_t>(size_), T(0));
    active_.assign(static_cast<std::size_t>(size_), 1);
  }

  /// Cell-centred Poisson on a lattice's cells: weights 1/h^2 across every interior face, closed
  /// (Neumann) box walls. Open walls: add_dirichlet_wall(); solids: weights / active mask.
  static LatticePoisson cells(const Lattice<D>& lat) { return uniform(lat.cells(), lat.h()); }
  /// Node-based Poisson on a lattice's nodes: weights 1/h^2 along every edge, no Dirichlet data
  /// yet (eliminate() / eliminate_boundary()).
  static LatticePoisson nodes(const Lattice<D>& lat) {
    Index e = lat.cells();
    for (int a = 0; a < D; ++a)
      e[a] += 1;
    return uniform(e, lat.h());
  }
  /// Every sample active, weight 1/h^2 on every link inside the box.
  static LatticePoisson uniform(const Index& extent, double h) {
    if (!(h > 0) || !std::isfinite(h))
      raise<input_error>("LatticePoisson: spacing h = ", h, " is not positive");
    LatticePoisson P(extent);
    const T w = static_cast<T>(1.0 / (h * h));
    for (std::int64_t o = 0; o < P.size_; ++o) {
      const Index i = P.index(o);
      for (int a = 0; a < D; ++a)
        if (i[a] + 1 < P.n_[a]) P.w_[a][static_cast<std::size_t>(o)] = w;
    }
    return P;
  }

  // ---- layout -----------------------------------------------------------------------------
  [[nodiscard]] const Index& extent() const { return n_; }
  [[nodiscard]] int extent(int a) const { return n_[a]; }
  [[nodiscard]] std::int64_t size() const { return size_; }
  [[nodiscard]] Eigen::Index rows() const { return static_cast<Eigen::Index>(size_); }
  [[nodiscard]] std::int64_t stride(int a) const { return stride_[a]; }
  [[nodiscard]] bool in_box(const Index& i) const {
    for (int a = 0; a < D; ++a)
      if (i[a] < 0 || i[a] >= n_[a]) return false;
    return true;
  }
  [[nodiscard]] std::int64_t offset(const Index& i) const {
    std::int64_t o = 0;
    for (int a = 0; a < D; ++a)
      o += i[a] * stride_[a];
    return o;
  }
  [[nodiscard]] Index index(std::int64_t o) const {
    Index i{};
    for (int a = 0; a < D; ++a) {
      i[a] = static_cast<int>(o % n_[a]);
      o /= n_[a];
    }
    return i;
  }

  // ---- coefficients -----------------------------------------------------------------------
  /// Weight of the link i -- i + e_a.
  [[nodiscard]] T weight(int a, const Index& i) const {
    return w_[a][static_cast<std::size_t>(checked(i, "weight"))];
  }
  /// Sets the weight of the link i -- i + e_a; throws input_error when i + e_a leaves the box or
  /// w is negative / not finite.
  void set_weight(int a, const Index& i, T w) {
    const auto o = checked(i, "set_weight");
    if (a < 0 || a >= D) raise<input_error>("LatticePoisson::set_weight: axis ", a, " not in [0, ", D, ")");
    if (i[a] + 1 >= n_[a] && w != T(0))
      raise<input_error>("LatticePoisson::set_weight: link along axis ", a, " from the last sample (", i[a],
                         ") leaves the box");
    if (!(w >= T(0)) || !std::isfinite(w))
      raise<input_error>("LatticePoisson::set_weight: weight ", w, " at axis ", a, " is not >= 0");
    w_[a][static_cast<std::size_t>(o)] = w;
  }
  [[nodiscard]] T diagonal(const Index& i) const {
    return c_[static_cast<std::size_t>(checked(i, "diagonal"))];
  }
  void set_diagonal(const Index& i, T c) {
    const auto o = checked(i, "set_diagonal");
    if (!(c >= T(0)) || !std::isfinite(c))
      raise<input_error>("LatticePoisson::set_diagonal: c = ", c, " is not >= 0");
    c_[static_cast<std::size_t>(o)] = c;
  }
  void add_diagonal(const Index& i, T c) { set_diagonal(i, diagonal(i) + c); }
  [[nodiscard]] bool active(const Index& i) const {
    return active_[static_cast<std::size_t>(checked(i, "active"))] != 0;
  }
  void set_active(const Index& i, bool on) {
    active_[static_cast<std::size_t>(checked(i, "set_active"))] = on ? 1 : 0;
  }

  /// Raw storage (offset order). weights(a)[o] is the link o -- o + stride(a); entries on the
  /// last layer along a must be 0 (validate()).
  [[nodiscard]] std::vector<T>& weights(int a) { return w_[a]; }
  [[nodiscard]] const std::vector<T>& weights(int a) const { return w_[a]; }
  [[nodiscard]] std::vector<T>& diagonal_terms() { return c_; }
  [[nodiscard]] const std::vector<T>& diagonal_terms() const { return c_; }
  [[nodiscard]] std::vector<std::uint8_t>& active_mask() { return active_; }
  [[nodiscard]] const std::vector<std::uint8_t>& active_mask() const { return active_; }
  [[nodiscard]] bool is_active(std::int64_t o) const { return active_[static_cast<std::size_t>(o)] != 0; }

  /// Weight of link o -- o + e_a as the operator sees it: 0 unless both ends are active.
  [[nodiscard]] T link(int a, std::int64_t o) const {
    const auto u = static_cast<std::size_t>(o);
    const T w = w_[a][u];
    if (w == T(0) || !active_[u]) return T(0);
    return active_[u + static_cast<std::size_t>(stride_[a])] ? w : T(0);
  }

  /// Dirichlet value 0 beyond the wall side (0 = low, 1 = high) of axis a, coupled with `weight`
  /// (1/h^2 for the usual ghost sample at distance h): adds weight to c of the wall's samples.
  void add_dirichlet_wall(int a, int side, T weight) {
    if (a < 0 || a >= D || (side != 0 && side != 1))
      raise<input_error>("LatticePoisson::add_dirichlet_wall: axis ", a, " side ", side);
    if (!(weight >= T(0)) || !std::isfinite(weight))
      raise<input_error>("LatticePoisson::add_dirichlet_wall: weight ", weight);
    for (std::int64_t o = 0; o < size_; ++o)
      if (index(o)[a] == (side == 0 ? 0 : n_[a] - 1)) c_[static_cast<std::size_t>(o)] += weight;
  }

  /// Makes sample i a Dirichlet sample with the given value: it becomes inactive, and each
  /// active neighbour j linked with weight w gets c_j += w and rhs_j += w * value. rhs (full box)
  /// gets rhs_i = 0. The order of eliminations does not matter.
  void eliminate(const Index& i, T value, Vector& rhs) {
    const auto o = checked(i, "eliminate");
    if (rhs.size() != size_)
      raise<input_error>("LatticePoisson::eliminate: rhs has ", rhs.size(), " entries, box ", size_);
    if (!std::isfinite(value))
      raise<input_error>("LatticePoisson::eliminate: value ", value, " is not finite");
    if (!active_[static_cast<std::size_t>(o)]) return;
    for (int a = 0; a < D; ++a) {
      if (i[a] + 1 < n_[a]) fold(o + stride_[a], w_[a][static_cast<std::size_t>(o)], value, rhs);
      if (i[a] > 0) fold(o - stride_[a], w_[a][static_cast<std::size_t>(o - stride_[a])], value, rhs);
    }
    active_[static_cast<std::size_t>(o)] = 0;
    rhs[o] = T(0);
  }
  /// eliminate() on every sample of the box boundary, with value(index).
  template <class F>
  void eliminate_boundary(F&& value, Vector& rhs) {
    for (std::int64_t o = 0; o < size_; ++o) {
      const Index i = index(o);
      bool b = false;
      for (int a = 0; a < D; ++a)
        b = b || i[a] == 0 || i[a] == n_[a] - 1;
      if (b) eliminate(i, static_cast<T>(value(i)), rhs);
    }
  }

  /// Throws input_error naming the first negative / non-finite weight or diagonal term, or a
  /// weight on a link that leaves the box.
  void validate() const {
    bool ok = true;
    for_each_line([&](std::int64_t o0, const std::array<bool, D>& has_next) {
      for (int k = 0; k < n_[0]; ++k) {
        const auto u = static_cast<std::size_t>(o0 + k);
        for (int a = 0; a < D; ++a) {
          const T w = w_[a][u];
          const bool last = a == 0 ? k + 1 >= n_[0] : !has_next[a];
          ok = ok && w >= T(0) && std::isfinite(w) && !(last && w != T(0));
        }
        ok = ok && c_[u] >= T(0) && std::isfinite(c_[u]);
      }
    });
    if (ok) return;
    for (std::int64_t o = 0; o < size_; ++o) { // slow pass: find and name the first bad entry
      const auto u = static_cast<std::size_t>(o);
      const Index i = index(o);
      for (int a = 0; a < D; ++a) {
        const T w = w_[a][u];
        if (!(w >= T(0)) || !std::isfinite(w))
          raise<input_error>("LatticePoisson: weight along axis ", a, " at ", fmt(i), " is ", w,
                             " (need finite >= 0)");
        if (w != T(0) && i[a] + 1 >= n_[a])
          raise<input_error>("LatticePoisson: weight along axis ", a, " at ", fmt(i),
                             " links outside the box");
      }
      if (!(c_[u] >= T(0)) || !std::isfinite(c_[u]))
        raise<input_error>("LatticePoisson: diagonal term at ", fmt(i), " is ", c_[u], " (need finite >= 0)");
    }
  }

  // ---- the operator -------------------------------------------------------------------------
  /// y = A x over the full box (y_i = 0 for inactive i). Models LinearOperator.
  void apply(const Vector& x, Vector& y) const {
    if (x.size() != size_)
      raise<input_error>("LatticePoisson::apply: x has ", x.size(), " entries, box ", size_);
    y.resize(size_);
    const std::int64_t lines = size_ / n_[0];
    parallel_for(
        0, lines,
        [&](std::int64_t l) {
          const std::int64_t o0 = l * n_[0];
          for (std::int64_t o = o0; o < o0 + n_[0]; ++o)
            y[o] = row_apply(x, o);
        },
        8);
  }
  /// The diagonal of A over the full box (0 for inactive samples).
  [[nodiscard]] Vector diagonal_vector() const {
    Vector d = Vector::Zero(size_);
    for (std::int64_t o = 0; o < size_; ++o) {
      if (!active_[static_cast<std::size_t>(o)]) continue;
      T s = c_[static_cast<std::size_t>(o)];
      const Index i = index(o);
      for (int a = 0; a < D; ++a) {
        s += link(a, o);
        if (i[a] > 0) s += link(a, o - stride_[a]);
      }
      d[o] = s;
    }
    return d;
  }

  /// Offsets of the active samples, ascending: unknown k of to_sparse() is sample active_offsets()[k].
  [[nodiscard]] std::vector<std::int64_t> active_offsets() const {
    std::vector<std::int64_t> out;
    for (std::int64_t o = 0; o < size_; ++o)
      if (active_[static_cast<std::size_t>(o)]) out.push_back(o);
    return out;
  }
  /// A as a sparse matrix over the active samples (in active_offsets() order).
  [[nodiscard]] Eigen::SparseMatrix<T> to_sparse() const {
    validate();
    std::vector<std::int64_t> id(static_cast<std::size_t>(size_), -1);
    std::int64_t m = 0;
    for (std::int64_t o = 0; o < size_; ++o)
      if (active_[static_cast<std::size_t>(o)]) id[static_cast<std::size_t>(o)] = m++;
    std::vector<Eigen::Triplet<T>> t;
    t.reserve(static_cast<std::size_t>(m) * (2 * D + 1));
    std::vector<T> diag(static_cast<std::size_t>(m), T(0));
    for (std::int64_t o = 0; o < size_; ++o) {
      const auto k = id[static_cast<std::size_t>(o)];
      if (k < 0) continue;
      diag[static_cast<std::size_t>(k)] += c_[static_cast<std::size_t>(o)];
      for (int a = 0; a < D; ++a) {
        const T w = link(a, o);
        if (w == T(0)) continue;
        const auto j = id[static_cast<std::size_t>(o + stride_[a])];
        t.emplace_back(static_cast<int>(k), static_cast<int>(j), -w);
        t.emplace_back(static_cast<int>(j), static_cast<int>(k), -w);
        diag[static_cast<std::size_t>(k)] += w;
        diag[static_cast<std::size_t>(j)] += w;
      }
    }
    for (std::int64_t k = 0; k < m; ++k)
      t.emplace_back(static_cast<int>(k), static_cast<int>(k), diag[static_cast<std::size_t>(k)]);
    Eigen::SparseMatrix<T> A(m, m);
    A.setFromTriplets(t.begin(), t.end());
    return A;
  }
  /// Full-box vector -> active unknowns (to_sparse() order).
  [[nodiscard]] Vector gather(const Vector& full) const {
    if (full.size() != size_)
      raise<input_error>("LatticePoisson::gather: vector has ", full.size(), " entries, box ", size_);
    const auto act = active_offsets();
    Vector v(static_cast<Eigen::Index>(act.size()));
    for (std::size_t k = 0; k < act.size(); ++k)
      v[static_cast<Eigen::Index>(k)] = full[act[k]];
    return v;
  }
  /// Active unknowns -> full-box vector (0 on inactive samples).
  [[nodiscard]] Vector scatter(const Vector& compact) const {
    const auto act = active_offsets();
    if (compact.size() != static_cast<Eigen::Index>(act.size()))
      raise<input_error>("LatticePoisson::scatter: vector has ", compact.size(), " entries, active samples ",
                         act.size());
    Vector v = Vector::Zero(size_);
    for (std::size_t k = 0; k < act.size(); ++k)
      v[act[k]] = compact[static_cast<Eigen::Index>(k)];
    return v;
  }

  /// Connected components of active samples through links of weight > 0, and which of them
  /// float (c = 0 on the whole component: A is singular there with the constant null space).
  [[nodiscard]] LatticeComponents components() const {
    // Union-find over the links (path halving, union to the smaller root), one pass over lines.
    std::vector<std::int64_t> parent(static_cast<std::size_t>(size_));
    for (std::int64_t o = 0; o < size_; ++o)
      parent[static_cast<std::size_t>(o)] = o;
    auto find = [&](std::int64_t o) {
      while (parent[static_cast<std::size_t>(o)] != o) {
        auto& p = parent[static_cast<std::size_t>(o)];
        p = parent[static_cast<std::size_t>(p)];
        o = p;
      }
      return o;
    };
    auto unite = [&](std::int64_t u, std::int64_t v) {
      u = find(u);
      v = find(v);
      if (u == v) return;
      if (u < v)
        parent[static_cast<std::size_t>(v)] = u;
      else
        parent[static_cast<std::size_t>(u)] = v;
    };
    for_each_line([&](std::int64_t o0, const std::array<bool, D>& has_next) {
      for (int k = 0; k < n_[0]; ++k) {
        const std::int64_t o = o0 + k;
        if (k + 1 < n_[0] && link(0, o) > T(0)) unite(o, o + 1);
        for (int a = 1; a < D; ++a)
          if (has_next[a] && link(a, o) > T(0)) unite(o, o + stride_[a]);
      }
    });
    LatticeComponents out;
    out.label.assign(static_cast<std::size_t>(size_), -1);
    std::vector<int> id_of_root(static_cast<std::size_t>(size_), -1);
    for (std::int64_t o = 0; o < size_; ++o) {
      const auto u = static_cast<std::size_t>(o);
      if (!active_[u]) continue;
      const auto r = static_cast<std::size_t>(find(o));
      if (id_of_root[r] < 0) { // components numbered in order of their first sample
        id_of_root[r] = out.count();
        out.size.push_back(0);
        out.floating.push_back(1);
      }
      const int id = id_of_root[r];
      out.label[u] = id;
      ++out.size[static_cast<std::size_t>(id)];
      if (c_[u] > T(0)) out.floating[static_cast<std::size_t>(id)] = 0;
    }
    return out;
  }

  /// f(first offset of the line, has_next) for every line along axis 0; has_next[a] (a >= 1)
  /// says whether the line has a neighbour line at +e_a inside the box.
  template <class F>
  void for_each_line(F&& f) const {
    const std::int64_t lines = size_ / n_[0];
    std::array<bool, D> has_next{};
    for (std::int64_t l = 0; l < lines; ++l) {
      std::int64_t r = l;
      for (int a = 1; a < D; ++a) {
        has_next[a] = static_cast<int>(r % n_[a]) + 1 < n_[a];
        r /= n_[a];
      }
      f(l * n_[0], has_next);
    }
  }

private:
  static std::string fmt(const Index& i) {
    std::string s = "(";
    for (int a = 0; a < D; ++a)
      s += std::to_string(i[a]) + (a + 1 < D ? ", " : ")");
    return s;
  }
  std::int64_t checked(const Index& i, const char* who) const {
    if (!in_box(i)) raise<input_error>("LatticePoisson::", who, ": index ", fmt(i), " outside the box");
    return offset(i);
  }
  void fold(std::int64_t j, T w, T value, Vector& rhs) {
    if (w == T(0) || !active_[static_cast<std::size_t>(j)]) return;
    c_[static_cast<std::size_t>(j)] += w;
    rhs[j] += w * value;
  }
  T row_apply(const Vector& x, std::int64_t o) const {
    const auto u = static_cast<std::size_t>(o);
    if (!active_[u]) return T(0);
    const T xi = x[o];
    T s = c_[u] * xi;
    std::int64_t r = o;
    for (int a = 0; a < D; ++a) {
      const int ia = static_cast<int>(r % n_[a]);
      r /= n_[a];
      if (ia + 1 < n_[a]) s += link(a, o) * (xi - x[o + stride_[a]]);
      if (ia > 0) s += link(a, o - stride_[a]) * (xi - x[o - stride_[a]]);
    }
    return s;
  }

  Index n_{};
  std::array<std::int64_t, D> stride_{};
  std::int64_t size_ = 0;
  std::array<std::vector<T>, D> w_{};
  std::vector<T> c_;
  std::vector<std::uint8_t> active_;
};

} // namespace anydim
