#pragma once
// 3D boundary fix and Coulomb gauge (thesis §12.1.2, eq. 12.6-12.7, Fig. 12.3-12.4; docs/design.md §1.3).
//
// Any psi with curl psi = u can be changed by a nodal gradient without changing u (eq. 12.5):
//  1. boundary fix (eq. 12.6): phi_BC on the boundary nodes with psi_tan + grad phi_BC = tau on the
//     boundary edges. Every wall closed: tau = 0. psi_tan is then a closed 1-cochain on the
//     boundary surface (zero normal flux), hence exact, and phi_BC is found by traversal
//     (phi_next = phi_prev - h psi_e, Fig. 12.3) over a spanning tree of the boundary edge graph
//     from phi = 0 at a corner -- after sweeping only the z = zmax plane carries non-zero values,
//     exactly the thesis's construction, but any psi (Silberman's, say) works. With inflow or open
//     walls tau cannot vanish (the circulation around a wall equals its net flux), and phi_BC is
//     the least-squares choice min ||psi_tan + grad phi_BC||^2 over the boundary edges (one sparse
//     direct solve on the boundary surface graph): the smallest tangential potential carrying the
//     prescribed fluxes. tau stays closed on closed walls, which is what exact ramping needs.
//     psi <- psi + grad phi_BC on every edge touching the boundary.
//  2. gauge (eq. 12.7): nodal Poisson  div grad phi = -div psi  at interior nodes, phi = 0 on the
//     boundary (the boundary data went into step 1), by MultigridPCG warm-started from the previous
//     phi; psi <- psi + grad phi. Then div psi = 0 at interior nodes to the solver tolerance and the
//     boundary edges keep tau.
// 2D needs neither: the stream function's null space is a constant. PotentialSolver<2> compiles no
// gauge code (docs/design.md §1.9).
#include <anydim/core/timer.hpp>
#include <anydim/curlflow/sweep.hpp>
#include <anydim/solver/sparse_direct.hpp>

#include <memory>
#include <optional>
#include <vector>

namespace anydim {

namespace detail::cf {
/// Calls f(index) for every index of the box [0, extent) that lies on its boundary.
template <int D, class F>
void for_each_boundary_index(const IVec<D>& extent, F&& f) {
  IVec<D> lo{}, hi = extent;
  hi[0] = 1;
  // Rows along axis 0: a row inside the box only touches the boundary at its two ends.
  for_each_index<D>(lo, hi, [&](const IVec<D>& r) {
    bool row_on_boundary = false;
    for (int a = 1; a < D; ++a)
      row_on_boundary = row_on_boundary || r[a] == 0 || r[a] == extent[a] - 1;
    IVec<D> i = r;
    if (row_on_boundary) {
      for (i[0] = 0; i[0] < extent[0]; ++i[0])
        f(const_cast<const IVec<D>&>(i));
    } else {
      i[0] = 0;
      f(const_cast<const IVec<D>&>(i));
      if (extent[0] > 1) {
        i[0] = extent[0] - 1;
        f(const_cast<const IVec<D>&>(i));
      }
    }
  });
}

template <int D>
bool on_box_boundary(const IVec<D>& i, const IVec<D>& extent) {
  for (int a = 0; a < D; ++a)
    if (i[a] == 0 || i[a] == extent[a] - 1) return true;
  return false;
}

/// Node-based divergence of an edge potential at interior nodes: sum_a (psi_a(i) - psi_a(i - e_a)) / h.
template <class T>
void potential_divergence_rows(const PotentialField<3, T>& psi, DenseVector<T>& out) {
  const Lattice<3>& lat = psi.lattice();
  const IVec<3> ne{lat.cells(0) + 1, lat.cells(1) + 1, lat.cells(2) + 1};
  out.resize(static_cast<Eigen::Index>(ne[0]) * ne[1] * ne[2]);
  out.setZero();
  const T ih = static_cast<T>(1.0 / lat.h());
  const auto& px = psi[0];
  const auto& py = psi[1];
  const auto& pz = psi[2];
  parallel_for(
      1, ne[2] - 1,
      [&](std::int64_t k) {
        for (int j = 1; j < ne[1] - 1; ++j) {
          const T* x = &px(IVec<3>{0, j, static_cast<int>(k)});
          const T* y0 = &py(IVec<3>{0, j, static_cast<int>(k)});
          const T* y1 = &py(IVec<3>{0, j - 1, static_cast<int>(k)});
          const T* z0 = &pz(IVec<3>{0, j, static_cast<int>(k)});
          const T* z1 = &pz(IVec<3>{0, j, static_cast<int>(k) - 1});
          T* o = out.data() + (static_cast<std::int64_t>(k) * ne[1] + j) * ne[0];
          for (int i = 1; i < ne[0] - 1; ++i)
            o[i] = (x[i] - x[i - 1] + y0[i] - y1[i] + z0[i] - z1[i]) * ih;
        }
      },
      1);
}

/// psi_a(i) += (phi(i + e_a) - phi(i)) / h on every edge, phi a full node-box vector.
template <class T>
void add_gradient(PotentialField<3, T>& psi, const DenseVector<T>& phi) {
  const Lattice<3>& lat = psi.lattice();
  const IVec<3> ne{lat.cells(0) + 1, lat.cells(1) + 1, lat.cells(2) + 1};
  const T ih = static_cast<T>(1.0 / lat.h());
  const std::int64_t sy = ne[0], sz = static_cast<std::int64_t>(ne[0]) * ne[1];
  parallel_for(
      0, ne[2],
      [&](std::int64_t kk) {
        const int k = static_cast<int>(kk);
        for (int j = 0; j < ne[1]; ++j) {
          const T* p = phi.data() + k * sz + j * sy;
          T* x = &psi[0](IVec<3>{0, j, k});
          for (int i = 0; i + 1 < ne[0]; ++i)
            x[i] += (p[i + 1] - p[i]) * ih;
          if (j + 1 < ne[1]) {
            T* y = &psi[1](IVec<3>{0, j, k});
            for (int i = 0; i < ne[0]; ++i)
              y[i] += (p[i + sy] - p[i]) * ih;
          }
          if (k + 1 < ne[2]) {
            T* z = &psi[2](IVec<3>{0, j, k});
            for (int i = 0; i < ne[0]; ++i)
              z[i] += (p[i + sz] - p[i]) * ih;
          }
        }
      },
      1);
}
} // namespace detail::cf

/// Largest |div psi| over interior nodes (the Coulomb-gauge residual, eq. 12.7), 3D.
template <class T>
double max_interior_potential_divergence(const PotentialField<3, T>& psi) {
  DenseVector<T> d;
  detail::cf::potential_divergence_rows(psi, d);
  return d.size() ? static_cast<double>(d.cwiseAbs().maxCoeff()) : 0.0;
}

/// Largest |psi| over boundary edges (edges lying in a box wall): psi_tan of eq. 12.1.
template <class T>
double max_boundary_tangential_potential(const PotentialField<3, T>& psi) {
  const Lattice<3>& lat = psi.lattice();
  double m = 0;
  for (int c = 0; c < 3; ++c)
    psi[c].for_each([&](const IVec<3>& i) {
      if (lat.on_boundary(psi[c].orientation(), i)) m = std::max(m, std::abs(static_cast<double>(psi[c](i))));
    });
  return m;
}

/// The boundary fix of eq. 12.6 (see the file comment) for one lattice and set of walls. Everything
/// but psi is fixed by the lattice: the spanning tree of the boundary edge graph and, with inflow or
/// open walls, the factorisation of the least-squares normal matrix (the graph Laplacian of the
/// boundary surface) are built once at construction; apply() is then one traversal, or one
/// right-hand side and one solve with the stored factor. (Refactorising every step cost 0.17 s per
/// step at 64^3 in bench_smoke_step, the traversal and sweep together 2 ms.)
template <class T = double>
requires Real<T>
class BoundaryFix {
public:
  BoundaryFix(const Lattice<3>& lat, const ExteriorBoundary<3>& bc)
      : lat_(lat), ne_{lat.cells(0) + 1, lat.cells(1) + 1, lat.cells(2) + 1},
        st_{1, ne_[0], static_cast<std::int64_t>(ne_[0]) * ne_[1]}, least_squares_(!bc.all_closed()) {
    const std::int64_t total = st_[2] * ne_[2];
    // An edge from node i along a lies in a wall iff i is at an extreme of some other axis.
    auto boundary_edge = [&](const IVec<3>& i, int a) {
      for (int b = 0; b < 3; ++b)
        if (b != a && (i[b] == 0 || i[b] == ne_[b] - 1)) return true;
      return false;
    };
    // Boundary nodes in BFS order from the corner (0, 0, 0); the tree edge that reached each one.
    std::vector<int> id(static_cast<std::size_t>(total), -1); // compact id of boundary nodes
    order_.reserve(static_cast<std::size_t>(2 * (st_[2] + ne_[0] * ne_[2] + ne_[1] * ne_[2])));
    id[0] = 0;
    order_.push_back(0);
    if (!least_squares_) tree_.push_back(TreeEdge{}); // node 0: phi = 0, no edge
    for (std::size_t q = 0; q < order_.size(); ++q) {
      const std::int64_t o = order_[q];
      const IVec<3> i = index_of(o);
      for (int a = 0; a < 3; ++a) {
        for (int dir = -1; dir <= 1; dir += 2) {
          IVec<3> j = i;
          j[a] += dir;
          if (j[a] < 0 || j[a] >= ne_[a]) continue;
          const IVec<3>& from = dir > 0 ? i : j; // the edge runs from `from` along +a
          if (!boundary_edge(from, a)) continue;
          const std::int64_t oj = off(j);
          if (id[static_cast<std::size_t>(oj)] >= 0) continue;
          id[static_cast<std::size_t>(oj)] = static_cast<int>(order_.size());
          order_.push_back(oj);
          if (!least_squares_) tree_.push_back(TreeEdge{o, a, from, dir}); // the traversal's only input
        }
      }
    }
    if (!least_squares_) return;
    // min sum_e (psi_e + (phi_j - phi_i)/h)^2 over boundary edges, phi_0 = 0 (node 0 removed).
    const Eigen::Index m = static_cast<Eigen::Index>(order_.size()) - 1;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(m) * 9);
    Eigen::VectorXd diag = Eigen::VectorXd::Zero(m);
    for (const std::int64_t o : order_) {
      const IVec<3> i = index_of(o);
      for (int a = 0; a < 3; ++a) {
        if (i[a] + 1 >= ne_[a] || !boundary_edge(i, a)) continue;
        IVec<3> j = i;
        j[a] += 1;
        const int ki = id[static_cast<std::size_t>(o)] - 1, kj = id[static_cast<std::size_t>(off(j))] - 1;
        edges_.push_back(LsqEdge{ki, kj, a, i});
        if (ki >= 0) diag[ki] += 1.0;
        if (kj >= 0) diag[kj] += 1.0;
        if (ki >= 0 && kj >= 0) {
          t.emplace_back(ki, kj, -1.0);
          t.emplace_back(kj, ki, -1.0);
        }
      }
    }
    for (Eigen::Index k = 0; k < m; ++k)
      t.emplace_back(k, k, diag[k]);
    Eigen::SparseMatrix<double> A(m, m);
    A.setFromTriplets(t.begin(), t.end());
    solver_ = std::make_unique<DirectSolver<double>>();
    solver_->compute(A);
  }

  /// Returns phi_BC on the node box (zero in the interior) and adds grad phi_BC to psi on every
  /// edge touching the boundary. psi must live on the lattice given at construction.
  DenseVector<T> apply(PotentialField<3, T>& psi) {
    if (!(psi.lattice() == lat_))
      raise<input_error>("BoundaryFix: the potential lives on a different lattice");
    const double h = lat_.h();
    DenseVector<T> phi = DenseVector<T>::Zero(st_[2] * ne_[2]);
    if (!least_squares_) {
      // Tree edge: psi_e + (phi_to - phi_from)/h = 0 along +a (BFS order: the parent is set).
      for (std::size_t q = 1; q < order_.size(); ++q) {
        const TreeEdge& e = tree_[q];
        const T pe = psi[e.axis](e.from);
        phi[order_[q]] =
            e.dir > 0 ? phi[e.parent] - static_cast<T>(h) * pe : phi[e.parent] + static_cast<T>(h) * pe;
      }
    } else {
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(order_.size()) - 1);
      for (const LsqEdge& e : edges_) {
        const double pe =
            static_cast<double>(psi[e.axis](e.from)) * h; // scaled by h^2: (h psi_e + phi_j - phi_i)^2
        if (e.ki >= 0) rhs[e.ki] += pe;
        if (e.kj >= 0) rhs[e.kj] -= pe;
      }
      const Eigen::VectorXd x = solver_->solve(rhs);
      for (std::size_t q = 1; q < order_.size(); ++q)
        phi[order_[q]] = static_cast<T>(x[static_cast<Eigen::Index>(q) - 1]);
    }
    // psi += grad phi_BC on edges touching the boundary (each edge once).
    const T ih = static_cast<T>(1.0 / h);
    for (const std::int64_t o : order_) {
      const IVec<3> i = index_of(o);
      for (int a = 0; a < 3; ++a) {
        if (i[a] + 1 < ne_[a]) {
          IVec<3> j = i;
          j[a] += 1;
          psi[a](i) += (phi[off(j)] - phi[o]) * ih;
        }
        if (i[a] > 0) {
          IVec<3> j = i;
          j[a] -= 1;
          if (!detail::cf::on_box_boundary<3>(j, ne_)) psi[a](j) += (phi[o] - phi[off(j)]) * ih;
        }
      }
    }
    return phi;
  }

private:
  struct TreeEdge {
    std::int64_t parent = 0; // node the edge came from (BFS)
    int axis = 0;
    IVec<3> from{}; // the edge runs from `from` along +axis
    int dir = 1;    // +1: the new node is at from + e_axis; -1: it is `from`
  };
  struct LsqEdge {
    int ki, kj; // unknowns of the edge's ends (-1: node 0, fixed at phi = 0)
    int axis;
    IVec<3> from;
  };
  [[nodiscard]] std::int64_t off(const IVec<3>& i) const { return i[0] + st_[1] * i[1] + st_[2] * i[2]; }
  [[nodiscard]] IVec<3> index_of(std::int64_t o) const {
    return IVec<3>{static_cast<int>(o % ne_[0]), static_cast<int>((o / ne_[0]) % ne_[1]),
                   static_cast<int>(o / st_[2])};
  }
  Lattice<3> lat_;
  IVec<3> ne_;
  std::array<std::int64_t, 3> st_;
  bool least_squares_;
  std::vector<std::int64_t> order_;
  std::vector<TreeEdge> tree_;
  std::vector<LsqEdge> edges_;
  std::unique_ptr<DirectSolver<double>> solver_;
};

/// One-off boundary fix (builds a BoundaryFix and applies it): see BoundaryFix.
template <class T>
DenseVector<T> boundary_fix(PotentialField<3, T>& psi, const ExteriorBoundary<3>& bc) {
  return BoundaryFix<T>(psi.lattice(), bc).apply(psi);
}

/// The Coulomb-gauge solve of eq. 12.7 with zero Dirichlet data (the boundary fix is applied
/// first): owns the node problem, its multigrid hierarchy and the warm-start phi.
template <class T = double>
requires Real<T>
class GaugeCorrection {
public:
  using Vector = DenseVector<T>;
  GaugeCorrection(const Lattice<3>& lat, MultigridOptions options) : lat_(lat) {
    problem_ = LatticePoisson<3, T>::nodes(lat);
    Vector dummy = Vector::Zero(problem_.size());
    problem_.eliminate_boundary([](const IVec<3>&) { return 0.0; }, dummy);
    solver_ = std::make_unique<MultigridPCG<3, T>>(problem_, options);
  }
  /// psi <- psi + grad phi with div grad phi = -div psi at interior nodes; phi warm-starts from the
  /// previous call unless warm_start is false.
  SolveReport correct(PotentialField<3, T>& psi, bool warm_start = true) {
    detail::cf::potential_divergence_rows(psi, rhs_);
    if (!warm_start) phi_.setZero(0);
    report_ = solver_->solve(rhs_, phi_);
    detail::cf::add_gradient(psi, phi_);
    return report_;
  }
  [[nodiscard]] const Vector& phi() const { return phi_; }
  [[nodiscard]] const SolveReport& report() const { return report_; }
  [[nodiscard]] MultigridPCG<3, T>& solver() { return *solver_; }

private:
  Lattice<3> lat_;
  LatticePoisson<3, T> problem_;
  std::unique_ptr<MultigridPCG<3, T>> solver_;
  Vector rhs_, phi_;
  SolveReport report_{};
};

template <int D>
struct PotentialOptions {
  ExteriorBoundary<D> boundary = ExteriorBoundary<D>::closed_box();
  double divergence_tolerance = 1e-5; ///< see SweepOptions
  double wall_tolerance = 1e-12;
  bool project_first = false;
  ProjectionOptions projection{};
  /// Coulomb-gauge solve (3D): MultigridPCG to this relative residual.
  MultigridOptions gauge = [] {
    MultigridOptions o;
    o.tolerance = 1e-6;
    o.max_iterations = 200;
    o.precision = MultigridPrecision::single; // float V-cycle, double CG: same tolerance, ~1.2x per iteration
    return o;
  }();
  bool warm_start = true;    ///< start the gauge solve from the previous phi
  bool gauge_correct = true; ///< false: sweep (+ boundary fix) only
  int ghost = 0;             ///< ghost layers of the owned potential (CurlFlow<D, N>::ghost_layers)
};

/// What the last PotentialSolver::solve did.
struct PotentialReport {
  double max_speed = 0.0;        ///< max |u| of the input
  double input_divergence = 0.0; ///< max |div u| of the (projected) input
  SolveReport projection{};      ///< pressure solve (project_first)
  SolveReport gauge{};           ///< Coulomb-gauge solve (3D)
};

/// Potential reconstruction for a fixed lattice (thesis Alg. 2, lines 1-3 on a box): input check
/// (or projection), parallel sweeping, and in 3D the boundary fix and the Coulomb gauge. Owns the
/// potential (with ghost layers for CurlFlow), the solvers and the warm-start state; per-stage
/// times are in timer() ("check", "project", "sweep", "boundary fix", "gauge").
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class PotentialSolver {
public:
  static constexpr int dimension = D;
  explicit PotentialSolver(const Lattice<D>& lat, PotentialOptions<D> options = {})
      : lat_(lat), opt_(std::move(options)), psi_(lat, opt_.ghost) {
    if constexpr (D == 3) {
      if (opt_.gauge_correct) gauge_.emplace(lat, opt_.gauge);
    }
  }

  /// Reconstructs psi with discrete_curl(psi) = u (the projected u with project_first).
  const PotentialField<D, T>& solve(const FaceField<D, T>& u);

  [[nodiscard]] const PotentialField<D, T>& potential() const { return psi_; }
  [[nodiscard]] PotentialField<D, T>& potential() { return psi_; }
  [[nodiscard]] const PotentialReport& report() const { return report_; }
  [[nodiscard]] const StageTimer& timer() const { return timer_; }
  [[nodiscard]] StageTimer& timer() { return timer_; }
  [[nodiscard]] const PotentialOptions<D>& options() const { return opt_; }
  [[nodiscard]] const Lattice<D>& lattice() const { return lat_; }
  /// The projected input of the last solve (project_first only).
  [[nodiscard]] const FaceField<D, T>& projected_velocity() const { return projected_; }

private:
  struct NoGauge {};
  Lattice<D> lat_;
  PotentialOptions<D> opt_;
  PotentialField<D, T> psi_;
  std::conditional_t<D == 3, std::optional<GaugeCorrection<T>>, NoGauge> gauge_{};
  std::conditional_t<D == 3, DenseVector<T>, NoGauge> phi_bc_{};
  std::conditional_t<D == 3, std::optional<BoundaryFix<T>>, NoGauge> boundary_fix_{};
  std::unique_ptr<PressureProjection<D, T>> projection_;
  FaceField<D, T> projected_;
  PotentialReport report_{};
  StageTimer timer_;
};

template <int D, class T>
requires GridDimension<D> && Real<T>
const PotentialField<D, T>& PotentialSolver<D, T>::solve(const FaceField<D, T>& u) {
  if (!(u.lattice() == lat_)) raise<input_error>("PotentialSolver: face field lives on a different lattice");
  report_ = PotentialReport{};
  const FaceField<D, T>* src = &u;
  if (opt_.project_first) {
    auto s = timer_.scope("project");
    if (!projection_)
      projection_ = std::make_unique<PressureProjection<D, T>>(lat_, opt_.boundary, opt_.projection);
    projected_ = u;
    report_.projection = projection_->project(projected_);
    src = &projected_;
  } else {
    timer_.skip("project");
  }
  {
    auto s = timer_.scope("check");
    const auto chk = validate_face_velocity(
        *src, opt_.boundary, opt_.project_first ? -1.0 : opt_.divergence_tolerance, opt_.wall_tolerance);
    report_.max_speed = chk.max_speed;
    report_.input_divergence = chk.max_divergence;
  }
  {
    auto s = timer_.scope("sweep");
    detail::cf::sweep_into(*src, psi_);
  }
  if constexpr (D == 3) {
    {
      auto s = timer_.scope("boundary fix");
      if (!boundary_fix_) boundary_fix_.emplace(lat_, opt_.boundary); // once: the tree / factor
      phi_bc_ = boundary_fix_->apply(psi_);
    }
    if (gauge_) {
      auto s = timer_.scope("gauge");
      report_.gauge = gauge_->correct(psi_, opt_.warm_start);
      timer_.add_iterations("gauge", report_.gauge.iterations);
    } else {
      timer_.skip("gauge");
    }
  }
  return psi_;
}

} // namespace anydim
