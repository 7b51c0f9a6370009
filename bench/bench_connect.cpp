// Cost of the connection energies per stencil, next to their derivative error (docs/design.md §3: time and
// error side by side). For every side pair of the builder (10 point, 5 curve) one stencil in a
// deformed configuration: the time of a value evaluation, of value + gradient + exact Hessian, and of
// the full evaluation with the PSD projection, the ratio to a discrete-elastic-rod joint evaluated
// the same way in the same run (the baseline), and the relative finite-difference error of the
// gradient (central differences, h = 1e-6: ~1e-9 expected). A second table compares, in the same
// run, the rotation-vector derivatives (elastic/frame_energy.hpp) with the methods they replaced:
// one Dual<11> over a DER joint, and the Dual<18> chain rule over the 18 frame entries of a connection.
//
//   ./bench/bench_connect [--out DIR] [--quick] [--reps K]
#include <anydim/connect.hpp>
#include <anydim/elastic.hpp>
#include <anydim/precompiled/elastic.hpp> // extern instantiations when anydim::precompiled is linked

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
  double value_us = 0, exact_us = 0, full_us = 0, fd_error = 0;
  int dofs = 0;
};

/// A connection term evaluated by its reference path (direct Dual<18> chain rule over the 18 frame
/// entries, the method before the rotation-vector reduction): the "before" of the speed-up.
template <class Term>
struct ReferencePath {
  const Term& term;
  static constexpr int stencil_dofs = Term::stencil_dofs;
  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req,
                LocalEnergy<stencil_dofs>& out) const {
    if (!req.gradient()) return term.evaluate(i, c, req, out);
    const bool ok = term.evaluate_reference(i, c, out);
    if (req.hessian()) project_psd(out.hessian, req.projection);
    return ok;
  }
  [[nodiscard]] const auto& dofs(std::size_t i) const { return term.dofs(i); }
};

/// A DER joint differentiated by one Dual<11> over its whole stencil (the method before the
/// rotation-vector reduction of elastic/frame_energy.hpp).
struct DerDual11 {
  const DiscreteElasticRod& der;
  static constexpr int stencil_dofs = 11;
  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req, LocalEnergy<11>& out) const {
    if (!req.gradient()) return der.evaluate(i, c, req, out);
    const auto& j = der.joint(i);
    using D = Dual<11>;
    std::array<Vec3T<D>, 3> xd;
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k)
        xd[static_cast<std::size_t>(v)][k] =
            D::variable(c.x(j.vertices[static_cast<std::size_t>(v)])[k], 3 * v + k);
    const auto p = DiscreteElasticRod::parts<D>(j, *c.frames(), xd, D::variable(c.theta(j.edges[0]), 9),
                                                D::variable(c.theta(j.edges[1]), 10));
    const D E = p.bending + p.twisting;
    out.value = E.value();
    out.gradient = E.gradient();
    if (req.hessian()) {
      out.hessian = E.hessian();
      project_psd<11>(out.hessian, req.projection);
    }
    return true;
  }
  [[nodiscard]] const auto& dofs(std::size_t i) const { return der.dofs(i); }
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
  t.exact_us = 1e6 / inner * bench::best_of(reps, [&] {
                 for (int k = 0; k < inner; ++k) {
                   term.evaluate(0, c, EvalRequest{EvalOrder::hessian, HessianProjection::none}, e);
                   sink = sink + e.hessian(0, 0);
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
Timing point_pair(int reps, int inner, bool reference = false) {
  Cfg c;
  const int s = c.add(Vec3(0.1, -0.2, 0.3));
  const A a = make<A>(c, s, Vec3(0.1, 0.05, -1.0).normalized());
  const B b = make<B>(c, s, Vec3(0.3, 0.1, 1.0).normalized());
  const DofLayout L = c.layout();
  const Eigen::VectorXd q0 = c.q();
  PointConnection<A, B> term(L);
  term.add(a, b, Configuration(q0, L, &c.frames), PointSettings{1.0, 1.0, {}, {}});
  if (reference)
    return measure(ReferencePath<PointConnection<A, B>>{term}, deform(q0, L, 1), L, c.frames, reps, inner);
  return measure(term, deform(q0, L, 1), L, c.frames, reps, inner);
}
template <class A, class B>
Timing curve_pair(int reps, int inner, bool reference = false) {
  Cfg c;
  const int s0 = c.add(Vec3(0, 0, 0)), s1 = c.add(Vec3(1.0, 0.1, -0.1));
  const A a = make_edge<A>(c, s0, s1, Vec3(0, -1, 0.2).normalized());
  const B b = make_edge<B>(c, s0, s1, Vec3(0, 1, 0.3).normalized());
  const DofLayout L = c.layout();
  const Eigen::VectorXd q0 = c.q();
  CurveConnection<A, B> term(L);
  term.add(a, b, Configuration(q0, L, &c.frames), CurveSettings{1.0, {}});
  if (reference)
    return measure(ReferencePath<CurveConnection<A, B>>{term}, deform(q0, L, 2), L, c.frames, reps, inner);
  return measure(term, deform(q0, L, 2), L, c.frames, reps, inner);
}

Timing der_joint(int reps, int inner, bool dual11 = false) {
  Cfg c;
  const int v0 = c.add(Vec3(0, 0, 0)), v1 = c.add(Vec3(1, 0.1, 0)), v2 = c.add(Vec3(2, 0.3, 0.1));
  const int e0 = c.rod(v0, v1), e1 = c.rod(v1, v2);
  const DofLayout L = c.layout();
  DiscreteElasticRod der(L);
  der.add({v0, v1, v2}, {e0, e1}, c.frames, {c.x[0], c.x[1], c.x[2]}, {0.0, 0.0}, Eigen::Matrix2d::Identity(),
          1.0);
  if (dual11) return measure(DerDual11{der}, deform(c.q(), L, 3), L, c.frames, reps, inner);
  return measure(der, deform(c.q(), L, 3), L, c.frames, reps, inner);
}

} // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, "bench_connect");
  bench::Results res(args);
  const int inner = args.quick ? 200 : 2000;
  const Timing base = der_joint(args.reps, inner);
  bench::Table table({"energy", "dofs", "value [us]", "exact H [us]", "full [us]", "full / DER joint",
                      "FD grad rel. error"});
  auto row = [&](const std::string& name, const Timing& t) {
    table.row({name, std::to_string(t.dofs), bench::fmt(t.value_us, "%.3f"), bench::fmt(t.exact_us, "%.3f"),
               bench::fmt(t.full_us, "%.3f"), bench::fmt(t.full_us / base.full_us, "%.2f"),
               bench::fmt(t.fd_error, "%.1e")});
    res.set(name + "_exact_us", t.exact_us);
    res.set(name + "_full_us", t.full_us);
    res.set(name + "_value_us", t.value_us);
    res.set(name + "_ratio_to_der", t.full_us / base.full_us);
    res.set(name + "_fd_error", t.fd_error);
  };
  row("DER joint (baseline)", base);
  const int r = args.reps;
  const Timing rod_rod = point_pair<RodVertexSide, RodVertexSide>(r, inner);
  const Timing rod_ring = point_pair<RodVertexSide, ShellInteriorSide>(r, inner);
  const Timing tet_tet = point_pair<SolidTetSide, SolidTetSide>(r, inner);
  const Timing rod_edge2 = curve_pair<RodEdgeSide, SurfaceEdgeSide>(r, inner);
  row("point rod-rod", rod_rod);
  row("point rod-shell interior", rod_ring);
  row("point rod-shell boundary", point_pair<RodVertexSide, ShellBoundarySide>(r, inner));
  row("point rod-solid tet", point_pair<RodVertexSide, SolidTetSide>(r, inner));
  row("point ring-ring", point_pair<ShellInteriorSide, ShellInteriorSide>(r, inner));
  row("point ring-triangle", point_pair<ShellInteriorSide, ShellBoundarySide>(r, inner));
  row("point ring-tet", point_pair<ShellInteriorSide, SolidTetSide>(r, inner));
  row("point triangle-triangle", point_pair<ShellBoundarySide, ShellBoundarySide>(r, inner));
  row("point triangle-tet", point_pair<ShellBoundarySide, SolidTetSide>(r, inner));
  row("point tet-tet", tet_tet);
  row("curve rod-edge1", curve_pair<RodEdgeSide, ShellBoundaryEdgeSide>(r, inner));
  row("curve rod-edge2", rod_edge2);
  row("curve edge1-edge1", curve_pair<ShellBoundaryEdgeSide, ShellBoundaryEdgeSide>(r, inner));
  row("curve edge1-edge2", curve_pair<ShellBoundaryEdgeSide, SurfaceEdgeSide>(r, inner));
  row("curve edge2-edge2", curve_pair<SurfaceEdgeSide, SurfaceEdgeSide>(r, inner));
  std::printf(
      "Connection stencils: time per evaluation (best of %d x %d) and FD error, baseline = one DER joint\n"
      "(exact H: value + gradient + unprojected Hessian; full: with the PSD projection)\n",
      args.reps, inner);
  table.print();
  // before / after: the rotation-vector reduction against the method it replaced, same run
  bench::Table ba({"energy", "before: exact H [us]", "after: exact H [us]", "speed-up", "before: full [us]",
                   "after: full [us]", "speed-up", "FD grad error (before / after)"});
  auto cmp = [&](const std::string& name, const Timing& before, const Timing& after) {
    ba.row({name, bench::fmt(before.exact_us, "%.3f"), bench::fmt(after.exact_us, "%.3f"),
            bench::fmt(before.exact_us / after.exact_us, "%.2fx"), bench::fmt(before.full_us, "%.3f"),
            bench::fmt(after.full_us, "%.3f"), bench::fmt(before.full_us / after.full_us, "%.2fx"),
            bench::fmt(before.fd_error, "%.1e") + " / " + bench::fmt(after.fd_error, "%.1e")});
    res.set(name + "_before_exact_us", before.exact_us);
    res.set(name + "_speedup_exact", before.exact_us / after.exact_us);
    res.set(name + "_speedup_full", before.full_us / after.full_us);
  };
  cmp("DER joint (Dual<11> -> frames)", der_joint(r, inner, true), base);
  cmp("point rod-rod (Dual<18> -> Dual<6>)", point_pair<RodVertexSide, RodVertexSide>(r, inner, true),
      rod_rod);
  cmp("point rod-shell interior", point_pair<RodVertexSide, ShellInteriorSide>(r, inner, true), rod_ring);
  cmp("point tet-tet", point_pair<SolidTetSide, SolidTetSide>(r, inner, true), tet_tet);
  cmp("curve rod-edge2", curve_pair<RodEdgeSide, SurfaceEdgeSide>(r, inner, true), rod_edge2);
  std::printf("\nBefore / after (same run): derivative method of the DER joint and the connections\n");
  ba.print();
  res.write();
  return 0;
}
