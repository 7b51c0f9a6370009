// Cost of the connection energies per stencil, next to their derivative error (DESIGN 3: time and
// error side by side). For every side pair of the builder (10 point, 5 curve) one stencil in a
// deformed configuration: the time of a value evaluation and of a full value + gradient + Hessian
// evaluation (two-stage forward mode, PSD projection included), the ratio to a discrete-elastic-rod
// joint evaluated the same way in the same run (the baseline: Dual<11> over one rod joint), and the
// relative finite-difference error of the gradient (central differences, h = 1e-6: ~1e-9 expected).
//
//   ./bench/bench_connect [--out DIR] [--quick] [--reps K]
#include <anydim/connect.hpp>
#include <anydim/elastic.hpp>

#include "harness.hpp"

#include <numbers>
#include <random>

using namespace anydim;

namespace {

struct Cfg {
  std::vector<Vec3> x;
  RodFrames frames;
  int add(const Vec3& p) {
    x.push_back(p);
    return static_cast<int>(x.size()) - 1;
  }
  int rod(int a, int b) {
    return frames.add_edge(
        a, b, x[static_cast<std::size_t>(a)], x[static_cast<std::size_t>(b)],
        any_perpendicular((x[static_cast<std::size_t>(b)] - x[static_cast<std::size_t>(a)]).normalized()));
  }
  [[nodiscard]] DofLayout layout() const { return {static_cast<int>(x.size()), frames.size()}; }
  [[nodiscard]] Eigen::VectorXd q() const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(layout().size());
    for (std::size_t v = 0; v < x.size(); ++v)
      q.segment<3>(3 * static_cast<Eigen::Index>(v)) = x[v];
    return q;
  }
};
std::array<Vec3, 3> basis(const Vec3& u) {
  const Vec3 a = u.normalized(), b = any_perpendicular(a);
  return {a, b, a.cross(b)};
}

// one side of each kind, towards direction u from the shared vertex s (point) / edge (curve)
template <class S>
S make(Cfg& c, int s, const Vec3& u);
template <>
RodVertexSide make(Cfg& c, int s, const Vec3& u) {
  const int o = c.add(c.x[static_cast<std::size_t>(s)] + 0.9 * u);
  return RodVertexSide(c.rod(s, o), c.frames, s);
}
template <>
ShellBoundarySide make(Cfg& c, int s, const Vec3& u) {
  const auto [a, b, w] = basis(u);
  const Vec3 p0 = c.x[static_cast<std::size_t>(s)], p1 = p0 + 0.8 * a + 0.5 * b,
             p2 = p0 + 0.9 * a - 0.45 * b + 0.1 * w;
  return ShellBoundarySide({s, c.add(p1), c.add(p2)}, {p0, p1, p2},
                           (p1 - p0).normalized() + (p2 - p0).normalized());
}
template <>
SolidTetSide make(Cfg& c, int s, const Vec3& u) {
  const auto [a, b, w] = basis(u);
  const Vec3 p0 = c.x[static_cast<std::size_t>(s)];
  std::array<Vec3, 4> p{p0, Vec3(p0 + 0.8 * a + 0.5 * b), Vec3(p0 + 0.85 * a - 0.25 * b + 0.45 * w),
                        Vec3(p0 + 0.75 * a - 0.3 * b - 0.4 * w)};
  Eigen::Matrix3d E;
  for (int k = 0; k < 3; ++k)
    E.col(k) = p[static_cast<std::size_t>(k + 1)] - p0;
  if (E.determinant() < 0) std::swap(p[2], p[3]);
  return SolidTetSide({s, c.add(p[1]), c.add(p[2]), c.add(p[3])}, p, a);
}
template <>
ShellInteriorSide make(Cfg& c, int s, const Vec3& u) {
  const auto [a, b, w] = basis(u);
  const Vec3 p0 = c.x[static_cast<std::size_t>(s)];
  std::vector<int> ring;
  for (int k = 0; k < 6; ++k) { // valence 6: a regular triangle grid's interior vertex
    const double t = 2 * std::numbers::pi * k / 6.0;
    ring.push_back(c.add(p0 + 0.7 * (std::cos(t) * b + std::sin(t) * w) + 0.05 * k * a));
  }
  return ShellInteriorSide(s, ring, true, 0, 1);
}
template <class S>
S make_edge(Cfg& c, int s0, int s1, const Vec3& u);
template <>
RodEdgeSide make_edge(Cfg& c, int s0, int s1, const Vec3&) {
  return RodEdgeSide(c.rod(s0, s1), c.frames, s0);
}
template <>
ShellBoundaryEdgeSide make_edge(Cfg& c, int s0, int s1, const Vec3& u) {
  const Vec3 a = c.x[static_cast<std::size_t>(s0)], b = c.x[static_cast<std::size_t>(s1)];
  return ShellBoundaryEdgeSide(s0, s1, {c.add(0.4 * a + 0.6 * b + 0.8 * u)});
}
template <>
SurfaceEdgeSide make_edge(Cfg& c, int s0, int s1, const Vec3& u) {
  const Vec3 a = c.x[static_cast<std::size_t>(s0)], b = c.x[static_cast<std::size_t>(s1)];
  const Vec3 t = (b - a).normalized(), side = t.cross(u);
  return SurfaceEdgeSide(s0, s1,
                         {c.add(0.3 * a + 0.7 * b + 0.7 * (0.6 * u + 0.8 * side)),
                          c.add(0.6 * a + 0.4 * b + 0.8 * (0.7 * u - 0.71 * side))});
}

struct Timing {
  double value_us = 0, full_us = 0, fd_error = 0;
  int dofs = 0;
};

template <class Term>
Timing measure(const Term& term, const Eigen::VectorXd& q, DofLayout L, const RodFrames& frames, int reps,
               int inner) {
  constexpr int N = Term::stencil_dofs;
  const Configuration c(q, L, &frames);
  LocalEnergy<N> e;
  Timing t;
  t.dofs = N;
  volatile double sink = 0;
  t.value_us = 1e6 / inner * bench::best_of(reps, [&] {
                 for (int k = 0; k < inner; ++k) {
                   term.evaluate(0, c, EvalRequest{EvalOrder::value, HessianProjection::none}, e);
                   sink = sink + e.value;
                 }
               });
  t.full_us = 1e6 / inner * bench::best_of(reps, [&] {
                for (int k = 0; k < inner; ++k) {
                  term.evaluate(0, c, EvalRequest{EvalOrder::hessian, HessianProjection::clamp}, e);
                  sink = sink + e.hessian(0, 0);
                }
              });
  // FD gradient error over the global DOFs of the stencil (duplicates summed)
  term.evaluate(0, c, EvalRequest{EvalOrder::gradient, HessianProjection::none}, e);
  const auto dofs = term.dofs(0);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(q.size()), gfd = g;
  for (int a = 0; a < N; ++a)
    g[dofs[static_cast<std::size_t>(a)]] += e.gradient[a];
  const double h = 1e-6;
  for (int d : dofs) {
    if (gfd[d] != 0.0) continue;
    Eigen::VectorXd qp = q, qm = q;
    qp[d] += h;
    qm[d] -= h;
    LocalEnergy<N> ep, em;
    term.evaluate(0, Configuration(qp, L, &frames), EvalRequest{EvalOrder::value, HessianProjection::none},
                  ep);
    term.evaluate(0, Configuration(qm, L, &frames), EvalRequest{EvalOrder::value, HessianProjection::none},
                  em);
    gfd[d] = (ep.value - em.value) / (2 * h);
  }
  t.fd_error = (g - gfd).norm() / g.norm();
  return t;
}

Eigen::VectorXd deform(const Eigen::VectorXd& q0, DofLayout L, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::VectorXd q = q0;
  for (int k = 0; k < 3 * L.vertices; ++k)
    q[k] += 0.08 * U(rng);
  for (int e = 0; e < L.angles; ++e)
    q[L.angle(e)] += 0.7 * U(rng);
  return q;
}

template <class A, class B>
Timing point_pair(int reps, int inner) {
  Cfg c;
  const int s = c.add(Vec3(0.1, -0.2, 0.3));
  const A a = make<A>(c, s, Vec3(0.1, 0.05, -1.0).normalized());
  const B b = make<B>(c, s, Vec3(0.3, 0.1, 1.0).normalized());
  const DofLayout L = c.layout();
  const Eigen::VectorXd q0 = c.q();
  PointConnection<A, B> term(L);
  term.add(a, b, Configuration(q0, L, &c.frames), PointSettings{1.0, 1.0, {}, {}});
  return measure(term, deform(q0, L, 1), L, c.frames, reps, inner);
}
template <class A, class B>
Timing curve_pair(int reps, int inner) {
  Cfg c;
  const int s0 = c.add(Vec3(0, 0, 0)), s1 = c.add(Vec3(1.0, 0.1, -0.1));
  const A a = make_edge<A>(c, s0, s1, Vec3(0, -1, 0.2).normalized());
  const B b = make_edge<B>(c, s0, s1, Vec3(0, 1, 0.3).normalized());
  const DofLayout L = c.layout();
  const Eigen::VectorXd q0 = c.q();
  CurveConnection<A, B> term(L);
  term.add(a, b, Configuration(q0, L, &c.frames), CurveSettings{1.0, {}});
  return measure(term, deform(q0, L, 2), L, c.frames, reps, inner);
}

Timing der_joint(int reps, int inner) {
  Cfg c;
  const int v0 = c.add(Vec3(0, 0, 0)), v1 = c.add(Vec3(1, 0.1, 0)), v2 = c.add(Vec3(2, 0.3, 0.1));
  const int e0 = c.rod(v0, v1), e1 = c.rod(v1, v2);
  const DofLayout L = c.layout();
  DiscreteElasticRod der(L);
  der.add({v0, v1, v2}, {e0, e1}, c.frames, {c.x[0], c.x[1], c.x[2]}, {0.0, 0.0}, Eigen::Matrix2d::Identity(),
          1.0);
  return measure(der, deform(c.q(), L, 3), L, c.frames, reps, inner);
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_connect");
  bench::Results res(args);
  const int inner = args.quick ? 200 : 2000;
  const Timing base = der_joint(args.reps, inner);
  bench::Table table({"energy", "dofs", "value [us]", "full [us]", "full / DER joint", "FD grad rel. error"});
  auto row = [&](const std::string& name, const Timing& t) {
    table.row({name, std::to_string(t.dofs), bench::fmt(t.value_us, "%.3f"), bench::fmt(t.full_us, "%.3f"),
               bench::fmt(t.full_us / base.full_us, "%.2f"), bench::fmt(t.fd_error, "%.1e")});
    res.set(name + "_full_us", t.full_us);
    res.set(name + "_value_us", t.value_us);
    res.set(name + "_ratio_to_der", t.full_us / base.full_us);
    res.set(name + "_fd_error", t.fd_error);
  };
  row("DER joint (baseline)", base);
  const int r = args.reps;
  row("point rod-rod", point_pair<RodVertexSide, RodVertexSide>(r, inner));
  row("point rod-shell interior", point_pair<RodVertexSide, ShellInteriorSide>(r, inner));
  row("point rod-shell boundary", point_pair<RodVertexSide, ShellBoundarySide>(r, inner));
  row("point rod-solid tet", point_pair<RodVertexSide, SolidTetSide>(r, inner));
  row("point ring-ring", point_pair<ShellInteriorSide, ShellInteriorSide>(r, inner));
  row("point ring-triangle", point_pair<ShellInteriorSide, ShellBoundarySide>(r, inner));
  row("point ring-tet", point_pair<ShellInteriorSide, SolidTetSide>(r, inner));
  row("point triangle-triangle", point_pair<ShellBoundarySide, ShellBoundarySide>(r, inner));
  row("point triangle-tet", point_pair<ShellBoundarySide, SolidTetSide>(r, inner));
  row("point tet-tet", point_pair<SolidTetSide, SolidTetSide>(r, inner));
  row("curve rod-edge1", curve_pair<RodEdgeSide, ShellBoundaryEdgeSide>(r, inner));
  row("curve rod-edge2", curve_pair<RodEdgeSide, SurfaceEdgeSide>(r, inner));
  row("curve edge1-edge1", curve_pair<ShellBoundaryEdgeSide, ShellBoundaryEdgeSide>(r, inner));
  row("curve edge1-edge2", curve_pair<ShellBoundaryEdgeSide, SurfaceEdgeSide>(r, inner));
  row("curve edge2-edge2", curve_pair<SurfaceEdgeSide, SurfaceEdgeSide>(r, inner));
  std::printf(
      "Connection stencils: time per evaluation (best of %d x %d) and FD error, baseline = one DER joint\n",
      args.reps, inner);
  table.print();
  res.write();
  return 0;
}
