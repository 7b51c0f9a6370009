#pragma once
// Cut-cell pressure projection (thesis §9.2, eq. 9.5-9.10; Ng et al. 2009 finite volumes), one code
// path over D, with the exterior wall types of curlflow/boundary.hpp (§9.2.1):
//   closed -- free-slip static wall: u_n = 0, Neumann pressure;
//   inflow -- prescribed normal velocity (inflow or outflow, a wind tunnel): Neumann pressure;
//   open   -- p = 0 beyond the wall (Dirichlet): the wall flux comes out of the solve.
//
// With q = dt p / (rho h) and the cut-cell flux sum F_i(u) = sum_a W(i+e_a) u_a(i+e_a) - W(i) u_a(i)
// (h^D times eq. 9.9 / 9.10; V_s = 0 for static solids), the update u_f <- u_f - (q_{i+1} - q_i) on
// every face with W > 0 makes F_i(u_new) = F_i(u) + (A q)_i, where A is the LatticePoisson
// operator with link weights W (the face fractions, Ng et al. 2009) and c_i = W of open-wall faces.
// So A q = -F(u) is solved by MultigridPCG, warm-started from the previous pressure (when that
// guess beats zero); the residual of
// the solve IS the remaining discrete divergence: |div u_new|_i = |r_i| / h <= tol ||F(u)||_2 / h.
//
// Fraction floor. Faces with 0 < W < face_fraction_floor (default 1e-3) are treated as closed
// (W = 0, u = 0): each carries less than 1e-3 h^{D-1} |u| of flux, a sliver below the O(h^2) error
// of the piecewise-planar interface, and the floor bounds the ratio of the operator's coefficients
// by 1 / floor (measured on a 128^3 sphere: 40 MGPCG iterations with floor 1e-6, 20 with 1e-3, 14
// with 1e-2). The projected field is exactly divergence free for the floored geometry and, since
// closed faces carry u = 0, for the raw one too. Nothing is divided by a
// fraction. Floating components (no open wall) have the constant null space, which MultigridPCG
// removes per component; their net prescribed wall flux must vanish (input_error otherwise).
#include <anydim/core/parallel.hpp>
#include <anydim/curlflow/boundary.hpp>
#include <anydim/grid/cut_cell.hpp>
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/solver/lattice_poisson.hpp>
#include <anydim/solver/mgpcg.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace anydim {

/// Normal velocity (along +axis) prescribed on the inflow walls: value[a][side].
template <int D>
using WallVelocities = std::array<std::array<double, 2>, D>;

struct CutCellProjectionOptions {
  MultigridOptions solver = [] {
    MultigridOptions o;
    o.tolerance = 1e-10;
    o.max_iterations = 300;
    return o;
  }();
  double face_fraction_floor = 1e-3; ///< faces with W below it are closed (see the file comment)
  bool throw_on_failure = true;      ///< solver_error when the solve does not converge
};

/// What one projection did.
struct ProjectionReport {
  SolveReport solve;             ///< the MultigridPCG report (iterations, relative residual)
  double rhs_norm = 0.0;         ///< ||F(u)||_2 before the solve (flux units, h^{D-1} u)
  double max_divergence = 0.0;   ///< max_i |div u_new|_i (eq. 9.9 / 9.10, per unit volume) afterwards
  double divergence_bound = 0.0; ///< tol * ||F(u)||_2 / h: what the solver tolerance guarantees
  bool skipped = false;          ///< dt = 0 or no active cell: nothing solved
  bool warm_started = false;     ///< the previous pressure was the initial guess
};

template <int D>
requires GridDimension<D>
class CutCellProjection {
public:
  using Vector = DenseVector<double>;
  using Index = IVec<D>;

  /// Builds the weighted Poisson problem and its multigrid hierarchy for a static geometry.
  /// Throws input_error when the solid covers the whole domain, when a non-finite wall velocity is
  /// given, or when a region without an open wall receives a net prescribed flux (unsolvable).
  CutCellProjection(const CutCellGeometry<D>& geometry, const ExteriorBoundary<D>& walls,
                    const WallVelocities<D>& wall_velocity = {}, CutCellProjectionOptions options = {})
      : g_(&geometry), walls_(walls), vel_(wall_velocity), opt_(options), W_(geometry.lattice()),
        problem_(LatticePoisson<D>::cells(geometry.lattice())) {
    const Lattice<D>& lat = geometry.lattice();
    if (!(opt_.face_fraction_floor >= 0.0 && opt_.face_fraction_floor < 1.0))
      raise<input_error>("CutCellProjection: face_fraction_floor = ", opt_.face_fraction_floor,
                         " (need 0 <= floor < 1)");
    for (int a = 0; a < D; ++a)
      for (int s = 0; s < 2; ++s)
        require_finite(vel_[a][s], "CutCellProjection: wall velocity");
    // Floored face fractions.
    for (int a = 0; a < D; ++a) {
      auto& w = normal_component(W_, a);
      const auto& w0 = normal_component(geometry.face_fractions(), a);
      w.for_each([&](const Index& i) { w(i) = w0(i) >= opt_.face_fraction_floor ? w0(i) : 0.0; });
    }
    // Operator: link weights across interior faces, Dirichlet terms on open walls.
    for (int a = 0; a < D; ++a) {
      auto& lw = problem_.weights(a);
      std::fill(lw.begin(), lw.end(), 0.0);
    }
    std::fill(problem_.diagonal_terms().begin(), problem_.diagonal_terms().end(), 0.0);
    for (int a = 0; a < D; ++a) {
      const auto& w = normal_component(W_, a);
      const int n = lat.cells(a);
      w.for_each([&](const Index& i) {
        const double wf = w(i);
        if (wf == 0.0) return;
        Index lo = i;
        lo[a] -= 1;
        if (i[a] > 0 && i[a] < n)
          problem_.weights(a)[static_cast<std::size_t>(problem_.offset(lo))] = wf;
        else if (i[a] == 0 && walls_.type(a, 0) == WallType::open)
          problem_.add_diagonal(i, wf);
        else if (i[a] == n && walls_.type(a, 1) == WallType::open)
          problem_.add_diagonal(lo, wf);
      });
    }
    // Active cells: those with an open face (a link or a Dirichlet term).
    auto& act = problem_.active_mask();
    std::int64_t n_active = 0;
    for (std::int64_t o = 0; o < problem_.size(); ++o) {
      const Index i = problem_.index(o);
      bool open = problem_.diagonal_terms()[static_cast<std::size_t>(o)] > 0.0;
      for (int a = 0; a < D && !open; ++a) {
        if (problem_.weights(a)[static_cast<std::size_t>(o)] > 0.0) open = true;
        if (i[a] > 0 && problem_.weights(a)[static_cast<std::size_t>(o - problem_.stride(a))] > 0.0)
          open = true;
      }
      act[static_cast<std::size_t>(o)] = open ? 1 : 0;
      n_active += open ? 1 : 0;
    }
    if (n_active == 0) {
      bool any_face = false;
      for (int a = 0; a < D; ++a)
        normal_component(W_, a).for_each(
            [&](const Index& i) { any_face = any_face || normal_component(W_, a)(i) > 0.0; });
      if (!any_face)
        raise<input_error>("CutCellProjection: the solid covers the whole domain (every face fraction is 0: "
                           "no fluid to project)");
    }
    check_solvable();
    if (n_active > 0) solver_ = std::make_unique<MultigridPCG<D>>(problem_, opt_.solver);
  }

  /// The projection refers to the geometry: a temporary would dangle.
  CutCellProjection(CutCellGeometry<D>&&, const ExteriorBoundary<D>&, const WallVelocities<D>& = {},
                    CutCellProjectionOptions = {}) = delete;

  [[nodiscard]] const LatticePoisson<D>& problem() const { return problem_; }
  /// The face fractions the projection uses (the geometry's, floored; see the file comment).
  [[nodiscard]] const FaceField<D>& face_weights() const { return W_; }
  [[nodiscard]] const ExteriorBoundary<D>& walls() const { return walls_; }
  [[nodiscard]] const WallVelocities<D>& wall_velocities() const { return vel_; }
  [[nodiscard]] const CutCellGeometry<D>& geometry() const { return *g_; }
  [[nodiscard]] std::int64_t active_cells() const {
    std::int64_t n = 0;
    for (auto v : problem_.active_mask())
      n += v ? 1 : 0;
    return n;
  }

  /// Sets the wall and solid faces (closed: 0, inflow: prescribed, W = 0: 0), then projects u in
  /// place (eq. 9.5) and updates the physical pressure p (CellField; also the warm start).
  ProjectionReport project(FaceField<D>& u, CellField<D>& p, double dt, double density = 1.0) {
    const Lattice<D>& lat = g_->lattice();
    if (!(u.lattice() == lat) || !(p.lattice() == lat))
      raise<input_error>("CutCellProjection: velocity / pressure live on a different lattice");
    require_finite(dt, "CutCellProjection: dt");
    if (!(density > 0.0) || !std::isfinite(density))
      raise<input_error>("CutCellProjection: density ", density, " is not positive");
    apply_face_conditions(u);
    ProjectionReport rep;
    if (dt <= 0.0 || !solver_) {
      rep.skipped = true;
      rep.max_divergence = max_divergence(u);
      return rep;
    }
    const double h = lat.h();
    const double to_q = dt / (density * h);
    Vector b(problem_.size()), q(problem_.size());
    const auto& act = problem_.active_mask();
    const auto F = flux_sums(u);
    const double isolated_tol = 1e-12 * (1.0 + u.max_abs());
    // One parallel pass (slabs of the last axis) fills b and the warm start and flags bad cells;
    // only when a flag is set does the serial pass below find and name the first one.
    const int nk = lat.cells(D - 1);
    std::vector<double> slab_b2(static_cast<std::size_t>(nk), 0.0);
    std::vector<char> slab_bad(static_cast<std::size_t>(nk), 0);
    parallel_for(
        0, nk,
        [&](std::int64_t k) {
          Index lo{}, hi = lat.cells();
          lo[D - 1] = static_cast<int>(k);
          hi[D - 1] = static_cast<int>(k) + 1;
          double s2 = 0.0;
          bool bad = false;
          for_each_index<D>(lo, hi, [&](const Index& i) {
            const std::int64_t o = problem_.offset(i);
            const bool on = act[static_cast<std::size_t>(o)] != 0;
            const double f = F[0](i);
            b[o] = on ? -f : 0.0;
            q[o] = on ? p[0](i) * to_q : 0.0;
            s2 += b[o] * b[o];
            bad = bad || !std::isfinite(f) || (!on && std::abs(f) > isolated_tol);
          });
          slab_b2[static_cast<std::size_t>(k)] = s2;
          slab_bad[static_cast<std::size_t>(k)] = bad ? 1 : 0;
        },
        1);
    double bn2 = 0.0;
    bool any_bad = false;
    for (int k = 0; k < nk; ++k) {
      bn2 += slab_b2[static_cast<std::size_t>(k)];
      any_bad = any_bad || slab_bad[static_cast<std::size_t>(k)] != 0;
    }
    if (any_bad)
      for (std::int64_t o = 0; o < problem_.size(); ++o) {
        const Index i = problem_.index(o);
        const bool on = act[static_cast<std::size_t>(o)] != 0;
        if (!std::isfinite(F[0](i)))
          raise<input_error>("CutCellProjection: velocity around cell ", detail::level_set_index_string<D>(i),
                             " is not finite");
        // A cell without any open face cannot be corrected: its flux sum must already vanish.
        if (!on && std::abs(F[0](i)) > isolated_tol)
          raise<input_error>("CutCellProjection: cell ", detail::level_set_index_string<D>(i),
                             " has a prescribed net flux ", F[0](i), " but no open face (unsolvable)");
      }
    rep.rhs_norm = std::sqrt(bn2);
    // Warm start only when it is better than zero: ||b - A q0|| < ||b||. (A stale pressure for an
    // already projected field would leave CG a relative reduction below round-off.)
    {
      Vector r0;
      problem_.apply(q, r0);
      r0 = b - r0;
      if (!(r0.norm() < rep.rhs_norm)) q.setZero();
      rep.warm_started = r0.norm() < rep.rhs_norm;
    }
    rep.solve = solver_->solve(b, q);
    if (!rep.solve.converged && opt_.throw_on_failure)
      raise<solver_error>("CutCellProjection: pressure solve did not converge (", rep.solve.iterations,
                          " iterations, relative residual ", rep.solve.relative_residual, ", tolerance ",
                          opt_.solver.tolerance, ")");
    // u <- u - grad q on every face with W > 0 (eq. 9.5); q = 0 beyond open walls.
    for (int a = 0; a < D; ++a) {
      auto& ua = normal_component(u, a);
      const auto& w = normal_component(W_, a);
      const int n = lat.cells(a);
      const std::int64_t st = problem_.stride(a);
      parallel_for_each_index<D>(ua.extents(), [&](const Index& i) {
        if (w(i) == 0.0) return;
        const int k = i[a];
        if (k > 0 && k < n) {
          const std::int64_t o = problem_.offset(i);
          if (act[static_cast<std::size_t>(o)] && act[static_cast<std::size_t>(o - st)])
            ua(i) -= q[o] - q[o - st];
        } else if (k == 0 && walls_.type(a, 0) == WallType::open) {
          ua(i) -= q[problem_.offset(i)];
        } else if (k == n && walls_.type(a, 1) == WallType::open) {
          Index lo = i;
          lo[a] -= 1;
          ua(i) += q[problem_.offset(lo)];
        }
      });
    }
    const double from_q = 1.0 / to_q;
    parallel_for_each_index<D>(p[0].extents(), [&](const Index& i) {
      const std::int64_t o = problem_.offset(i);
      p[0](i) = act[static_cast<std::size_t>(o)] ? q[o] * from_q : 0.0;
    });
    rep.max_divergence = max_divergence(u);
    rep.divergence_bound = opt_.solver.tolerance * rep.rhs_norm / h;
    return rep;
  }

  /// Closed walls: u_n = 0; inflow walls: u_n = prescribed; faces with W = 0 (solid): u = 0.
  void apply_face_conditions(FaceField<D>& u) const {
    const Lattice<D>& lat = g_->lattice();
    for (int a = 0; a < D; ++a) {
      auto& ua = normal_component(u, a);
      const auto& w = normal_component(W_, a);
      const int n = lat.cells(a);
      parallel_for_each_index<D>(ua.extents(), [&](const Index& i) {
        const int side = i[a] == 0 ? 0 : (i[a] == n ? 1 : -1);
        if (side >= 0 && walls_.type(a, side) == WallType::closed)
          ua(i) = 0.0;
        else if (side >= 0 && walls_.type(a, side) == WallType::inflow)
          ua(i) = w(i) > 0.0 ? vel_[a][side] : 0.0;
        else if (w(i) == 0.0)
          ua(i) = 0.0;
      });
    }
  }

  /// Cut-cell flux sums F_i = h^{D-1}-normalised sum of W u_n over the cell's faces (eq. 9.9-9.10
  /// times h^D / h^{D-1}), with the floored fractions.
  [[nodiscard]] CellField<D> flux_sums(const FaceField<D>& u) const {
    CellField<D> F(g_->lattice());
    auto& f = F[0];
    parallel_for_each_index<D>(f.extents(), [&](const Index& i) {
      double s = 0.0;
      for (int a = 0; a < D; ++a) {
        const auto& ua = normal_component(u, a);
        const auto& w = normal_component(W_, a);
        Index j = i;
        ++j[a];
        s += w(j) * ua(j) - w(i) * ua(i);
      }
      f(i) = s;
    });
    return F;
  }
  /// max_i |div u|_i with the floored fractions (eq. 9.9 / 9.10 per unit volume).
  [[nodiscard]] double max_divergence(const FaceField<D>& u) const {
    return flux_sums(u)[0].max_abs() / g_->lattice().h();
  }

private:
  // Net prescribed flux into every floating component (no Dirichlet term) must vanish.
  void check_solvable() const {
    const Lattice<D>& lat = g_->lattice();
    const LatticeComponents comp = problem_.components();
    if (comp.floating_count() == 0) {
      // still: inflow faces of inactive cells would be unsolvable (checked per solve)
      return;
    }
    std::vector<double> net(static_cast<std::size_t>(comp.count()), 0.0), mag(net.size(), 0.0);
    for (int a = 0; a < D; ++a) {
      const auto& w = normal_component(W_, a);
      const int n = lat.cells(a);
      for (int side = 0; side < 2; ++side) {
        if (walls_.type(a, side) != WallType::inflow) continue;
        const double outward = side == 0 ? -1.0 : 1.0;
        IVec<D> lo{}, hi = w.extents();
        lo[a] = side == 0 ? 0 : n;
        hi[a] = lo[a] + 1;
        for_each_index<D>(lo, hi, [&](const Index& i) {
          Index c = i;
          if (side == 1) c[a] -= 1;
          const int k = comp.label[static_cast<std::size_t>(problem_.offset(c))];
          if (k < 0) return;
          const double f = outward * w(i) * vel_[a][side];
          net[static_cast<std::size_t>(k)] += f;
          mag[static_cast<std::size_t>(k)] += std::abs(f);
        });
      }
    }
    for (int k = 0; k < comp.count(); ++k) {
      const auto u = static_cast<std::size_t>(k);
      if (!comp.floating[u]) continue;
      if (std::abs(net[u]) > 1e-12 * mag[u] && std::abs(net[u]) > 0.0)
        raise<input_error>("CutCellProjection: the projection is unsolvable: a fluid region of ",
                           comp.size[u], " cells with no open wall has a net prescribed outflow of ",
                           net[u] * std::pow(lat.h(), D - 1),
                           " through its inflow walls (a divergence-free field needs zero net flux: balance "
                           "inflow and outflow or make a wall open)");
    }
  }

  const CutCellGeometry<D>* g_;
  ExteriorBoundary<D> walls_;
  WallVelocities<D> vel_;
  CutCellProjectionOptions opt_;
  FaceField<D> W_;
  LatticePoisson<D> problem_;
  std::unique_ptr<MultigridPCG<D>> solver_;
};

} // namespace anydim
