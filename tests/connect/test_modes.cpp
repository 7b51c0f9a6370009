// Twist and bending are orthogonal modes of a point connection (§5.1: "explicitly separate twisting
// and bending deformations into orthogonal modes"), the energies are exact quadratic functions of
// the relative rotation, invariant under rigid motions, and a curve connection measures exactly the
// rotation about the shared edge.
#include "support.hpp"

using namespace anydim;
using namespace anydim::test;

TEST_CASE_TEMPLATE_DEFINE("point connection: pure twist has no bending energy, pure bending no twist energy",
                          P, point_modes) {
  using A = typename P::side_a;
  using B = typename P::side_b;
  // two geometries: B continuing A (axes aligned) and B meeting A at ~70 degrees
  for (const Vec3& dir_b : {Vec3(0.02, -0.01, 1.0), Vec3(0.9, 0.2, 0.35)}) {
    Builder b;
    const int s = b.add(Vec3(0.3, 0.1, -0.2));
    const auto pa = Factory<A>::make(b, s, Vec3(0.0, 0.1, -1.0), false);
    const auto pb = Factory<B>::make(b, s, dir_b, false);
    const DofLayout L = b.layout();
    const Eigen::VectorXd q0 = b.dofs();
    const double kt = 2.0, kb = 5.0;
    PointConnection<A, B> term(L);
    term.add(pa.first, pb.first, Configuration(q0, L, &b.frames), PointSettings{kt, kb, {}, {}});
    const Configuration c0(q0, L, &b.frames);
    const auto f0 = term.frames(0, c0);
    const Vec3 p = q0.segment<3>(3 * s);
    // rest: zero energy (rest angles are the rest configuration's); round-off bound 1e-24
    const auto e0 = term.energy_parts(0, c0);
    CHECK(e0[0] < 1e-24);
    CHECK(e0[1] < 1e-24);
    for (double angle : {0.3, 1.2, 2.5}) {
      // pure twist: rotate B about its own axis n3 (a rod side: its material angle; sign-free check)
      Eigen::VectorXd qt = q0;
      if constexpr (std::is_same_v<B, RodVertexSide>)
        qt[L.angle(pb.first.edge())] += angle;
      else
        rotate_about(qt, pb.second, p, rotation(f0[1][2], angle));
      const auto et = term.energy_parts(0, Configuration(qt, L, &b.frames));
      // exact identities up to round-off: E_t = 1/2 k_t angle^2 to 1e-10 relative, E_b ~ 0 (1e-20)
      CHECK(std::abs(et[0] - 0.5 * kt * angle * angle) < 1e-10 * kt * angle * angle);
      CHECK(et[1] < 1e-20);
      // pure bending: rotate B about the binormal of the two axes (any normal when they are aligned),
      // which parallel transport carries without twist
      Vec3 bin = f0[0][2].cross(f0[1][2]);
      if (bin.norm() < 1e-6) bin = any_perpendicular(f0[1][2]);
      Eigen::VectorXd qb = q0;
      rotate_about(qb, pb.second, p, rotation(bin, angle));
      if constexpr (std::is_same_v<B, RodVertexSide>) {
        // the rod side's frame follows its tangent by parallel transport of its reference director:
        // rotating the end vertex about the binormal is exactly that rotation
      }
      const auto eb = term.energy_parts(0, Configuration(qb, L, &b.frames));
      CHECK(eb[0] < 1e-20 * kt + 1e-24);
      CHECK(std::abs(eb[1] - 0.5 * kb * angle * angle) < 1e-9 * kb * angle * angle);
    }
    // rigid motion of everything (positions and stored rod frames): energy unchanged (1e-10 relative)
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-0.2, 0.2);
    Eigen::VectorXd q = q0;
    for (int k = 0; k < L.size(); ++k)
      q[k] += U(rng);
    const double e = term.energy_parts(0, Configuration(q, L, &b.frames))[0] +
                     term.energy_parts(0, Configuration(q, L, &b.frames))[1];
    const Mat3 R = random_rotation(rng);
    Eigen::VectorXd qr = q;
    for (int v = 0; v < L.vertices; ++v)
      qr.segment<3>(3 * v) = R * q.segment<3>(3 * v) + Vec3(1.0, -2.0, 0.5);
    RodFrames fr = b.frames;
    fr.rotate(R);
    const auto er = term.energy_parts(0, Configuration(qr, L, &fr));
    CHECK(e > 1e-6);
    CHECK(std::abs(er[0] + er[1] - e) < 1e-10 * e);
  }
}
TEST_CASE_TEMPLATE_APPLY(point_modes, BuilderPointKinds);

TEST_CASE(
    "curve connection: the energy is 1/2 k |e_bar| alpha^2 for a rotation alpha about the shared edge") {
  Builder b;
  const int s0 = b.add(Vec3(0, 0, 0)), s1 = b.add(Vec3(0.8, 0.2, 0.1));
  const auto pa = Factory<SurfaceEdgeSide>::make(b, {s0, s1}, Vec3(0, -1, 0.3));
  const auto pb = Factory<ShellBoundaryEdgeSide>::make(b, {s0, s1}, Vec3(0.1, 1, 0.2));
  const DofLayout L = b.layout();
  const Eigen::VectorXd q0 = b.dofs();
  CurveConnection<SurfaceEdgeSide, ShellBoundaryEdgeSide> term(L);
  const double k = 3.0;
  term.add(pa.first, pb.first, Configuration(q0, L, &b.frames), CurveSettings{k, {}});
  const double len = (q0.segment<3>(3 * s1) - q0.segment<3>(3 * s0)).norm();
  const Vec3 axis = (q0.segment<3>(3 * s1) - q0.segment<3>(3 * s0)).normalized();
  for (double alpha : {0.2, 1.0, 2.9}) {
    Eigen::VectorXd q = q0;
    rotate_about(q, pb.second, q0.segment<3>(3 * s0), rotation(axis, alpha));
    LocalEnergy<decltype(term)::stencil_dofs> e;
    REQUIRE(term.evaluate(0, Configuration(q, L, &b.frames),
                          EvalRequest{EvalOrder::value, HessianProjection::none}, e));
    CHECK(std::abs(e.value - 0.5 * k * len * alpha * alpha) < 1e-10 * e.value); // round-off
    // sliding the wing along the edge direction does not change the angle (only rotation counts)
    Eigen::VectorXd qs = q;
    for (int v : pb.second)
      qs.segment<3>(3 * v) += 0.3 * axis;
    LocalEnergy<decltype(term)::stencil_dofs> es;
    REQUIRE(term.evaluate(0, Configuration(qs, L, &b.frames),
                          EvalRequest{EvalOrder::value, HessianProjection::none}, es));
    CHECK(std::abs(es.value - e.value) < 1e-10 * e.value);
  }
}
