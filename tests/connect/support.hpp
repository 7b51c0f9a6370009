#pragma once
// Shared helpers of the connect tests: a finite-difference check on the assembled (global) gradient
// and Hessian of one stencil (stencils may list a DOF twice: padded vertex-normal rings and shared
// vertices), random rotations, and side factories that build small configurations for every side kind.
//
// FD tolerance reasoning (as tests/elastic/fd_check.hpp): central differences with step h = 1e-6 on
// O(1) coordinates have truncation error ~ h^2 |E'''| ~ 1e-12 and round-off ~ eps |E| / h ~ 1e-10
// relative, so 1e-6 relative agreement leaves four orders of margin for larger third derivatives
// near the singular sets (frames nearly opposite), while a missing chain-rule term shows as O(1).
#include <anydim/connect/connection_kinds.hpp>
#include <anydim/connect/curve_connection.hpp>
#include <anydim/connect/edge_normal_side.hpp>
#include <anydim/connect/point_connection.hpp>
#include <anydim/connect/rod_side.hpp>
#include <anydim/connect/simplex_side.hpp>
#include <anydim/connect/vertex_normal_side.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <numbers>
#include <random>
#include <tuple>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>

namespace anydim::test {

inline Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond qr(n(rng), n(rng), n(rng), n(rng));
  return qr.normalized().toRotationMatrix();
}
/// The kinds of `Kinds` made by the template `Kind` (PointKind or CurveKind), as a std::tuple: the
/// type list of TEST_CASE_TEMPLATE_APPLY, so the tests cover exactly the side pairs (and side order:
/// rods are side B) that the builder makes.
template <template <class, class> class Kind, class Kinds>
struct kinds_tuple;
template <template <class, class> class Kind, class... K>
struct kinds_tuple<Kind, ConnectionKinds<K...>> {
  template <class X>
  static constexpr bool made_by = std::is_same_v<X, Kind<typename X::side_a, typename X::side_b>>;
  using type = decltype(std::tuple_cat(
      std::declval<std::conditional_t<made_by<K>, std::tuple<K>, std::tuple<>>>()...));
};
using BuilderPointKinds = typename kinds_tuple<PointKind, AllConnectionKinds>::type;
using BuilderCurveKinds = typename kinds_tuple<CurveKind, AllConnectionKinds>::type;
static_assert(std::tuple_size_v<BuilderPointKinds> == 10 && std::tuple_size_v<BuilderCurveKinds> == 5);

/// Rotates the vertices vs of q rigidly by R about p.
inline void rotate_about(Eigen::VectorXd& q, const std::vector<int>& vs, const Vec3& p, const Mat3& R) {
  for (int v : vs)
    q.segment<3>(3 * v) = p + R * (q.segment<3>(3 * v) - p);
}

inline Mat3 rotation(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

struct GlobalFd {
  double gradient_error = 0.0; // ||g_fd - g|| / ||g||
  double hessian_error = 0.0;  // ||H_fd - H||_F / ||H||_F
  double gradient_norm = 0.0;
  double value = 0.0;
};

/// FD check of stencil i of `term` on the global DOFs it touches (duplicates summed as the
/// assembler does), unprojected Hessian.
template <EnergyTerm T>
GlobalFd fd_check_global(const T& term, std::size_t i, const Eigen::VectorXd& q, DofLayout layout,
                         const RodFrames* frames, double h = 1e-6) {
  constexpr int N = T::stencil_dofs;
  const auto dofs = term.dofs(i);
  std::vector<int> u(dofs.begin(), dofs.end());
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  const int n = static_cast<int>(u.size());
  auto pos = [&](int d) { return static_cast<int>(std::lower_bound(u.begin(), u.end(), d) - u.begin()); };
  const EvalRequest req{EvalOrder::hessian, HessianProjection::none};
  auto eval = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::MatrixXd* H) {
    LocalEnergy<N> e;
    REQUIRE(term.evaluate(i, Configuration(x, layout, frames), req, e));
    g = Eigen::VectorXd::Zero(n);
    if (H) *H = Eigen::MatrixXd::Zero(n, n);
    for (int a = 0; a < N; ++a) {
      g[pos(dofs[static_cast<std::size_t>(a)])] += e.gradient[a];
      if (H)
        for (int b = 0; b < N; ++b)
          (*H)(pos(dofs[static_cast<std::size_t>(a)]), pos(dofs[static_cast<std::size_t>(b)])) +=
              e.hessian(a, b);
    }
    return e.value;
  };
  Eigen::VectorXd g, gp, gm;
  Eigen::MatrixXd H;
  GlobalFd r;
  r.value = eval(q, g, &H);
  Eigen::VectorXd gfd(n);
  Eigen::MatrixXd Hfd(n, n);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[u[static_cast<std::size_t>(k)]] += h;
    qm[u[static_cast<std::size_t>(k)]] -= h;
    const double ep = eval(qp, gp, nullptr), em = eval(qm, gm, nullptr);
    gfd[k] = (ep - em) / (2 * h);
    Hfd.col(k) = (gp - gm) / (2 * h);
  }
  r.gradient_norm = g.norm();
  r.gradient_error = (gfd - g).norm() / std::max(g.norm(), 1e-300);
  r.hessian_error = (Hfd - H).norm() / std::max(H.norm(), 1e-300);
  return r;
}

/// A small configuration being built: rest positions, rod frames, and the vertices of each side.
struct Builder {
  std::vector<Vec3> x;
  RodFrames frames;
  std::vector<double> theta;
  int add(const Vec3& p) {
    x.push_back(p);
    return static_cast<int>(x.size()) - 1;
  }
  int add_rod_edge(int a, int b) {
    theta.push_back(0.0);
    return frames.add_edge(
        a, b, x[static_cast<std::size_t>(a)], x[static_cast<std::size_t>(b)],
        any_perpendicular((x[static_cast<std::size_t>(b)] - x[static_cast<std::size_t>(a)]).normalized()));
  }
  [[nodiscard]] DofLayout layout() const { return {static_cast<int>(x.size()), frames.size()}; }
  [[nodiscard]] Eigen::VectorXd dofs() const {
    const DofLayout L = layout();
    Eigen::VectorXd q(L.size());
    for (std::size_t v = 0; v < x.size(); ++v)
      q.segment<3>(3 * static_cast<Eigen::Index>(v)) = x[v];
    for (std::size_t e = 0; e < theta.size(); ++e)
      q[L.angle(static_cast<int>(e))] = theta[e];
    return q;
  }
};

/// An orthonormal basis (u, v, w) with u given.
inline std::array<Vec3, 3> basis(const Vec3& u) {
  const Vec3 a = u.normalized(), b = any_perpendicular(a);
  return {a, b, a.cross(b)};
}

/// Side factories: make<S>(builder, shared vertices, direction u) builds a side of type S whose
/// component lies towards u from the shared vertex (point) or the shared edge (curve); returns the
/// side and the vertices it added (its "component", used to rotate it).
template <class S>
struct Factory;

template <>
struct Factory<RodVertexSide> {
  static std::pair<RodVertexSide, std::vector<int>> make(Builder& B, int shared, const Vec3& u,
                                                         bool flip = false) {
    const int o = B.add(B.x[static_cast<std::size_t>(shared)] + 0.9 * u.normalized());
    const int e = flip ? B.add_rod_edge(o, shared) : B.add_rod_edge(shared, o);
    return {RodVertexSide(e, B.frames, shared), {o}};
  }
};
template <>
struct Factory<ShellBoundarySide> {
  static std::pair<ShellBoundarySide, std::vector<int>> make(Builder& B, int shared, const Vec3& u,
                                                             bool = false) {
    const auto [a, b, c] = basis(u);
    const Vec3 p0 = B.x[static_cast<std::size_t>(shared)];
    const Vec3 p1 = p0 + 0.8 * a + 0.5 * b + 0.05 * c, p2 = p0 + 0.9 * a - 0.45 * b - 0.05 * c;
    const int v1 = B.add(p1), v2 = B.add(p2);
    const Vec3 axis = (p1 - p0).normalized() + (p2 - p0).normalized(); // bisector of the triangle's angle
    return {ShellBoundarySide({shared, v1, v2}, {p0, p1, p2}, axis), {v1, v2}};
  }
};
template <>
struct Factory<SolidTetSide> {
  static std::pair<SolidTetSide, std::vector<int>> make(Builder& B, int shared, const Vec3& u, bool = false) {
    const auto [a, b, c] = basis(u);
    const Vec3 p0 = B.x[static_cast<std::size_t>(shared)];
    std::array<Vec3, 4> p{p0, Vec3(p0 + 0.8 * a + 0.5 * b), Vec3(p0 + 0.85 * a - 0.25 * b + 0.45 * c),
                          Vec3(p0 + 0.75 * a - 0.3 * b - 0.4 * c)};
    Eigen::Matrix3d E;
    for (int k = 0; k < 3; ++k)
      E.col(k) = p[static_cast<std::size_t>(k + 1)] - p0;
    if (E.determinant() < 0) std::swap(p[2], p[3]);
    const int v1 = B.add(p[1]), v2 = B.add(p[2]), v3 = B.add(p[3]);
    return {SolidTetSide({shared, v1, v2, v3}, p, a), {v1, v2, v3}};
  }
};
template <>
struct Factory<ShellInteriorSide> {
  static std::pair<ShellInteriorSide, std::vector<int>> make(Builder& B, int shared, const Vec3& u,
                                                             bool = false) {
    // a bumpy closed one-ring of 5 vertices around the axis u (valence below the capacity: padded)
    const auto [a, b, c] = basis(u);
    const Vec3 p0 = B.x[static_cast<std::size_t>(shared)];
    std::vector<int> ring;
    for (int k = 0; k < 5; ++k) {
      const double t = 2 * std::numbers::pi * (k + 0.1 * k * k) / 5.0;
      ring.push_back(B.add(p0 + 0.7 * (std::cos(t) * b + std::sin(t) * c) + (0.1 + 0.05 * k) * a));
    }
    const ShellInteriorSide probe(shared, ring, true, 1, 1);
    std::array<Vec3, ShellInteriorSide::vertex_slots> x;
    for (int k = 0; k < ShellInteriorSide::vertex_slots; ++k)
      x[static_cast<std::size_t>(k)] = B.x[static_cast<std::size_t>(probe.vertex(k))];
    const int sign = probe.normal<double>(x).dot(a) > 0 ? 1 : -1;
    return {ShellInteriorSide(shared, ring, true, 1, sign), ring};
  }
};

/// Curve sides: the shared edge (s0, s1); the component lies towards u (perpendicular to the edge).
template <>
struct Factory<RodEdgeSide> {
  static std::pair<RodEdgeSide, std::vector<int>> make(Builder& B, std::array<int, 2> s, const Vec3& /*u*/,
                                                       bool flip = false) {
    const int e = flip ? B.add_rod_edge(s[1], s[0]) : B.add_rod_edge(s[0], s[1]);
    return {RodEdgeSide(e, B.frames, s[0]), {}};
  }
};
template <>
struct Factory<ShellBoundaryEdgeSide> {
  static std::pair<ShellBoundaryEdgeSide, std::vector<int>> make(Builder& B, std::array<int, 2> s,
                                                                 const Vec3& u, bool = false) {
    const Vec3 a = B.x[static_cast<std::size_t>(s[0])], b = B.x[static_cast<std::size_t>(s[1])];
    const int w = B.add(0.4 * a + 0.6 * b + 0.8 * u.normalized());
    return {ShellBoundaryEdgeSide(s[0], s[1], {w}), {w}};
  }
};
template <>
struct Factory<SurfaceEdgeSide> {
  static std::pair<SurfaceEdgeSide, std::vector<int>> make(Builder& B, std::array<int, 2> s, const Vec3& u,
                                                           bool = false) {
    const Vec3 a = B.x[static_cast<std::size_t>(s[0])], b = B.x[static_cast<std::size_t>(s[1])];
    const Vec3 t = (b - a).normalized(), n = u.normalized(), side = t.cross(n);
    // two triangles folded by ~100 degrees around the edge, opening towards u
    const int p = B.add(0.3 * a + 0.7 * b + 0.7 * (0.6 * n + 0.8 * side));
    const int q = B.add(0.6 * a + 0.4 * b + 0.8 * (0.7 * n - 0.71 * side));
    return {SurfaceEdgeSide(s[0], s[1], {p, q}), {p, q}};
  }
};

} // namespace anydim::test
