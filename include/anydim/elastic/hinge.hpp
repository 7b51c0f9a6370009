#pragma once
// Hinge (dihedral-angle) bending of shells, Grinspun et al. 2003 (thesis eq. 4.12):
//   E = 1/2 sum_e k_e (theta_e - theta_bar_e)^2
// on every edge shared by exactly two shell triangles, with the closed-form gradient and Hessian of
// the dihedral angle (the hot shell element: no dual numbers).
//
// Stiffness scaling (stated, and tested against a plate benchmark, tests/elastic):
//   k_e = c * D * |e_bar|^2 / A_bar_e,   D = Y h^3 / (12 (1 - nu^2)),   A_bar_e = A_1 + A_2 (rest),
// c = 1 by default. With c = 1 the discrete energy of a cylindrical bend of curvature kappa equals
// the Kirchhoff plate energy 1/2 D kappa^2 per area on the regular equilateral mesh (any bending
// direction) and on the axis-aligned right-triangle grid, so a thin plate in cylindrical bending
// converges to Kirchhoff theory. Discrete Shells' |e|/h_e weight (h_e a third of the average
// height) with k_B = D/2 corresponds to c = 3: it reproduces spherical bending on the equilateral
// mesh but makes cylindrical bending (the dominant, developable mode of thin shells) 3x too stiff.
//
// Convention: hinge vertices (xa, xb, p, q), edge e = xb - xa, p opposite in triangle 1, q opposite
// in triangle 2; N1 = e x (p - xa), N2 = (q - xa) x e (independent of the triangles' winding);
// theta = atan2((n1 x n2) . e/|e|, n1 . n2) (0 when flat). With u1 = |e| N1/|N1|^2 (= n1/h_p),
// u2 = |e| N2/|N2|^2, s_p = (p - xa).e/|e|^2, s_q = (q - xa).e/|e|^2:
//   dtheta/dp = -u1, dtheta/dq = -u2, dtheta/dxa = (1-s_p) u1 + (1-s_q) u2, dtheta/dxb = s_p u1 + s_q u2,
// and the Hessian is the derivative of these four vectors (dihedral_angle below).
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/elastic/material.hpp>
#include <anydim/elastic/projection.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace anydim {

/// Dihedral angle of a hinge and optionally its gradient and Hessian w.r.t. (xa, xb, p, q).
struct DihedralAngle {
  double theta = 0.0;
  Eigen::Matrix<double, 12, 1> gradient;
  Eigen::Matrix<double, 12, 12> hessian;
};

namespace detail {
inline Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
} // namespace detail

/// Returns false when a triangle of the hinge is degenerate (|N| ~ 0) or the edge has zero length.
inline bool dihedral_angle(const Vec3& xa, const Vec3& xb, const Vec3& p, const Vec3& q, EvalOrder order,
                           DihedralAngle& out) {
  const Vec3 e = xb - xa, r1 = p - xa, r2 = q - xa;
  const Vec3 N1 = e.cross(r1), N2 = r2.cross(e);
  const double l2 = e.squaredNorm(), A1 = N1.squaredNorm(), A2 = N2.squaredNorm();
  if (!(l2 > 0.0) || !(A1 > 1e-24 * l2 * l2) || !(A2 > 1e-24 * l2 * l2)) return false;
  const double l = std::sqrt(l2);
  const Vec3 eh = e / l, n1 = N1 / std::sqrt(A1), n2 = N2 / std::sqrt(A2);
  out.theta = std::atan2(n1.cross(n2).dot(eh), n1.dot(n2));
  if (order == EvalOrder::value) return std::isfinite(out.theta);
  const Vec3 u1 = (l / A1) * N1, u2 = (l / A2) * N2;
  const double sp = r1.dot(e) / l2, sq = r2.dot(e) / l2;
  auto& g = out.gradient;
  g.segment<3>(0) = (1.0 - sp) * u1 + (1.0 - sq) * u2;
  g.segment<3>(3) = sp * u1 + sq * u2;
  g.segment<3>(6) = -u1;
  g.segment<3>(9) = -u2;
  if (order != EvalOrder::hessian) return all_finite(g);

  // du = N/|N|^2 (d|e|) + |e|/|N|^2 (I - 2 n n^T) dN, with the dN/dx blocks of the header comment,
  // assembled 3 x 3 block by block (vertex j = xa, xb, p, q): the zero blocks (dN1/dq, dN2/dp,
  // d|e|/dp, ...) are never formed (18 % fewer instructions than the 3 x 12 block products it
  // replaced, callgrind on the coupled frisbee).
  // P skew(v) = |e|/|N|^2 (skew(v) - 2 n (n x v)^T), since n^T skew(v) = (n x v)^T.
  const double c1 = l / A1, c2 = l / A2;
  auto p_skew = [](double c, const Vec3& n, const Vec3& v) -> Mat3 {
    return c * (detail::skew(v) - 2.0 * n * n.cross(v).transpose());
  };
  const Vec3 m1 = N1 / A1, m2 = N2 / A2;
  std::array<Mat3, 4> du1, du2;
  du1[0] = p_skew(c1, n1, p - xb) - m1 * eh.transpose();
  du1[1] = -p_skew(c1, n1, r1) + m1 * eh.transpose();
  du1[2] = p_skew(c1, n1, e);
  du1[3].setZero();
  du2[0] = p_skew(c2, n2, xb - q) - m2 * eh.transpose();
  du2[1] = p_skew(c2, n2, r2) + m2 * eh.transpose();
  du2[2].setZero();
  du2[3] = -p_skew(c2, n2, e);
  // ds = (dr.e + r.de)/|e|^2 - 2 (r.e)(e.de)/|e|^4, per vertex
  const double il2 = 1.0 / l2;
  const std::array<Vec3, 4> dsp{il2 * (-e - r1 + 2.0 * sp * e), il2 * (r1 - 2.0 * sp * e), il2 * e,
                                Vec3::Zero()};
  const std::array<Vec3, 4> dsq{il2 * (-e - r2 + 2.0 * sq * e), il2 * (r2 - 2.0 * sq * e), Vec3::Zero(),
                                il2 * e};
  // Block (i, j) = d(grad_i theta)/dx_j, for i <= j only: the exact Hessian is symmetric, so the
  // lower blocks are the upper ones transposed and the diagonal blocks are symmetrised (round-off).
  auto& H = out.hessian;
  for (int j = 0; j < 4; ++j) {
    const auto J = static_cast<std::size_t>(j);
    const Mat3 us = u1 * dsp[J].transpose() + u2 * dsq[J].transpose();
    const std::array<Mat3, 4> rows{(1.0 - sp) * du1[J] + (1.0 - sq) * du2[J] - us,
                                   sp * du1[J] + sq * du2[J] + us, -du1[J], -du2[J]};
    for (int i = 0; i < j; ++i) {
      H.block<3, 3>(3 * i, 3 * j) = rows[static_cast<std::size_t>(i)];
      H.block<3, 3>(3 * j, 3 * i) = rows[static_cast<std::size_t>(i)].transpose();
    }
    H.block<3, 3>(3 * j, 3 * j) = 0.5 * (rows[J] + rows[J].transpose());
  }
  return all_finite(H);
}

/// Energy term: hinge bending on edge-adjacent triangle pairs (eq. 4.12).
class HingeBending {
public:
  static constexpr int stencil_dofs = 12;
  // The wing-wing coupling (p, q share no triangle) is bending-weak beside the membrane: the
  // sparsified preconditioner may drop it (energy_concepts.hpp, weak_couplings()).
  static constexpr bool weak_couplings = true;

  struct Hinge {
    std::array<int, 4> vertices; // xa, xb, p, q
    double stiffness = 0.0;      // k_e
    double rest_angle = 0.0;     // theta_bar_e
  };

  /// k_e = c D |e_bar|^2 / (A_1 + A_2) (header comment).
  static double stiffness(double flexural_rigidity, double edge_length, double area_sum, double c = 1.0) {
    return c * flexural_rigidity * edge_length * edge_length / area_sum;
  }

  /// Adds a hinge with vertices (xa, xb, p, q); the rest angle is measured in `rest`.
  std::size_t add(const std::array<int, 4>& v, const std::array<Vec3, 4>& rest, double stiffness) {
    DihedralAngle a;
    if (!dihedral_angle(rest[0], rest[1], rest[2], rest[3], EvalOrder::value, a))
      raise<input_error>("hinge ", hinges_.size(), " (edge ", v[0], "-", v[1], "): degenerate rest triangle");
    if (!(stiffness >= 0.0)) raise<input_error>("hinge ", hinges_.size(), ": stiffness must be >= 0");
    return add(v, stiffness, a.theta);
  }
  std::size_t add(const std::array<int, 4>& v, double stiffness, double rest_angle) {
    hinges_.push_back({v, stiffness, rest_angle});
    std::array<int, 12> d;
    for (int m = 0; m < 4; ++m)
      for (int c = 0; c < 3; ++c)
        d[static_cast<std::size_t>(3 * m + c)] = 3 * v[static_cast<std::size_t>(m)] + c;
    dofs_.push_back(d);
    return hinges_.size() - 1;
  }

  [[nodiscard]] std::size_t size() const { return hinges_.size(); }
  /// Option: when a projected Hessian is requested, use the Gauss-Newton matrix
  /// k grad theta grad theta^T instead of the eigen-projection of the exact Hessian. PSD without an
  /// eigendecomposition (the hinge Hessian has at least 3 negative eigenvalues whenever
  /// theta != theta_bar, so clamping always costs a 12 x 12 eigenproblem), and equal to the exact
  /// Hessian at the rest angle. Exact (`none`) requests are unaffected.
  void set_gauss_newton(bool on) { gauss_newton_ = on; }
  [[nodiscard]] bool gauss_newton() const { return gauss_newton_; }
  [[nodiscard]] const std::array<int, 12>& dofs(std::size_t i) const { return dofs_[i]; }
  [[nodiscard]] const Hinge& hinge(std::size_t i) const { return hinges_[i]; }
  [[nodiscard]] Hinge& hinge(std::size_t i) { return hinges_[i]; }

  /// Current dihedral angle of hinge i.
  [[nodiscard]] double angle(std::size_t i, const Configuration& c) const {
    const auto& v = hinges_[i].vertices;
    DihedralAngle a;
    dihedral_angle(c.x(v[0]), c.x(v[1]), c.x(v[2]), c.x(v[3]), EvalOrder::value, a);
    return a.theta;
  }

  /// A template (of nothing) so that its derivatives and projection are instantiated only in a TU
  /// that evaluates hinges, not in every TU that includes this header.
  template <int = 0>
  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req, LocalEnergy<12>& out) const {
    const Hinge& h = hinges_[i];
    const auto& v = h.vertices;
    DihedralAngle a;
    if (!dihedral_angle(c.x(v[0]), c.x(v[1]), c.x(v[2]), c.x(v[3]), req.order, a)) return false;
    const double d = a.theta - h.rest_angle;
    out.value = 0.5 * h.stiffness * d * d;
    if (!req.gradient()) return true;
    out.gradient = (h.stiffness * d) * a.gradient;
    if (req.hessian()) {
      // E'' = k (grad theta grad theta^T + (theta - theta_bar) Hess theta)
      if (gauss_newton_ && req.projection != HessianProjection::none) {
        // Gauss-Newton: k grad theta grad theta^T, PSD by construction and exact at the rest angle
        out.hessian = h.stiffness * (a.gradient * a.gradient.transpose());
      } else {
        out.hessian.noalias() = (h.stiffness * d) * a.hessian;
        out.hessian.noalias() += h.stiffness * a.gradient * a.gradient.transpose();
        // theta is translation invariant: the 9 x 9 reduced projection equals project_psd<12>
        project_psd_translation_invariant<4>(out.hessian, req.projection);
      }
    }
    return true;
  }

private:
  std::vector<Hinge> hinges_;
  std::vector<std::array<int, 12>> dofs_;
  bool gauss_newton_ = false;
};

/// Edge-adjacent triangle pairs of a triangle list: for every edge shared by exactly two triangles
/// returns {xa, xb, p, q} (xa < xb). Edges with three or more triangles (non-manifold shell-shell
/// junctions) get no hinge here: they belong to the connection energies.
inline std::vector<std::array<int, 4>> find_hinges(const std::vector<std::array<int, 3>>& triangles) {
  std::map<std::pair<int, int>, std::vector<int>> opposite;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      const int o = t[static_cast<std::size_t>((k + 2) % 3)];
      if (a > b) std::swap(a, b);
      opposite[{a, b}].push_back(o);
    }
  std::vector<std::array<int, 4>> hinges;
  for (const auto& [edge, opp] : opposite)
    if (opp.size() == 2) hinges.push_back({edge.first, edge.second, opp[0], opp[1]});
  return hinges;
}

static_assert(EnergyTerm<HingeBending>);

} // namespace anydim
