#pragma once
// Silberman et al. (2019)-style potential reconstruction, adapted as in thesis §13.4 (Table 13.3,
// third row): a serial cell-by-cell construction of an initial potential from divergence-free face
// velocities, followed by the SAME boundary fix and Coulomb-gauge solve as Curl-Flow
// (curlflow/gauge.hpp), so the result is the same potential (to the solver tolerance).
//
// Cell-by-cell construction (one code path over D): cells are visited in lexicographic order; for
// each of its 2D faces (low faces first) the face's circulation equation (eq. 11.3 / 12.3,
//   sum_{b in F} s(b, F) [p_{F\b}(f + e_b) - p_{F\b}(f)] = flux_F(f) )
// is satisfied by giving its not-yet-assigned potential samples values: they share the remaining
// circulation equally (coef_k * r / #free, the minimum-norm solution of that one equation). Faces whose
// samples are all assigned already hold (they were matched by a neighbour cell, or -- the last face of a cell
// -- by discrete incompressibility). Unlike sweeping it is inherently serial and fills all components (three
// in 3D), with per-case logic for how many samples earlier cells fixed.
#include <anydim/curlflow/gauge.hpp>

#include <optional>
#include <vector>

namespace anydim {

namespace detail::cf {
/// The serial cell-by-cell construction: psi with discrete_curl(psi) = u (for closed u).
template <int D, class T>
void cell_by_cell_potential(const FaceField<D, T>& u, PotentialField<D, T>& psi) {
  using PF = PotentialField<D, T>;
  const Lattice<D>& lat = u.lattice();
  const double h = lat.h();
  std::array<std::vector<std::uint8_t>, PF::components> assigned;
  for (int c = 0; c < PF::components; ++c) {
    assigned[c].assign(static_cast<std::size_t>(lat.count(psi[c].orientation())), 0);
    psi[c].fill(T(0));
  }
  const T pscale = static_cast<T>(std::pow(h, D - 2)); // potential cochain = h^{D-2} psi
  struct Elem {
    int comp;
    IVec<D> idx;
    int coef;
  };
  for_each_index<D>(lat.cells(), [&](const IVec<D>& cell) {
    for (int side = 0; side < 2; ++side)
      for (int a = 0; a < D; ++a) {
        const OrientationSet F = face_set<D>(a);
        IVec<D> f = cell;
        f[a] += side;
        const T flux = T(face_sign(a)) * static_cast<T>(std::pow(h, D - 1)) * normal_component(u, a)(f);
        std::array<Elem, 2 * (D - 1)> el{};
        int ne = 0;
        for (int b = 0; b < D; ++b) {
          if (!contains(F, b)) continue;
          const int comp = component_index<D>(F & ~(1u << b));
          const int s = coboundary_sign(F, b);
          IVec<D> up = f;
          up[b] += 1;
          el[ne++] = Elem{comp, up, s};
          el[ne++] = Elem{comp, f, -s};
        }
        // Free samples of this face share its remaining circulation equally (the minimum-norm
        // choice for one face equation; every component gets values, as in Silberman et al.).
        std::array<int, 2 * (D - 1)> free{};
        int nf = 0;
        T known = T(0);
        for (int k = 0; k < ne; ++k) {
          const auto o = static_cast<std::size_t>(lat.offset(psi[el[k].comp].orientation(), el[k].idx));
          if (!assigned[el[k].comp][o])
            free[nf++] = k;
          else
            known += T(el[k].coef) * pscale * psi[el[k].comp](el[k].idx);
        }
        if (nf == 0) continue; // every sample known: the face holds already
        const T share = (flux - known) / (T(nf) * pscale);
        for (int q = 0; q < nf; ++q) {
          const Elem& e = el[free[q]];
          psi[e.comp](e.idx) = T(e.coef) * share;
          assigned[e.comp][static_cast<std::size_t>(lat.offset(psi[e.comp].orientation(), e.idx))] = 1;
        }
      }
  });
}
} // namespace detail::cf

template <int D>
struct SilbermanOptions {
  double divergence_tolerance = 1e-5; ///< input check, as SweepOptions
  MultigridOptions gauge = [] {
    MultigridOptions o;
    o.tolerance = 1e-6;
    o.max_iterations = 200;
    o.precision = MultigridPrecision::single; // float V-cycle, double CG: same tolerance, ~1.2x per iteration
    return o;
  }();
  bool warm_start = true;
  int ghost = 0;
};

/// Serial cell-by-cell construction + boundary fix + Coulomb gauge, on the closed box.
template <int D, class T = double>
requires GridDimension<D> && Real<T>
class SilbermanReconstruction {
public:
  static constexpr int dimension = D;

  explicit SilbermanReconstruction(const Lattice<D>& lat, SilbermanOptions<D> options = {})
      : lat_(lat), opt_(options), psi_(lat, options.ghost) {
    if constexpr (D == 3) {
      gauge_.emplace(lat, opt_.gauge);
      fix_.emplace(lat, ExteriorBoundary<3>::closed_box());
    }
  }

  const PotentialField<D, T>& solve(const FaceField<D, T>& u) {
    if (!(u.lattice() == lat_))
      raise<input_error>("SilbermanReconstruction: face field lives on a different lattice");
    const auto bc = ExteriorBoundary<D>::closed_box();
    {
      auto s = timer_.scope("check");
      validate_face_velocity(u, bc, opt_.divergence_tolerance);
    }
    {
      auto s = timer_.scope("initial construction");
      detail::cf::cell_by_cell_potential(u, psi_);
    }
    if constexpr (D == 3) {
      {
        auto s = timer_.scope("boundary fix");
        (void)fix_->apply(psi_);
      }
      auto s = timer_.scope("gauge");
      report_ = gauge_->correct(psi_, opt_.warm_start);
      timer_.add_iterations("gauge", report_.iterations);
    }
    return psi_;
  }

  [[nodiscard]] const PotentialField<D, T>& potential() const { return psi_; }
  [[nodiscard]] const SolveReport& report() const { return report_; }
  [[nodiscard]] const StageTimer& timer() const { return timer_; }
  [[nodiscard]] StageTimer& timer() { return timer_; }

private:
  struct NoGauge {};
  Lattice<D> lat_;
  SilbermanOptions<D> opt_;
  PotentialField<D, T> psi_;
  std::conditional_t<D == 3, std::optional<GaugeCorrection<T>>, NoGauge> gauge_{};
  std::conditional_t<D == 3, std::optional<BoundaryFix<T>>, NoGauge> fix_{};
  SolveReport report_{};
  StageTimer timer_;
};

} // namespace anydim
