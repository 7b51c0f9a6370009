// Exact derivatives of every connection: finite-difference gradient and Hessian for every side pair
// (the 10 point pairs of the four vertex-side kinds -- covering the thesis's rod-shell, rod-solid,
// shell-shell, shell-solid, solid-solid and rod-rod -- and the 5 curve pairs), at random
// configurations with near-parallel frames (the rest pose: axes aligned, d = d_bar) and large-angle
// frames (side B rotated by up to ~2.6 rad about random axes; twists past pi); and the fast
// rotation-vector derivatives against the direct Dual<18> chain rule (evaluate_reference).
#include "support.hpp"

using namespace anydim;
using namespace anydim::test;

namespace {

/// Rotates the listed vertices (and, for rods, nothing else: theta is set separately) about p.

/// The rotation-vector derivatives (evaluate, unprojected) against the direct Dual<18> chain rule
/// (evaluate_reference): both are exact, so they agree to round-off. 1e-10 relative to the largest
/// entry leaves a factor ~1e5 over double precision for the different operation order through the
/// chain rule's products (frame Jacobians of entries up to ~1e2 at these configurations).
template <class Term>
void check_against_reference(const Term& term, const Configuration& c) {
  constexpr int N = Term::stencil_dofs;
  LocalEnergy<N> fast, ref;
  REQUIRE(term.evaluate(0, c, EvalRequest{EvalOrder::hessian, HessianProjection::none}, fast));
  REQUIRE(term.evaluate_reference(0, c, ref));
  CHECK(std::abs(fast.value - ref.value) <= 1e-12 * std::max(1.0, std::abs(ref.value)));
  const double gs = std::max(ref.gradient.cwiseAbs().maxCoeff(), 1e-300);
  const double hs = std::max(ref.hessian.cwiseAbs().maxCoeff(), 1e-300);
  CHECK((fast.gradient - ref.gradient).cwiseAbs().maxCoeff() <= 1e-10 * gs);
  CHECK((fast.hessian - ref.hessian).cwiseAbs().maxCoeff() <= 1e-10 * hs);
}

} // namespace

TEST_CASE_TEMPLATE_DEFINE("point connection: FD gradient and Hessian for every side pair", P, point_fd) {
  using A = typename P::side_a;
  using B = typename P::side_b;
  for (int policy = 0; policy < 2; ++policy) {
    Builder b;
    const int s = b.add(Vec3(0.1, -0.2, 0.3));
    const auto pa = Factory<A>::make(b, s, Vec3(0.1, 0.05, -1.0), false);
    const auto pb = Factory<B>::make(b, s, Vec3(-0.05, 0.1, 1.0), true);
    const A& sa = pa.first;
    const B& sb = pb.first;
    const std::vector<int>& vb = pb.second;
    const DofLayout L = b.layout();
    const Eigen::VectorXd q0 = b.dofs();
    PointSettings set;
    set.twist_stiffness = 2.0;
    set.bending_stiffness = 3.0;
    auto run = [&](auto term) {
      term.add(sa, sb, Configuration(q0, L, &b.frames), set);
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> U(-1, 1);
      for (int trial = 0; trial < 6; ++trial) {
        Eigen::VectorXd q = q0;
        // trial 0: near-parallel (rest + 1e-3 noise: omega ~ 1e-3, axes aligned); then growing
        // rotations of B up to 2.6 rad and rod twists beyond pi
        const double big = trial == 0 ? 0.0 : 0.5 * trial;
        const Mat3 R = rotation(Vec3(U(rng), U(rng), U(rng)), big);
        rotate_about(q, vb, q0.segment<3>(3 * s), R);
        for (int k = 0; k < L.size(); ++k)
          q[k] += (trial == 0 ? 1e-3 : 0.05) * U(rng);
        for (int e = 0; e < L.angles; ++e)
          q[L.angle(e)] += (trial == 0 ? 1e-3 : 1.3 * trial) * U(rng);
        const GlobalFd r = fd_check_global(term, 0, q, L, &b.frames);
        INFO("trial " << trial << " (" << A::kind << " / " << B::kind << "), policy " << policy
                      << ": gradient error " << r.gradient_error << ", Hessian error " << r.hessian_error);
        CHECK(r.gradient_norm > 0.0);
        CHECK(r.gradient_error < 1e-6);
        CHECK(r.hessian_error < 1e-6);
        check_against_reference(term, Configuration(q, L, &b.frames));
      }
    };
    if (policy == 0)
      run(PointConnection<A, B, IncrementalI>(L));
    else
      run(PointConnection<A, B, IncrementalII>(L));
  }
}
TEST_CASE_TEMPLATE_APPLY(point_fd, BuilderPointKinds);

TEST_CASE_TEMPLATE_DEFINE("curve connection: FD gradient and Hessian for every side pair", P, curve_fd) {
  using A = typename P::side_a;
  using B = typename P::side_b;
  for (int policy = 0; policy < 2; ++policy) {
    Builder b;
    const int s0 = b.add(Vec3(0.0, 0.0, 0.0)), s1 = b.add(Vec3(1.0, 0.1, -0.1));
    const auto pa = Factory<A>::make(b, {s0, s1}, Vec3(0, -1, 0.2), true);
    const auto pb = Factory<B>::make(b, {s0, s1}, Vec3(0, 1, 0.3), false);
    const A& sa = pa.first;
    const B& sb = pb.first;
    const std::vector<int>& vb = pb.second;
    const DofLayout L = b.layout();
    const Eigen::VectorXd q0 = b.dofs();
    auto run = [&](auto term) {
      term.add(sa, sb, Configuration(q0, L, &b.frames), CurveSettings{1.5, {}});
      std::mt19937 rng(5);
      std::uniform_real_distribution<double> U(-1, 1);
      const Vec3 axis = (q0.segment<3>(3 * s1) - q0.segment<3>(3 * s0)).normalized();
      for (int trial = 0; trial < 6; ++trial) {
        Eigen::VectorXd q = q0;
        // rotate B's wings about the shared edge (the mode the energy measures), up to ~2.5 rad
        rotate_about(q, vb, q0.segment<3>(3 * s0), rotation(axis, 0.5 * trial));
        for (int k = 0; k < L.size(); ++k)
          q[k] += (trial == 0 ? 1e-3 : 0.05) * U(rng);
        for (int e = 0; e < L.angles; ++e)
          q[L.angle(e)] += (trial == 0 ? 1e-3 : 1.0 * trial) * U(rng);
        const GlobalFd r = fd_check_global(term, 0, q, L, &b.frames);
        INFO("trial " << trial << " (" << A::kind << " / " << B::kind << "): gradient error "
                      << r.gradient_error << ", Hessian error " << r.hessian_error);
        CHECK(r.gradient_norm > 0.0);
        CHECK(r.gradient_error < 1e-6);
        CHECK(r.hessian_error < 1e-6);
        check_against_reference(term, Configuration(q, L, &b.frames));
      }
    };
    if (policy == 0)
      run(CurveConnection<A, B, IncrementalI>(L));
    else
      run(CurveConnection<A, B, IncrementalII>(L));
  }
}
TEST_CASE_TEMPLATE_APPLY(curve_fd, BuilderCurveKinds);
