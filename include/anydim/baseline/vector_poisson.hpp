#pragma once
// Vector-Poisson potential reconstruction, the alternatives to sweeping of thesis §13.4 / Table 13.3
// (Ando et al. 2015; §9.3 eq. 9.12-9.15), on the closed box with the same exterior condition as
// Curl-Flow (psi_tan = 0 on the walls, eq. 12.1) and the same solver family (MultigridPCG):
//
//   min_psi  1/2 || C psi - u ||^2 + 1/2 || Div psi ||^2_interior nodes,   psi = 0 on boundary edges
//   =>  (C^T C + Div^T Div) psi = C^T u                                            (eq. 9.14)
//
// C = discrete_curl, Div the node divergence of an edge field (3D; a 2D stream function has no
// gauge term). C^T u is the discrete curl of u, which annihilates gradients: the solve recovers psi
// AND removes the divergent part of u at once (no pressure projection needed).
//  * CoupledVectorPoisson: one CG on all components stacked, applying the operator as written
//    (curl-transpose-curl plus grad-div, the dimensionally coupled form), preconditioned by one
//    V-cycle per component block;
//  * ComponentwiseVectorPoisson: on a uniform grid with these boundary conditions the cross terms
//    cancel (two perpendicular interior edges always share an interior node exactly when they
//    share a face), the operator is block diagonal (eq. 9.15), and each component is one scalar
//    Poisson problem on its edge lattice (Dirichlet across walls, Neumann-like along its own axis),
//    solved by MultigridPCG.
// Both give the Coulomb-gauge potential that sweep + boundary fix + gauge gives (to the solver
// tolerance), which the tests check.
#include <anydim/core/timer.hpp>
#include <anydim/curlflow/boundary.hpp>
#include <anydim/curlflow/gauge.hpp>
#include <anydim/solver/conjugate_gradient.hpp>
#include <anydim/solver/mgpcg.hpp>

#include <memory>
#include <vector>

namespace anydim {

namespace detail::cf {
/// C^T u: the transpose of discrete_curl, the discrete curl of face velocities on edges (2D: the
/// nodal vorticity). out_T(e) = sum_{b not in T} c_b [u_F(e - e_b) - u_F(e)], F = T + b.
template <int D, class T>
void curl_transpose(const FaceField<D, T>& u, PotentialField<D, T>& out) {
  const Lattice<D>& lat = u.lattice();
  const T ih = static_cast<T>(1.0 / lat.h());
  for (int c = 0; c < PotentialField<D, T>::components; ++c) {
    auto& o = out[c];
    const OrientationSet S = o.orientation();
    struct Term {
      const Field<D, T>* f;
      int b;
      T coef;
    };
    std::array<Term, D> terms{};
    int nt = 0;
    for (int b = 0; b < D; ++b) {
      if (contains(S, b)) continue;
      const OrientationSet F = S | (1u << b);
      int a = 0;
      while (contains(F, a))
        ++a; // the face normal
      terms[nt++] = Term{&normal_component(u, a), b, T(face_sign(a) * coboundary_sign(F, b)) * ih};
    }
    parallel_for_each_index<D>(o.extents(), [&](const IVec<D>& e) {
      T s = T(0);
      for (int t = 0; t < nt; ++t) {
        const auto& f = *terms[t].f;
        const int b = terms[t].b;
        if (e[b] >= 1) {
          IVec<D> m = e;
          m[b] -= 1;
          s += terms[t].coef * f(m);
        }
        if (e[b] < lat.cells(b)) s -= terms[t].coef * f(e);
      }
      o(e) = s;
    });
  }
}

/// discrete_curl into existing storage (same scales as grid/mac.hpp's discrete_curl).
template <int D, class T>
void curl_into(const PotentialField<D, T>& psi, FaceField<D, T>& out) {
  const T h = T(psi.lattice().h());
  std::array<T, PotentialField<D, T>::components> in{};
  in.fill(T(std::pow(h, D - 2)));
  std::array<T, FaceField<D, T>::components> os{};
  for (int a = 0; a < D; ++a)
    os[component_index<D>(face_set<D>(a))] = T(face_sign(a)) / T(std::pow(h, D - 1));
  coboundary(psi, out, in, os);
}

/// Shared set-up: per component, the scalar Poisson problem on its edge (2D: node) lattice with the
/// boundary edges eliminated (Dirichlet psi = 0), and the stacked layout.
template <int D, class T>
struct VectorPoissonProblem {
  static constexpr int P = PotentialField<D, T>::components;
  Lattice<D> lat;
  std::array<LatticePoisson<D, T>, P> problem;
  std::array<std::int64_t, P + 1> offset{};

  explicit VectorPoissonProblem(const Lattice<D>& l) : lat(l) {
    for (int c = 0; c < P; ++c) {
      const OrientationSet S = orientation_sets<D, D - 2>()[c];
      problem[c] = LatticePoisson<D, T>::uniform(lat.extents(S), lat.h());
      DenseVector<T> dummy = DenseVector<T>::Zero(problem[c].size());
      // Boundary edges (lying in a wall) are Dirichlet: eliminated with value 0.
      for (std::int64_t o = 0; o < problem[c].size(); ++o) {
        const IVec<D> i = problem[c].index(o);
        if (lat.on_boundary(S, i)) problem[c].eliminate(i, T(0), dummy);
      }
      offset[c + 1] = offset[c] + problem[c].size();
    }
  }
};
} // namespace detail::cf

template <int D>
struct VectorPoissonOptions {
  MultigridOptions solver = [] {
    MultigridOptions o;
    o.tolerance = 1e-6;
    o.max_iterations = 500;
    o.precision = MultigridPrecision::single; // float V-cycle, double CG: same tolerance, ~1.2x per iteration
    return o;
  }();
  int ghost = 0;          ///< ghost layers of the returned potential
  bool warm_start = true; ///< start each solve from the previous potential
};

/// What the last vector-Poisson solve did.
struct VectorPoissonReport {
  int iterations = 0;             ///< CG iterations (sum over components for the componentwise solve)
  double relative_residual = 0.0; ///< worst relative residual
  bool converged = false;
};

/// One CG on the stacked components with the coupled operator C^T C + Div^T Div (Ando 2015 style).
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class CoupledVectorPoisson {
public:
  static constexpr int dimension = D;
  using Vector = DenseVector<T>;

  explicit CoupledVectorPoisson(const Lattice<D>& lat, VectorPoissonOptions<D> options = {})
      : vp_(std::make_unique<detail::cf::VectorPoissonProblem<D, T>>(lat)),
        ws_(std::make_unique<Workspace>(lat)), opt_(options), psi_(lat, options.ghost) {
    for (int c = 0; c < P; ++c)
      mg_[c] = std::make_unique<MultigridPreconditioner<D, T>>(vp_->problem[c], opt_.solver);
  }

  /// psi from (possibly divergent) u on the closed box: the wall fluxes are ignored (closed walls).
  const PotentialField<D, T>& solve(const FaceField<D, T>& u) {
    if (!(u.lattice() == vp_->lat))
      raise<input_error>("CoupledVectorPoisson: face field lives on a different lattice");
    validate_face_velocity(u, ExteriorBoundary<D>::closed_box(), -1.0,
                           std::numeric_limits<double>::infinity());
    Vector b;
    {
      auto s = timer_.scope("rhs");
      PotentialField<D, T> rhs(vp_->lat);
      detail::cf::curl_transpose(u, rhs);
      b.setZero(vp_->offset[P]);
      for (int c = 0; c < P; ++c) {
        const auto& f = rhs[c];
        for (std::int64_t o = 0; o < vp_->problem[c].size(); ++o)
          if (vp_->problem[c].is_active(o)) b[vp_->offset[c] + o] = f.data()[o];
      }
    }
    {
      auto s = timer_.scope("coupled solve");
      CGOptions co;
      co.tolerance = opt_.solver.tolerance;
      co.max_iterations = opt_.solver.max_iterations;
      ConjugateGradient<Operator, BlockPreconditioner> cg(Operator{vp_.get(), ws_.get()},
                                                          BlockPreconditioner{vp_.get(), &mg_, {}, {}}, co);
      if (x_.size() != b.size() || !opt_.warm_start) x_.setZero(b.size());
      const SolveReport r = cg.solve(b, x_);
      report_ = VectorPoissonReport{r.iterations, r.relative_residual, r.converged};
      timer_.add_iterations("coupled solve", r.iterations);
    }
    for (int c = 0; c < P; ++c) {
      auto& f = psi_[c];
      f.for_each([&](const IVec<D>& i) { f(i) = x_[vp_->offset[c] + vp_->problem[c].offset(i)]; });
    }
    return psi_;
  }

  [[nodiscard]] const PotentialField<D, T>& potential() const { return psi_; }
  [[nodiscard]] const VectorPoissonReport& report() const { return report_; }
  [[nodiscard]] const StageTimer& timer() const { return timer_; }
  [[nodiscard]] StageTimer& timer() { return timer_; }

private:
  static constexpr int P = PotentialField<D, T>::components;
  using Problem = detail::cf::VectorPoissonProblem<D, T>;

  /// Work buffers of the operator (one set per reconstruction, reused by every application).
  struct Workspace {
    PotentialField<D, T> psi, out;
    FaceField<D, T> faces;
    DenseVector<T> q;
    explicit Workspace(const Lattice<D>& lat) : psi(lat), out(lat), faces(lat) {}
  };
  /// y = (C^T C + Div^T Div) x on the stacked vector (0 on the Dirichlet boundary edges).
  struct Operator {
    using Scalar = T;
    const Problem* vp = nullptr;
    Workspace* ws = nullptr;
    [[nodiscard]] Eigen::Index rows() const { return static_cast<Eigen::Index>(vp->offset[P]); }
    void apply(const Vector& x, Vector& y) const {
      auto& psi = ws->psi;
      auto& out = ws->out;
      for (int c = 0; c < P; ++c)
        std::copy(x.data() + vp->offset[c], x.data() + vp->offset[c + 1], psi[c].data());
      detail::cf::curl_into(psi, ws->faces);
      detail::cf::curl_transpose(ws->faces, out);
      if constexpr (D == 3) {
        // Div^T Div x = -grad(div x), div at interior nodes only (the gauge term of eq. 9.14).
        detail::cf::potential_divergence_rows(psi, ws->q);
        ws->q = -ws->q;
        detail::cf::add_gradient(out, ws->q);
      }
      y.resize(x.size());
      for (int c = 0; c < P; ++c) {
        const T* o = out[c].data();
        const auto& act = vp->problem[c].active_mask();
        T* yc = y.data() + vp->offset[c];
        const std::int64_t n = vp->problem[c].size();
        for (std::int64_t k = 0; k < n; ++k)
          yc[k] = act[static_cast<std::size_t>(k)] ? o[k] : T(0);
      }
    }
  };
  /// One V-cycle per component block.
  struct BlockPreconditioner {
    using Scalar = T;
    const Problem* vp = nullptr;
    std::array<std::unique_ptr<MultigridPreconditioner<D, T>>, P>* mg = nullptr;
    Vector r_, z_;
    void apply(const Vector& r, Vector& z) {
      z.resize(r.size());
      for (int c = 0; c < P; ++c) {
        const auto n = vp->offset[c + 1] - vp->offset[c];
        r_ = r.segment(vp->offset[c], n);
        (*mg)[c]->apply(r_, z_);
        z.segment(vp->offset[c], n) = z_;
      }
    }
  };

  std::unique_ptr<Problem> vp_;
  std::unique_ptr<Workspace> ws_;
  VectorPoissonOptions<D> opt_;
  std::array<std::unique_ptr<MultigridPreconditioner<D, T>>, P> mg_{};
  PotentialField<D, T> psi_;
  Vector x_;
  VectorPoissonReport report_{};
  StageTimer timer_;
};

/// Three (2D: one) independent scalar Poisson solves, one per potential component (eq. 9.15).
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class ComponentwiseVectorPoisson {
public:
  static constexpr int dimension = D;
  using Vector = DenseVector<T>;

  explicit ComponentwiseVectorPoisson(const Lattice<D>& lat, VectorPoissonOptions<D> options = {})
      : vp_(std::make_unique<detail::cf::VectorPoissonProblem<D, T>>(lat)), opt_(options),
        psi_(lat, options.ghost) {
    for (int c = 0; c < P; ++c)
      solver_[c] = std::make_unique<MultigridPCG<D, T>>(vp_->problem[c], opt_.solver);
  }

  const PotentialField<D, T>& solve(const FaceField<D, T>& u) {
    if (!(u.lattice() == vp_->lat))
      raise<input_error>("ComponentwiseVectorPoisson: face field lives on a different lattice");
    validate_face_velocity(u, ExteriorBoundary<D>::closed_box(), -1.0,
                           std::numeric_limits<double>::infinity());
    PotentialField<D, T> rhs(vp_->lat);
    {
      auto s = timer_.scope("rhs");
      detail::cf::curl_transpose(u, rhs);
    }
    report_ = VectorPoissonReport{0, 0.0, true};
    for (int c = 0; c < P; ++c) {
      auto s = timer_.scope("component solves");
      Vector b = Eigen::Map<const Vector>(rhs[c].data(), vp_->problem[c].size());
      if (!opt_.warm_start) x_[c].setZero(b.size());
      const SolveReport r = solver_[c]->solve(b, x_[c]);
      report_.iterations += r.iterations;
      report_.relative_residual = std::max(report_.relative_residual, r.relative_residual);
      report_.converged = report_.converged && r.converged;
      timer_.add_iterations("component solves", r.iterations);
      auto& f = psi_[c];
      f.for_each([&](const IVec<D>& i) { f(i) = x_[c][vp_->problem[c].offset(i)]; });
    }
    return psi_;
  }

  [[nodiscard]] const PotentialField<D, T>& potential() const { return psi_; }
  [[nodiscard]] const VectorPoissonReport& report() const { return report_; }
  [[nodiscard]] const StageTimer& timer() const { return timer_; }
  [[nodiscard]] StageTimer& timer() { return timer_; }

private:
  static constexpr int P = PotentialField<D, T>::components;
  std::unique_ptr<detail::cf::VectorPoissonProblem<D, T>> vp_;
  VectorPoissonOptions<D> opt_;
  std::array<std::unique_ptr<MultigridPCG<D, T>>, P> solver_{};
  std::array<Vector, P> x_{};
  PotentialField<D, T> psi_;
  VectorPoissonReport report_{};
  StageTimer timer_;
};

} // namespace anydim
