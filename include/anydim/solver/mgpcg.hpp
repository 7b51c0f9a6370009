#pragma once
// Multigrid-preconditioned conjugate gradient on a LatticePoisson problem (McAdams, Sifakis &
// Teran 2010 style; issue 3): matrix-free, the preconditioner is one symmetric V-cycle.
//
//  * Hierarchy: coarsening by 2 per axis (odd extents are padded: coarse extent ceil(n/2)); a
//    coarse sample is active when any of its 2^D children is; coarse link weights are the
//    average of the fine child links crossing the coarse face, times 1/4 (rediscretisation at
//    spacing 2h, which keeps cut-cell face fractions as fractional coarse weights); the coarse
//    diagonal term c is restricted likewise (sum of the children's c / 2^(D-1), times 1/4).
//  * Transfers: prolongation P = cell-centred multilinear interpolation (weights 3/4, 1/4 per
//    axis) from the active coarse samples, renormalised per fine sample so that P reproduces
//    constants next to walls, solids and padding; restriction R = P^T / 2^D exactly, so that
//    the V-cycle is symmetric.
//  * Smoothing: red-black Gauss-Seidel (pre: red then black, post: black then red) or damped
//    Jacobi, `sweeps` times before and after the coarse correction: the post-smoother is the
//    adjoint of the pre-smoother, so the V-cycle is a symmetric positive definite preconditioner.
//  * Coarsest level (<= coarsest_size active samples): dense symmetric pseudo-inverse (exact
//    solve; handles the singular floating components).
//  * Null space: connected components of active samples without Dirichlet coupling (c = 0) are
//    singular with the constant null space. b and every preconditioned residual are projected to
//    zero mean per such component; the solution has zero mean there and the report states
//    null_space_dimension and the removed incompatible part of b (rhs_null_fraction).
//
// Vectors (rhs and solution) are over the full index box of the problem (problem.size()
// entries, LatticePoisson::offset order). Entries of inactive samples are ignored on input and 0
// on output.
//
// Usage (nodal Dirichlet problem, e.g. the Coulomb gauge of eq. 12.7, -lap(phi) = div(psi)):
//   auto P = LatticePoisson<3>::nodes(lattice);             // weights 1/h^2
//   DenseVector<double> b = div_psi;                        // full node box
//   P.eliminate_boundary([&](const IVec<3>& i) { return phi_bc(i); }, b);
//   MultigridPCG<3> mg(P, {.tolerance = 1e-8});
//   SolveReport rep = mg.solve(b, phi);                     // phi: warm start in, solution out
//   // boundary nodes of phi come back 0: write phi_bc there.
// Cell-centred pressure with cut cells (eq. 9.9-9.10): LatticePoisson<D>::cells(lattice), face
// fractions / h^2 as weights(a), open walls via add_dirichlet_wall / diagonal_terms(), solid
// cells inactive; a closed fluid region floats and is solved with zero mean pressure.
#include <anydim/core/errors.hpp>
#include <anydim/core/symmetric_eigen.hpp>
#include <anydim/solver/conjugate_gradient.hpp>
#include <anydim/solver/detail/multigrid_level.hpp>
#include <anydim/solver/detail/vector_ops.hpp>
#include <anydim/solver/lattice_poisson.hpp>
#include <anydim/solver/solver_concepts.hpp>

#include <algorithm>
#include <Eigen/Dense>
#include <memory>
#include <type_traits>
#include <vector>

namespace anydim {

enum class MultigridSmoother { red_black_gauss_seidel, damped_jacobi };

/// Arithmetic of the V-cycle. `working`: the solver's scalar. `single`: a float hierarchy inside a
/// double solve (mixed precision) -- the fine operator, the Krylov vectors and the stopping test
/// stay in double, so a converged solve meets the same relative-residual tolerance; only the
/// preconditioner (an approximate inverse anyway) is rounded to float, which halves the memory
/// traffic of the V-cycle (measured 1.2x per iteration at 128^3, bench_poisson). Where to use it:
/// moderate tolerances (>= 1e-8 or so). test_mgpcg asserts 1e-10 within +2 iterations of double on
/// Dirichlet, Neumann and cut-cell sphere problems, but on cut-cell problems with a large dynamic
/// range (a hydrostatic pressure under gravity, test_fluid) CG stagnated near 1e-7 relative
/// residual: the float round-off of the V-cycle is then no longer small against the residual.
/// So the library default stays `working`; the Coulomb gauge (tolerance 1e-6, where only the
/// potential's smoothness depends on it) and the vector Poisson baselines use `single`.
enum class MultigridPrecision { working, single };

struct MultigridOptions {
  double tolerance = 1e-6;  ///< relative residual ||b' - A x||_2 / ||b'||_2
  int max_iterations = 500; ///< CG iteration cap
  MultigridSmoother smoother = MultigridSmoother::red_black_gauss_seidel;
  int sweeps = 2; ///< pre- and post-smoothing sweeps per level
  double jacobi_omega = 2.0 / 3.0;
  std::int64_t coarsest_size = 64; ///< coarsen until a level has at most this many active samples
  int max_levels = 24;
  bool throw_on_failure = false;                              ///< solver_error instead of converged = false
  MultigridPrecision precision = MultigridPrecision::working; ///< V-cycle arithmetic (double solves)
};

/// One symmetric multigrid V-cycle for a LatticePoisson operator: models Preconditioner on
/// full-box vectors. Owns the level hierarchy; also applies the fine operator (apply_operator).
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class MultigridPreconditioner {
public:
  using Scalar = T;
  using Vector = DenseVector<T>;

  MultigridPreconditioner() = default;
  template <class S>
  MultigridPreconditioner(const LatticePoisson<D, S>& problem, const MultigridOptions& options) {
    setup(problem, options);
  }

  /// (Re)builds the hierarchy for a problem (e.g. after the weights changed). The problem's
  /// scalar S may differ from T (coefficients are rounded to T).
  template <class S>
  void setup(const LatticePoisson<D, S>& problem, const MultigridOptions& options) {
    problem.validate();
    opt_ = options;
    if (opt_.sweeps < 1)
      raise<input_error>("MultigridPreconditioner: sweeps = ", opt_.sweeps, " (need >= 1)");
    // Damped Jacobi converges in the A-norm for omega * lambda_max(D^-1 A) < 2, and
    // lambda_max(D^-1 A) <= 2 for these diagonally dominant operators: omega in (0, 1).
    if (!(opt_.jacobi_omega > 0 && opt_.jacobi_omega < 1))
      raise<input_error>("MultigridPreconditioner: jacobi_omega = ", opt_.jacobi_omega, " not in (0, 1)");
    levels_.clear();
    levels_.emplace_back();
    auto& L0 = levels_.back();
    L0.resize(problem.extent());
    // Effective weights: a link counts only between two active samples (validate() made the
    // last layer along each axis zero, so u + stride is read only for in-box links).
    const auto& act = problem.active_mask();
    for (std::size_t u = 0; u < act.size(); ++u) {
      L0.active[u] = act[u] ? 1 : 0;
      L0.c[u] = act[u] ? static_cast<T>(problem.diagonal_terms()[u]) : T(0);
    }
    for (int a = 0; a < D; ++a) {
      const auto& w = problem.weights(a);
      const auto st = static_cast<std::size_t>(problem.stride(a));
      parallel_for(
          0, L0.size,
          [&](std::int64_t o) {
            const auto u = static_cast<std::size_t>(o);
            L0.w[a][u] = (w[u] != S(0) && act[u] && act[u + st]) ? static_cast<T>(w[u]) : T(0);
          },
          4096);
    }
    L0.finish_diagonal();
    single_.reset();
    if (opt_.precision == MultigridPrecision::single && !std::is_same_v<T, float>) {
      // Mixed precision: this level 0 applies the operator in T (and keeps c, so that
      // promote_to_working() can build the T hierarchy); the V-cycle runs on a float hierarchy.
      MultigridOptions inner = opt_;
      inner.precision = MultigridPrecision::working;
      single_ = std::make_unique<MultigridPreconditioner<D, float>>(problem, inner);
      return;
    }
    build_hierarchy();
  }

  /// Mixed precision -> working precision: builds the T hierarchy from the fine level and drops
  /// the float one (MultigridPCG's fallback when a mixed-precision solve does not converge).
  void promote_to_working() {
    if (!single_) return;
    single_.reset();
    DenseVector<float>().swap(rf_);
    DenseVector<float>().swap(zf_);
    opt_.precision = MultigridPrecision::working;
    build_hierarchy();
  }

private:
  void build_hierarchy() {
    levels_.resize(1);
    levels_[0].r.assign(static_cast<std::size_t>(levels_[0].size), T(0));
    while (static_cast<int>(levels_.size()) < opt_.max_levels &&
           levels_.back().active_count > opt_.coarsest_size && levels_.back().size > 1)
      coarsen();
    for (auto& L : levels_)
      std::vector<T>().swap(L.c);
    build_coarsest();
  }

public:
  [[nodiscard]] int levels() const { return single_ ? single_->levels() : static_cast<int>(levels_.size()); }
  [[nodiscard]] IVec<D> level_extent(int l) const {
    return single_ ? single_->level_extent(l) : levels_.at(static_cast<std::size_t>(l)).n;
  }
  [[nodiscard]] std::int64_t level_active(int l) const {
    return single_ ? single_->level_active(l) : levels_.at(static_cast<std::size_t>(l)).active_count;
  }
  /// True when the V-cycle runs in float inside a T = double solve (MultigridPrecision::single).
  [[nodiscard]] bool mixed_precision() const { return static_cast<bool>(single_); }
  [[nodiscard]] std::int64_t size() const { return levels_.empty() ? 0 : levels_[0].size; }
  /// Bytes held by the hierarchy (operator, transfer weights, work vectors, coarsest inverse).
  [[nodiscard]] std::size_t memory_bytes() const {
    std::size_t b =
        static_cast<std::size_t>(coarse_inv_.size()) * sizeof(T) + coarse_ids_.size() * sizeof(std::int64_t);
    for (const auto& L : levels_)
      b += L.bytes();
    if (single_)
      b += single_->memory_bytes() + static_cast<std::size_t>(rf_.size() + zf_.size()) * sizeof(float);
    return b;
  }

  /// y = A x on the fine level (full box, 0 on inactive samples).
  void apply_operator(const Vector& x, Vector& y) const {
    const auto& L = levels_[0];
    y.resize(L.size);
    T* yp = y.data();
    detail::level_rows(L, x.data(), [&](std::int64_t o, T ax) { yp[o] = ax; });
  }

  /// z = V-cycle(r): one symmetric V-cycle from a zero initial guess. Preconditioner model.
  void apply(const Vector& r, Vector& z) {
    if (levels_.empty()) raise<input_error>("MultigridPreconditioner: apply() before setup()");
    if (r.size() != levels_[0].size)
      raise<input_error>("MultigridPreconditioner: residual has ", r.size(), " entries, box ",
                         levels_[0].size);
    if (single_) {
      detail::cast_into(r, rf_);
      single_->apply(rf_, zf_);
      detail::cast_into(zf_, z);
      return;
    }
    z.resize(r.size());
    vcycle(0, r.data(), z.data());
  }

private:
  using Level = detail::MgLevel<D, T>;

  void coarsen() {
    const std::size_t lf = levels_.size() - 1;
    IVec<D> nc{};
    for (int a = 0; a < D; ++a)
      nc[a] = (levels_[lf].n[a] + 1) / 2;
    levels_.emplace_back();
    Level& F = levels_[lf];
    Level& C = levels_.back();
    C.resize(nc);
    const T half_face = T(1) / static_cast<T>(1 << (D - 1));
    const T scale = T(0.25) * half_face; // 1/4: spacing 2h; 1/2^(D-1): average over the coarse face
    parallel_for(
        0, C.size,
        [&](std::int64_t oc) {
          const auto uc = static_cast<std::size_t>(oc);
          IVec<D> I{};
          std::int64_t r = oc;
          for (int a = 0; a < D; ++a) {
            I[a] = static_cast<int>(r % nc[a]);
            r /= nc[a];
          }
          bool act = false;
          T csum = T(0);
          std::array<T, D> wsum{};
          for (int m = 0; m < (1 << D); ++m) {
            IVec<D> f{};
            bool in = true;
            for (int a = 0; a < D; ++a) {
              f[a] = 2 * I[a] + ((m >> a) & 1);
              in = in && f[a] < F.n[a];
            }
            if (!in) continue;
            std::int64_t of = 0;
            for (int a = 0; a < D; ++a)
              of += f[a] * F.s[a];
            const auto uf = static_cast<std::size_t>(of);
            if (!F.active[uf]) continue;
            act = true;
            csum += F.c[uf];
            // Fine links crossing the face between coarse I and I + e_a start at children with
            // offset 1 along a and end in the next coarse sample's children.
            for (int a = 0; a < D; ++a)
              if (((m >> a) & 1) == 1 && f[a] + 1 < F.n[a]) wsum[a] += F.w[a][uf];
          }
          C.active[uc] = act ? 1 : 0;
          if (!act) return;
          C.c[uc] = scale * csum;
          for (int a = 0; a < D; ++a)
            C.w[a][uc] = I[a] + 1 < nc[a] ? scale * wsum[a] : T(0);
        },
        1024);
    // A coarse link needs both ends active (a fine link ends in an active fine child, so its
    // coarse end is active; this only guards padding).
    for (std::int64_t oc = 0; oc < C.size; ++oc)
      for (int a = 0; a < D; ++a) {
        auto& w = C.w[a][static_cast<std::size_t>(oc)];
        if (w != T(0) && !C.active[static_cast<std::size_t>(oc + C.s[a])]) w = T(0);
      }
    C.finish_diagonal();
    C.x.assign(static_cast<std::size_t>(C.size), T(0));
    C.b.assign(static_cast<std::size_t>(C.size), T(0));
    C.r.assign(static_cast<std::size_t>(C.size), T(0));
    // Transfer intermediates of F -> C: E_k = (nc_0..nc_{k-1}, n_k..n_{D-1}).
    for (int k = 1; k < D; ++k) {
      std::int64_t sz = 1;
      for (int a = 0; a < D; ++a)
        sz *= a < k ? nc[a] : F.n[a];
      F.tmp[k].assign(static_cast<std::size_t>(sz), T(0));
    }
    // pnorm_f = 1 / (P applied to the coarse active indicator)(f) on active fine samples.
    std::vector<T> chi(static_cast<std::size_t>(C.size));
    for (std::int64_t o = 0; o < C.size; ++o)
      chi[static_cast<std::size_t>(o)] = C.active[static_cast<std::size_t>(o)] ? T(1) : T(0);
    F.pnorm.assign(static_cast<std::size_t>(F.size), T(0));
    std::vector<T> q(static_cast<std::size_t>(F.size), T(0));
    prolong(lf, chi.data(), [&](std::int64_t o, T v) { q[static_cast<std::size_t>(o)] = v; });
    for (std::int64_t o = 0; o < F.size; ++o) {
      const auto u = static_cast<std::size_t>(o);
      F.pnorm[u] = F.active[u] && q[u] > T(0) ? T(1) / q[u] : T(0);
    }
  }

  /// g(fine offset, (P_raw xc)(f)): interpolation without the pnorm factor, from level l+1 to l.
  template <class G>
  void prolong(std::size_t l, const T* xc, G&& g) {
    Level& F = levels_[l];
    const Level& C = levels_[l + 1];
    IVec<D> e = C.n; // current extent, coarse along axes < k+1
    const T* in = xc;
    for (int k = D - 1; k >= 1; --k) {
      const auto v = detail::axis_view<D>(e, k);
      T* out = F.tmp[k].data();
      detail::prolong_axis(in, v, F.n[k], [&](std::int64_t o, T val) { out[o] = val; });
      e[k] = F.n[k];
      in = out;
    }
    detail::prolong_axis(in, detail::axis_view<D>(e, 0), F.n[0], g);
  }

  /// out (level l+1) = R in (level l), in already multiplied by pnorm.
  void restrict_to(std::size_t l, const T* in, T* out) {
    Level& F = levels_[l];
    IVec<D> e = F.n;
    for (int k = 0; k < D; ++k) {
      const auto v = detail::axis_view<D>(e, k);
      T* dst = k + 1 < D ? F.tmp[k + 1].data() : out;
      detail::restrict_axis(in, v, dst);
      e[k] = (e[k] + 1) / 2;
      in = dst;
    }
  }

  void build_coarsest() {
    const Level& L = levels_.back();
    coarse_ids_.clear();
    std::vector<std::int64_t> id(static_cast<std::size_t>(L.size), -1);
    for (std::int64_t o = 0; o < L.size; ++o)
      if (L.active[static_cast<std::size_t>(o)]) {
        id[static_cast<std::size_t>(o)] = static_cast<std::int64_t>(coarse_ids_.size());
        coarse_ids_.push_back(o);
      }
    const auto m = static_cast<Eigen::Index>(coarse_ids_.size());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
    for (Eigen::Index k = 0; k < m; ++k) {
      const std::int64_t o = coarse_ids_[static_cast<std::size_t>(k)];
      A(k, k) = static_cast<double>(L.d[static_cast<std::size_t>(o)]);
      for (int a = 0; a < D; ++a) {
        const double w = static_cast<double>(L.w[a][static_cast<std::size_t>(o)]);
        if (w == 0.0) continue;
        const auto j = static_cast<Eigen::Index>(id[static_cast<std::size_t>(o + L.s[a])]);
        A(k, j) = A(j, k) = -w;
      }
    }
    coarse_inv_.resize(m, m);
    if (m == 0) return;
    // Symmetric pseudo-inverse V diag(1 / lambda) V^T: eigenvalues below 1e-10 * max are the
    // (constant) null space. Dense O(m^3) through core/symmetric_eigen.hpp (m <= coarsest_size,
    // 64 by default: ~0.3 ms), which costs a TU ~5 s less to compile than SelfAdjointEigenSolver.
    SymmetricEigen es;
    if (!symmetric_eigen(A.data(), static_cast<int>(m), es))
      throw solver_error("multigrid: the coarsest-level operator has a non-finite entry");
    double top = 1e-300;
    for (const double l : es.lambda)
      top = std::max(top, std::abs(l));
    const double cut = 1e-10 * top;
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < m; ++i) {
        double s = 0.0;
        for (Eigen::Index k = 0; k < m; ++k) {
          const double l = es.lambda[static_cast<std::size_t>(k)];
          if (l > cut)
            s += es.vector(static_cast<int>(i), static_cast<int>(k)) *
                 es.vector(static_cast<int>(j), static_cast<int>(k)) / l;
        }
        coarse_inv_(i, j) = static_cast<T>(s);
      }
    coarse_b_.resize(m);
    coarse_x_.resize(m);
  }

  void smooth(Level& L, const T* b, T* x, bool pre) {
    if (opt_.smoother == MultigridSmoother::red_black_gauss_seidel) {
      for (int s = 0; s < opt_.sweeps; ++s)
        detail::level_rb_sweep(L, b, x, pre ? 0 : 1);
    } else {
      const T omega = static_cast<T>(opt_.jacobi_omega);
      T* r = L.r.data();
      for (int s = 0; s < opt_.sweeps; ++s) {
        detail::level_rows(L, x, [&](std::int64_t o, T ax) { r[o] = b[o] - ax; });
        const T* id = L.inv_d.data();
        parallel_for(
            0, L.size, [&](std::int64_t o) { x[o] += omega * id[o] * r[o]; }, 4096);
      }
    }
  }

  void vcycle(std::size_t l, const T* b, T* x) {
    Level& L = levels_[l];
    if (l + 1 == levels_.size()) {
      for (std::size_t k = 0; k < coarse_ids_.size(); ++k)
        coarse_b_[static_cast<Eigen::Index>(k)] = b[coarse_ids_[k]];
      // x_c = A_c^+ b_c, column by column (m <= coarsest_size): a plain loop rather than Eigen's GEMV,
      // whose blocked kernels each TU that instantiates the multigrid (float and double) would compile
      const Eigen::Index m = coarse_inv_.rows();
      coarse_x_.setZero();
      for (Eigen::Index j = 0; j < m; ++j) {
        const T bj = coarse_b_[j];
        const T* col = coarse_inv_.data() + j * m;
        for (Eigen::Index i = 0; i < m; ++i)
          coarse_x_[i] += col[i] * bj;
      }
      std::fill(x, x + L.size, T(0));
      for (std::size_t k = 0; k < coarse_ids_.size(); ++k)
        x[coarse_ids_[k]] = coarse_x_[static_cast<Eigen::Index>(k)];
      return;
    }
    std::fill(x, x + L.size, T(0));
    smooth(L, b, x, true);
    // r~ = pnorm * (b - A x): the fine factor of R = P^T / 2^D.
    T* r = L.r.data();
    const T* pn = L.pnorm.data();
    detail::level_rows(L, x, [&](std::int64_t o, T ax) { r[o] = pn[o] * (b[o] - ax); });
    Level& C = levels_[l + 1];
    restrict_to(l, r, C.b.data());
    vcycle(l + 1, C.b.data(), C.x.data());
    prolong(l, C.x.data(), [&](std::int64_t o, T v) { x[o] += pn[o] * v; });
    smooth(L, b, x, false);
  }

  MultigridOptions opt_{};
  std::vector<Level> levels_;
  std::unique_ptr<MultigridPreconditioner<D, float>> single_; // mixed precision: the float V-cycle
  DenseVector<float> rf_, zf_;
  std::vector<std::int64_t> coarse_ids_;
  Eigen::Matrix<T, -1, -1> coarse_inv_;
  Vector coarse_b_, coarse_x_;
};

namespace detail {
/// The fine-level operator of a MultigridPreconditioner as a LinearOperator (non-owning).
template <int D, class T>
struct MgOperator {
  using Scalar = T;
  const MultigridPreconditioner<D, T>* mg = nullptr;
  [[nodiscard]] Eigen::Index rows() const { return static_cast<Eigen::Index>(mg->size()); }
  void apply(const DenseVector<T>& x, DenseVector<T>& y) const { mg->apply_operator(x, y); }
};
/// Non-owning Preconditioner reference.
template <int D, class T>
struct MgPreconditionerRef {
  using Scalar = T;
  MultigridPreconditioner<D, T>* mg = nullptr;
  void apply(const DenseVector<T>& r, DenseVector<T>& z) { mg->apply(r, z); }
};
} // namespace detail

/// MultigridPCG<D, T> mg(problem, options); SolveReport rep = mg.solve(b, x);
/// b and x over the full index box (problem.size() entries; inactive entries ignored / set 0);
/// x is the initial guess (warm start) and receives the solution.
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class MultigridPCG {
public:
  using Scalar = T;
  using Vector = DenseVector<T>;

  /// Validates the problem (input_error), builds the hierarchy and the null-space components.
  explicit MultigridPCG(const LatticePoisson<D, T>& problem, MultigridOptions options = {})
      : state_(std::make_unique<State>()) {
    setup(problem, options);
  }

  /// Rebuilds for new coefficients (same or different box).
  void setup(const LatticePoisson<D, T>& problem, MultigridOptions options) {
    opt_ = options;
    state_->mg.setup(problem, opt_);
    state_->active = problem.active_mask();
    // Floating components: zero-mean projection per component.
    const LatticeComponents comp = problem.components();
    std::vector<int> map(static_cast<std::size_t>(comp.count()), -1);
    int nf = 0;
    for (int k = 0; k < comp.count(); ++k)
      if (comp.floating[static_cast<std::size_t>(k)]) map[static_cast<std::size_t>(k)] = nf++;
    state_->n_floating = nf;
    state_->label.assign(static_cast<std::size_t>(problem.size()), -1);
    state_->count.assign(static_cast<std::size_t>(nf), 0.0);
    for (std::size_t o = 0; o < state_->label.size(); ++o) {
      const int k = comp.label[o];
      if (k >= 0 && map[static_cast<std::size_t>(k)] >= 0) {
        state_->label[o] = map[static_cast<std::size_t>(k)];
        state_->count[static_cast<std::size_t>(map[static_cast<std::size_t>(k)])] += 1.0;
      }
    }
    CGOptions co;
    co.tolerance = opt_.tolerance;
    co.max_iterations = opt_.max_iterations;
    co.throw_on_failure = false; // solve() decides (after the mixed-precision fallback)
    state_->cg =
        Cg(detail::MgOperator<D, T>{&state_->mg}, detail::MgPreconditionerRef<D, T>{&state_->mg}, co);
    if (nf > 0) {
      State* s = state_.get();
      state_->cg.set_projector([s](Vector& v) { s->project(v); }, nf);
    }
  }

  /// Solves A x = b from the initial guess x (resized to zero when its size is wrong).
  SolveReport solve(const Vector& b, Vector& x) {
    const std::int64_t n = state_->mg.size();
    if (b.size() != n)
      raise<input_error>("MultigridPCG: right-hand side has ", b.size(), " entries, box ", n);
    Vector& bm = state_->bm; // persists across solves (no per-solve allocation)
    bm = b;
    if (x.size() != n) x = Vector::Zero(n);
    const auto& act = state_->active;
    detail::for_chunks(n, [&](std::int64_t s, std::int64_t e) {
      for (std::int64_t o = s; o < e; ++o)
        if (!act[static_cast<std::size_t>(o)]) {
          bm[o] = T(0);
          x[o] = T(0);
        }
    });
    if (!state_->mg.mixed_precision()) return finish(state_->cg.solve(bm, x));
    // Mixed precision: if the float V-cycle cannot carry CG to the tolerance (it can stagnate
    // near 1e-7 on problems with a large dynamic range) or breaks down, continue from the
    // current iterate with the working-precision hierarchy, once; the report counts both runs.
    Vector x0 = x;
    SolveReport first;
    bool ok = false;
    try {
      first = state_->cg.solve(bm, x);
      ok = first.converged;
    } catch (const solver_error&) {
      x = x0; // a breakdown (non-positive r.z) leaves no usable iterate
    }
    if (ok) return state_->last = first;
    if (const auto i = detail::first_non_finite(x); i >= 0) x = x0;
    state_->mg.promote_to_working();
    SolveReport second = state_->cg.solve(bm, x);
    second.iterations += first.iterations;
    ++state_->fallbacks;
    return finish(second);
  }
  /// Solves from a zero initial guess.
  Vector solve(const Vector& b) {
    Vector x = Vector::Zero(b.size());
    solve(b, x);
    return x;
  }

  [[nodiscard]] const SolveReport& report() const { return state_->last; }
  /// Mixed-precision solves that fell back to the working-precision hierarchy (0 or 1: the
  /// fallback is permanent for this solver).
  [[nodiscard]] int precision_fallbacks() const { return state_->fallbacks; }
  [[nodiscard]] const MultigridOptions& options() const { return opt_; }
  [[nodiscard]] int levels() const { return state_->mg.levels(); }
  [[nodiscard]] int null_space_dimension() const { return state_->n_floating; }
  [[nodiscard]] MultigridPreconditioner<D, T>& preconditioner() { return state_->mg; }
  /// Bytes of the hierarchy plus the null-space labels (not counting the CG work vectors, 4 per solve).
  [[nodiscard]] std::size_t memory_bytes() const {
    return state_->mg.memory_bytes() + state_->label.capacity() * sizeof(int) + state_->active.capacity();
  }

private:
  SolveReport finish(const SolveReport& r) {
    state_->last = r;
    if (!r.converged && opt_.throw_on_failure)
      raise<solver_error>("MultigridPCG: no convergence in ", r.iterations, " iterations (relative residual ",
                          r.relative_residual, ", tolerance ", opt_.tolerance, ")");
    return r;
  }
  using Cg = ConjugateGradient<detail::MgOperator<D, T>, detail::MgPreconditionerRef<D, T>>;
  struct State {
    MultigridPreconditioner<D, T> mg;
    Cg cg;
    std::vector<std::uint8_t> active;
    std::vector<int> label; // floating component per sample, -1 otherwise
    Vector bm;              // b with inactive entries zeroed
    int fallbacks = 0;
    SolveReport last{};
    std::vector<double> count;
    int n_floating = 0;
    void project(Vector& v) const {
      const auto n = static_cast<std::int64_t>(label.size());
      const std::size_t K = count.size();
      const std::int64_t nc = detail::chunk_count(n);
      std::vector<double> part(static_cast<std::size_t>(nc) * K, 0.0);
      detail::for_chunks(n, [&](std::int64_t s, std::int64_t e) {
        double* p = part.data() + static_cast<std::size_t>(s / detail::vector_chunk) * K;
        for (std::int64_t o = s; o < e; ++o)
          if (const int k = label[static_cast<std::size_t>(o)]; k >= 0) p[k] += static_cast<double>(v[o]);
      });
      std::vector<T> mean(K, T(0));
      for (std::size_t k = 0; k < K; ++k) {
        double sum = 0.0;
        for (std::int64_t c = 0; c < nc; ++c)
          sum += part[static_cast<std::size_t>(c) * K + k];
        mean[k] = static_cast<T>(sum / count[k]);
      }
      detail::for_chunks(n, [&](std::int64_t s, std::int64_t e) {
        for (std::int64_t o = s; o < e; ++o)
          if (const int k = label[static_cast<std::size_t>(o)]; k >= 0)
            v[o] -= mean[static_cast<std::size_t>(k)];
      });
    }
  };
  MultigridOptions opt_{};
  std::unique_ptr<State> state_;
};

} // namespace anydim
