#pragma once
// Central finite-difference checks of stencil energies (shared by the elastic tests).
//
// Tolerance reasoning: for a smooth energy with O(1) derivatives on an O(1) configuration the
// central difference with step h has truncation error ~ h^2 |f'''| / 6 and round-off ~ eps |f| / h;
// h = 1e-5 gives both ~1e-11 relative, so 1e-6 relative agreement leaves five orders of margin for
// larger third derivatives and cancellation, while any wrong term (a missing chain-rule factor)
// shows as an O(1) relative error.
#include <anydim/elastic/energy_concepts.hpp>

#include <doctest/doctest.h>

#include <random>

namespace anydim::test {

struct FdResult {
  double gradient_error = 0.0; // relative, ||g_fd - g|| / ||g||
  double hessian_error = 0.0;  // relative, ||H_fd - H||_F / ||H||_F
  double asymmetry = 0.0;      // ||H - H^T||_F / ||H||_F
  double value = 0.0;
};

/// Checks stencil i of `term` at configuration q (all other DOFs fixed), unprojected Hessian.
template <EnergyTerm T>
FdResult fd_check(const T& term, std::size_t i, const Eigen::VectorXd& q, DofLayout layout,
                  const RodFrames* frames = nullptr, double h = 1e-5) {
  constexpr int N = T::stencil_dofs;
  const auto dofs = term.dofs(i);
  EvalRequest req{EvalOrder::hessian, HessianProjection::none};
  LocalEnergy<N> e0;
  Configuration c0(q, layout, frames);
  REQUIRE(term.evaluate(i, c0, req, e0));
  Eigen::Matrix<double, N, 1> gfd;
  Eigen::Matrix<double, N, N> Hfd;
  for (int a = 0; a < N; ++a) {
    Eigen::VectorXd qp = q, qm = q;
    qp[dofs[static_cast<std::size_t>(a)]] += h;
    qm[dofs[static_cast<std::size_t>(a)]] -= h;
    LocalEnergy<N> ep, em;
    Configuration cp(qp, layout, frames), cm(qm, layout, frames);
    REQUIRE(term.evaluate(i, cp, req, ep));
    REQUIRE(term.evaluate(i, cm, req, em));
    gfd[a] = (ep.value - em.value) / (2 * h);
    Hfd.col(a) = (ep.gradient - em.gradient) / (2 * h);
  }
  FdResult r;
  r.value = e0.value;
  const double gs = std::max(e0.gradient.norm(), 1e-300), hs = std::max(e0.hessian.norm(), 1e-300);
  r.gradient_error = (gfd - e0.gradient).norm() / gs;
  r.hessian_error = (Hfd - e0.hessian).norm() / hs;
  r.asymmetry = (e0.hessian - e0.hessian.transpose()).norm() / hs;
  return r;
}

} // namespace anydim::test
