#pragma once
// ONE simplex element over its dimension K (docs/design.md §1.6; thesis eq. 4.7-4.9): a K-simplex embedded
// in R^3 with rest edge matrix Dr (3 x K) reduced to a K x K local rest frame R (Dr = Q R, Q with
// orthonormal columns, R upper triangular with positive diagonal), deformation gradient
// F = Dc R^-1 (3 x K), and energy vol_K * Psi(F). Because F is linear in the vertex positions,
//   dF_{:,j} / dx_m = c_{mj} I_3,   c_{mj} = (R^-1)_{m-1,j} (m >= 1),   c_{0j} = -sum_k (R^-1)_{kj},
// and the gradient and Hessian are chained through these constants once for every K:
//   g_m = vol sum_j c_mj P_{:,j},   H_{(m,a),(n,b)} = vol sum_{j,l} c_mj c_nl dP_{(a,j),(b,l)}.
// K = 1 is rod stretching (eq. 4.3), K = 2 Gingold's membrane (eq. 4.11), K = 3 StVK (eq. 4.10).
// For isotropic densities Psi(F Q^T) = Psi(F), so using R instead of Dr changes nothing; PSD
// projection is done on dP (3K x 3K, F-space), which makes vol B^T dP B PSD as well: by the
// density itself when it knows a cheaper exact structure (SelfProjectingDensity: RodStretch,
// StVK), by a 3K x 3K eigendecomposition otherwise.
#include <anydim/core/dimension.hpp>
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/elastic/density.hpp>
#include <anydim/elastic/density_concepts.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/elastic/projection.hpp>

#include <array>
#include <cmath>
#include <vector>

namespace anydim {

/// Rest data of one K-simplex: inverse local rest frame and rest K-volume (length, area, volume).
template <int K>
struct SimplexRest {
  Eigen::Matrix<double, K, K> Dr_inv;
  double volume = 0.0;
};

/// Local rest frame by modified Gram-Schmidt on the rest edge vectors. Raises input_error naming
/// the element for a degenerate simplex (relative height below `min_quality`) and, for K = 3, for a
/// negatively oriented tetrahedron.
template <int K>
requires SimplexDimension<K> SimplexRest<K> simplex_rest(const std::array<Vec3, K + 1>& X, long index = -1,
                                                         double min_quality = 1e-10) {
  Eigen::Matrix<double, 3, K> D;
  for (int k = 0; k < K; ++k)
    D.col(k) = X[static_cast<std::size_t>(k + 1)] - X[0];
  Eigen::Matrix<double, 3, K> Q;
  Eigen::Matrix<double, K, K> R = Eigen::Matrix<double, K, K>::Zero();
  double scale = 0.0;
  for (int k = 0; k < K; ++k)
    scale = std::max(scale, D.col(k).norm());
  for (int k = 0; k < K; ++k) {
    Vec3 v = D.col(k);
    for (int j = 0; j < k; ++j) {
      R(j, k) = Q.col(j).dot(v);
      v -= R(j, k) * Q.col(j);
    }
    R(k, k) = v.norm();
    if (!(R(k, k) > min_quality * scale) || !std::isfinite(R(k, k)))
      raise<input_error>("simplex element ", index, " (K = ", K,
                         ") is degenerate in its rest shape (relative height ",
                         scale > 0 ? R(k, k) / scale : 0.0, ")");
    Q.col(k) = v / R(k, k);
  }
  if constexpr (K == 3) {
    if (D.determinant() < 0.0)
      raise<input_error>("tetrahedron ", index, " is inverted in its rest shape (signed volume ",
                         D.determinant() / 6.0, "); reorder its vertices");
  }
  SimplexRest<K> r;
  r.Dr_inv = R.inverse();
  double vol = 1.0;
  for (int k = 0; k < K; ++k)
    vol *= R(k, k);
  r.volume = vol / factorial(K);
  return r;
}

/// Energy term: a set of K-simplices with density Psi (one per element, so materials can vary).
template <int K, class Density>
requires SimplexDimension<K> && HyperelasticDensity<Density, K>
class SimplexEnergy {
public:
  static constexpr int dimension = K;
  static constexpr int stencil_dofs = 3 * (K + 1);
  using density_type = Density;

  struct Element {
    std::array<int, K + 1> vertices;
    SimplexRest<K> rest;
    Density density;
  };

  /// Adds the simplex with the given vertex indices, rest positions and density; returns its index.
  std::size_t add(const std::array<int, K + 1>& vertices, const std::array<Vec3, K + 1>& rest,
                  const Density& density) {
    Element e{vertices, simplex_rest<K>(rest, static_cast<long>(elements_.size())), density};
    elements_.push_back(e);
    std::array<int, stencil_dofs> d;
    for (int m = 0; m <= K; ++m)
      for (int c = 0; c < 3; ++c)
        d[static_cast<std::size_t>(3 * m + c)] = 3 * vertices[static_cast<std::size_t>(m)] + c;
    dofs_.push_back(d);
    return elements_.size() - 1;
  }

  [[nodiscard]] std::size_t size() const { return elements_.size(); }
  [[nodiscard]] const std::array<int, stencil_dofs>& dofs(std::size_t i) const { return dofs_[i]; }
  [[nodiscard]] const Element& element(std::size_t i) const { return elements_[i]; }
  [[nodiscard]] Element& element(std::size_t i) { return elements_[i]; }

  /// F = Dc R^-1 of element i in configuration c.
  [[nodiscard]] DeformationGradient<K> deformation_gradient(std::size_t i, const Configuration& c) const {
    const Element& e = elements_[i];
    Eigen::Matrix<double, 3, K> Dc;
    const Vec3 x0 = c.x(e.vertices[0]);
    for (int k = 0; k < K; ++k)
      Dc.col(k) = c.x(e.vertices[static_cast<std::size_t>(k + 1)]) - x0;
    return Dc * e.rest.Dr_inv;
  }

  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req,
                LocalEnergy<stencil_dofs>& out) const {
    const Element& e = elements_[i];
    const DeformationGradient<K> F = deformation_gradient(i, c);
    if (!e.density.admissible(F)) return false;
    const double vol = e.rest.volume;
    if (!req.gradient()) {
      out.value = vol * e.density.energy(F);
      return std::isfinite(out.value);
    }
    DensityDerivatives<K> d;
    e.density.derivatives(F, req.hessian(), d);
    out.value = vol * d.psi;
    // c_mj: dF_{:,j}/dx_m = c_mj I (module comment)
    Eigen::Matrix<double, K + 1, K> cm;
    cm.template bottomRows<K>() = e.rest.Dr_inv;
    cm.row(0) = -e.rest.Dr_inv.colwise().sum();
    for (int m = 0; m <= K; ++m)
      out.gradient.template segment<3>(3 * m) = vol * (d.P * cm.row(m).transpose());
    if (req.hessian()) {
      if constexpr (SelfProjectingDensity<Density, K>)
        e.density.project(F, req.projection, d);
      else
        project_psd<3 * K>(d.dP, req.projection);
      // H_(m,a),(n,b) = vol sum_{j,l} c_mj c_nl dP_(a+3j, b+3l): first contract over l, then over j.
      Eigen::Matrix<double, 3 * K, stencil_dofs> T; // T_(a,j),(n,b) = sum_l dP_(a,j),(b,l) c_nl
      for (int n = 0; n <= K; ++n) {
        Eigen::Matrix<double, 3 * K, 3> blk = Eigen::Matrix<double, 3 * K, 3>::Zero();
        for (int l = 0; l < K; ++l)
          blk += cm(n, l) * d.dP.template middleCols<3>(3 * l);
        T.template middleCols<3>(3 * n) = blk;
      }
      for (int m = 0; m <= K; ++m) {
        Eigen::Matrix<double, 3, stencil_dofs> row = Eigen::Matrix<double, 3, stencil_dofs>::Zero();
        for (int j = 0; j < K; ++j)
          row += cm(m, j) * T.template middleRows<3>(3 * j);
        out.hessian.template middleRows<3>(3 * m) = vol * row;
      }
    }
    return std::isfinite(out.value) && all_finite(out.gradient);
  }

private:
  std::vector<Element> elements_;
  std::vector<std::array<int, stencil_dofs>> dofs_;
};

static_assert(EnergyTerm<SimplexEnergy<1, RodStretch>>);
static_assert(EnergyTerm<SimplexEnergy<2, StVK<2>>> && EnergyTerm<SimplexEnergy<3, StVK<3>>>);

} // namespace anydim
