#pragma once
// Pressure projection of MAC face velocities onto discretely divergence-free fields (thesis §9.2,
// eq. 9.9 on a box without solids), with the exterior wall types of curlflow/boundary.hpp:
//   closed -- normal flux set to 0 and kept (Neumann pressure),
//   inflow -- normal flux kept as given (Neumann pressure),
//   open   -- pressure 0 beyond the wall (Dirichlet), the wall flux is corrected.
// Cell-centred LatticePoisson A q = -div u, solved by MultigridPCG, then u <- u - grad q on every
// corrected face. Used by sweep_potential(project_first), the convergence study of §13.5 and the
// reconstruction comparisons of §13.4. Without open walls the problem is singular: the net flux
// through the box must vanish (input_error otherwise).
#include <anydim/core/parallel.hpp>
#include <anydim/curlflow/boundary.hpp>
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/solver/lattice_poisson.hpp>
#include <anydim/solver/mgpcg.hpp>

#include <memory>

namespace anydim {

struct ProjectionOptions {
  MultigridOptions solver = [] {
    MultigridOptions o;
    o.tolerance = 1e-10;
    o.max_iterations = 200;
    return o;
  }();
  bool throw_on_failure = true; ///< solver_error when the pressure solve does not converge
  bool warm_start = true;       ///< start from the previous pressure
};

/// Reusable projection for one lattice and boundary: owns the pressure problem, its multigrid
/// hierarchy and the last pressure (warm start of the next call).
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class PressureProjection {
public:
  using Vector = DenseVector<T>;

  PressureProjection(const Lattice<D>& lat, const ExteriorBoundary<D>& bc, ProjectionOptions options = {})
      : lat_(lat), bc_(bc), opt_(options), problem_(LatticePoisson<D, T>::cells(lat)) {
    const T w = static_cast<T>(1.0 / (lat.h() * lat.h()));
    for (int a = 0; a < D; ++a)
      for (int side = 0; side < 2; ++side)
        if (bc.type(a, side) == WallType::open) problem_.add_dirichlet_wall(a, side, w);
    solver_ = std::make_unique<MultigridPCG<D, T>>(problem_, opt_.solver);
  }

  /// Projects u in place; returns the pressure solve's report.
  SolveReport project(FaceField<D, T>& u) {
    if (!(u.lattice() == lat_))
      raise<input_error>("PressureProjection: face field lives on a different lattice");
    const double h = lat_.h();
    // Closed walls carry no flux.
    for (int a = 0; a < D; ++a)
      for (int side = 0; side < 2; ++side)
        if (bc_.closed(a, side))
          for_wall_faces(u, a, side, [&](Field<D, T>& ua, const IVec<D>& i) { ua(i) = T(0); });
    const auto chk = validate_face_velocity(u, bc_, -1.0, 0.0);
    if (!bc_.any_open()) {
      const double vol = std::pow(h, D) * static_cast<double>(lat_.count(all_axes<D>));
      const double mean_div = std::abs(chk.net_flux) / vol;
      if (mean_div > 1e-10 * chk.max_speed / h)
        raise<input_error>(
            "PressureProjection: net flux through the box walls is ", chk.net_flux,
            " but no wall is open: a divergence-free field needs zero net flux (balance inflow and "
            "outflow, or declare a wall open)");
    }
    const auto div = divergence(u);
    Vector b(problem_.size());
    const auto& dv = div[0];
    parallel_for_each_index<D>(dv.extents(), [&](const IVec<D>& i) { b[problem_.offset(i)] = -dv(i); });
    if (!opt_.warm_start) q_.setZero(0);
    const SolveReport rep = solver_->solve(b, q_);
    if (!rep.converged && opt_.throw_on_failure)
      raise<solver_error>("PressureProjection: pressure solve did not converge (", rep.iterations,
                          " iterations, relative residual ", rep.relative_residual, ")");
    // u <- u - grad q on interior faces and open-wall faces (q = 0 beyond open walls).
    const T ih = static_cast<T>(1.0 / h);
    for (int a = 0; a < D; ++a) {
      auto& ua = normal_component(u, a);
      const int n = lat_.cells(a);
      const bool open_lo = bc_.type(a, 0) == WallType::open, open_hi = bc_.type(a, 1) == WallType::open;
      parallel_for_each_index<D>(ua.extents(), [&](const IVec<D>& i) {
        IVec<D> lo = i;
        lo[a] -= 1;
        const int k = i[a];
        if (k > 0 && k < n)
          ua(i) -= (q_[problem_.offset(i)] - q_[problem_.offset(lo)]) * ih;
        else if (k == 0 && open_lo)
          ua(i) -= q_[problem_.offset(i)] * ih;
        else if (k == n && open_hi)
          ua(i) += q_[problem_.offset(lo)] * ih;
      });
    }
    return rep;
  }

  [[nodiscard]] const Vector& pressure() const { return q_; }
  [[nodiscard]] const LatticePoisson<D, T>& problem() const { return problem_; }

private:
  template <class F>
  static void for_wall_faces(FaceField<D, T>& u, int a, int side, F&& f) {
    auto& ua = normal_component(u, a);
    IVec<D> lo{}, hi = ua.extents();
    lo[a] = side == 0 ? 0 : ua.extent(a) - 1;
    hi[a] = lo[a] + 1;
    for_each_index<D>(lo, hi, [&](const IVec<D>& i) { f(ua, i); });
  }

  Lattice<D> lat_;
  ExteriorBoundary<D> bc_;
  ProjectionOptions opt_;
  LatticePoisson<D, T> problem_;
  std::unique_ptr<MultigridPCG<D, T>> solver_;
  Vector q_;
};

/// One-shot projection (builds the solver each call; keep a PressureProjection to reuse it).
template <int D, class T>
SolveReport project_divergence_free(FaceField<D, T>& u, const ExteriorBoundary<D>& bc,
                                    const ProjectionOptions& options = {}) {
  PressureProjection<D, T> p(u.lattice(), bc, options);
  return p.project(u);
}

} // namespace anydim
