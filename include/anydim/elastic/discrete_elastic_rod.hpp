#pragma once
// Discrete elastic rods (Bergou et al. 2010; thesis §4.1, eq. 4.4-4.6): bending and twisting at
// every rod joint (a vertex between two consecutive rod edges), with one material angle theta per
// rod edge as an extra DOF and time-parallel reference frames (RodFrames). Stretching is the K = 1
// simplex element (simplex_element.hpp with RodStretch, eq. 4.3).
//
// Per joint i between edges e0 = x_i - x_{i-1} and e1 = x_{i+1} - x_i (unit tangents t0, t1):
//   reference directors    r_j = P_{t_j,old -> t_j} r_j,old              (time-parallel transport)
//   material directors     m1_j = cos(theta_j) r_j + sin(theta_j) t_j x r_j,  m2_j = t_j x m1_j
//   curvature binormal     (kb)_i = 2 t0 x t1 / (1 + t0 . t1)
//   material curvature     kappa_i = 1/2 sum_j ((kb)_i . m2_j, -(kb)_i . m1_j)          (eq. 4.6)
//   reference twist        r_i = signed angle about t1 from P_{t0 -> t1} r_0 to r_1, continued
//                          from its value at the last accepted step (no 2 pi jumps)
//   twist                  m_i = theta_1 - theta_0 + r_i
//   energy                 1/(2 l_bar) (kappa - kappa_bar)^T B (kappa - kappa_bar)          (eq. 4.5)
//                        + beta/(2 l_bar) (m - m_bar)^2                                     (eq. 4.4)
// with l_bar the Voronoi length (|e0_bar| + |e1_bar|)/2, B = diag(Y I1, Y I2) averaged over the two
// edges, beta = G J. kappa_bar and m_bar are measured in the rest configuration, so a rod with
// natural curvature and twist (a helix) is at rest there. The energy is a smooth function of the
// 11 stencil DOFs (x_{i-1}, x_i, x_{i+1}, theta_0, theta_1) given the stored frames. It is also a
// function of the two edges' material frames alone (parts_from_frames), so its exact gradient and
// Hessian (including the derivatives of the time-parallel transport and of the reference twist)
// come from frame_pair_derivatives (elastic/frame_energy.hpp): Dual<4> per edge frame (over the
// edge vector and the angle), Dual<6> for
// the energy over the frames' rotation vectors instead of one Dual<11> over the stencil (bench_connect's
// before / after table compares both in one run).
#include <anydim/core/errors.hpp>
#include <anydim/core/vec.hpp>
#include <anydim/elastic/dual.hpp>
#include <anydim/elastic/energy_concepts.hpp>
#include <anydim/elastic/frame_energy.hpp>
#include <anydim/elastic/material.hpp>
#include <anydim/elastic/projection.hpp>
#include <anydim/elastic/rod_frames.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

namespace anydim {

/// Curvature binormal (kb) = 2 t0 x t1 / (1 + t0 . t1) of two unit tangents.
template <class T>
Vec3T<T> curvature_binormal(const Vec3T<T>& t0, const Vec3T<T>& t1) {
  return t0.cross(t1) * (T(2.0) / (T(1.0) + t0.dot(t1)));
}

class DiscreteElasticRod {
public:
  static constexpr int stencil_dofs = 11;
  static constexpr bool uses_rod_frames = true;

  struct Joint {
    std::array<int, 3> vertices; // x_{i-1}, x_i, x_{i+1}
    std::array<int, 2> edges;    // rod edges (x_{i-1}, x_i), (x_i, x_{i+1}): RodFrames / angle indices
    Eigen::Matrix2d bending = Eigen::Matrix2d::Zero();        // B
    double twisting = 0.0;                                    // beta
    double voronoi_length = 0.0;                              // l_bar
    Eigen::Vector2d rest_curvature = Eigen::Vector2d::Zero(); // kappa_bar
    double rest_twist = 0.0;                                  // m_bar
    double reference_twist = 0.0;                             // reference twist at the last accepted step
  };

  /// Energy parts of one joint.
  template <class T>
  struct Parts {
    T bending;
    T twisting;
    Eigen::Matrix<T, 2, 1> curvature;
    T twist;
  };

  explicit DiscreteElasticRod(DofLayout layout = {}) : layout_(layout) {}
  void set_layout(DofLayout layout) {
    layout_ = layout;
    for (std::size_t i = 0; i < joints_.size(); ++i)
      dofs_[i] = make_dofs(joints_[i]);
  }

  /// Adds the joint between rod edges e0 = (v0, v1) and e1 = (v1, v2) of `frames` (which must hold
  /// the rest frames). Rest curvature and twist are measured at the rest positions and angles.
  std::size_t add(const std::array<int, 3>& v, const std::array<int, 2>& e, const RodFrames& frames,
                  const std::array<Vec3, 3>& rest, const std::array<double, 2>& rest_theta,
                  const Eigen::Matrix2d& B, double beta) {
    if (frames.edge(e[0])[0] != v[0] || frames.edge(e[0])[1] != v[1] || frames.edge(e[1])[0] != v[1] ||
        frames.edge(e[1])[1] != v[2])
      raise<input_error>("rod joint at vertex ", v[1], ": edges ", e[0], ", ", e[1],
                         " are not oriented along the chain ", v[0], " -> ", v[1], " -> ", v[2]);
    Joint j;
    j.vertices = v;
    j.edges = e;
    j.bending = B;
    j.twisting = beta;
    j.voronoi_length = 0.5 * ((rest[1] - rest[0]).norm() + (rest[2] - rest[1]).norm());
    if (!(1.0 + (rest[1] - rest[0]).normalized().dot((rest[2] - rest[1]).normalized()) > 1e-8))
      raise<input_error>("rod joint at vertex ", v[1], ": the rod folds back on itself in its rest shape");
    j.reference_twist = 0.0;
    j.reference_twist = reference_twist_of<double>(j, frames, rest[0], rest[1], rest[2]);
    const Parts<double> p = parts<double>(j, frames, rest, rest_theta[0], rest_theta[1]);
    j.rest_curvature = p.curvature;
    j.rest_twist = p.twist;
    joints_.push_back(j);
    dofs_.push_back(make_dofs(j));
    return joints_.size() - 1;
  }

  [[nodiscard]] std::size_t size() const { return joints_.size(); }
  [[nodiscard]] const std::array<int, 11>& dofs(std::size_t i) const { return dofs_[i]; }
  [[nodiscard]] const Joint& joint(std::size_t i) const { return joints_[i]; }
  [[nodiscard]] Joint& joint(std::size_t i) { return joints_[i]; }

  /// Reference twist of joint j for current positions (continued from j.reference_twist).
  template <class T>
  static T reference_twist_of(const Joint& j, const RodFrames& frames, const Vec3T<T>& x0, const Vec3T<T>& x1,
                              const Vec3T<T>& x2) {
    const Vec3T<T> t0 = (x1 - x0).normalized(), t1 = (x2 - x1).normalized();
    return reference_twist_of<T>(j, frames, t0, t1);
  }

  /// Bending and twisting energy, curvature and twist of joint j (eq. 4.4-4.6) in scalar type T.
  template <class T>
  static Parts<T> parts(const Joint& j, const RodFrames& frames, const std::array<Vec3T<T>, 3>& x,
                        const T& theta0, const T& theta1) {
    const Vec3T<T> t0 = (x[1] - x[0]).normalized(), t1 = (x[2] - x[1]).normalized();
    const Vec3T<T> r0 = frames.reference_director<T>(j.edges[0], t0);
    const Vec3T<T> r1 = frames.reference_director<T>(j.edges[1], t1);
    const auto m0 = material_directors<T>(t0, r0, theta0);
    const auto m1 = material_directors<T>(t1, r1, theta1);
    const Vec3T<T> kb = curvature_binormal<T>(t0, t1);
    Parts<T> p;
    p.curvature[0] = T(0.5) * kb.dot(m0[1] + m1[1]); // eq. 4.6
    p.curvature[1] = T(-0.5) * kb.dot(m0[0] + m1[0]);
    p.twist = theta1 - theta0 + reference_twist_from_directors<T>(j, t0, t1, r0, r1);
    set_energies<T>(j, p);
    return p;
  }
  /// The same parts from the two edges' material frames f_k = {m1_k, m2_k, t_k}: the twist is the
  /// angle about t1 from the space-parallel transport of m1_0 to m1_1, which equals
  /// theta1 - theta0 + reference twist up to the constant 2 pi multiple `twist_offset` (the transport
  /// P_{t0->t1} maps a rotation about t0 to the same rotation about t1).
  template <class T>
  static Parts<T> parts_from_frames(const Joint& j, const DirectorFrame<T>& f0, const DirectorFrame<T>& f1,
                                    double twist_offset) {
    const Vec3T<T> kb = curvature_binormal<T>(f0[2], f1[2]);
    Parts<T> p;
    p.curvature[0] = T(0.5) * kb.dot(Vec3T<T>(f0[1] + f1[1])); // eq. 4.6
    p.curvature[1] = T(-0.5) * kb.dot(Vec3T<T>(f0[0] + f1[0]));
    p.twist = signed_angle<T>(parallel_transport<T>(f0[0], f0[2], f1[2]), f1[0], f1[2]) + T(twist_offset);
    set_energies<T>(j, p);
    return p;
  }
  /// Parts of joint i in configuration c (for tests and diagnostics).
  [[nodiscard]] Parts<double> parts(std::size_t i, const Configuration& c) const {
    const Joint& j = joints_[i];
    return parts<double>(j, *frames_of(c),
                         std::array<Vec3, 3>{c.x(j.vertices[0]), c.x(j.vertices[1]), c.x(j.vertices[2])},
                         c.theta(j.edges[0]), c.theta(j.edges[1]));
  }

  /// A template (of nothing) so that the frame derivatives and the projection are instantiated only
  /// in a TU that evaluates rod joints, not in every TU that includes this header.
  template <int = 0>
  bool evaluate(std::size_t i, const Configuration& c, const EvalRequest& req, LocalEnergy<11>& out) const {
    const Joint& j = joints_[i];
    const RodFrames& frames = *frames_of(c);
    const std::array<Vec3, 3> x{c.x(j.vertices[0]), c.x(j.vertices[1]), c.x(j.vertices[2])};
    const Vec3 t0 = (x[1] - x[0]).normalized(), t1 = (x[2] - x[1]).normalized();
    if (!(1.0 + t0.dot(t1) > 1e-10) || !frames.transportable(j.edges[0], t0) ||
        !frames.transportable(j.edges[1], t1) || !((x[1] - x[0]).norm() > 0.0) ||
        !((x[2] - x[1]).norm() > 0.0))
      return false;
    const double th0 = c.theta(j.edges[0]), th1 = c.theta(j.edges[1]);
    if (!req.gradient()) {
      const auto p = parts<double>(j, frames, x, th0, th1);
      out.value = p.bending + p.twisting;
      return std::isfinite(out.value);
    }
    // derivatives: each edge's material frame with Dual<4> over (its edge vector, its angle), the
    // energy over the frames' rotation vectors with Dual<6> (elastic/frame_energy.hpp)
    const std::array<DirectorFrame<Dual<4>>, 2> f{edge_frame(j, frames, 0, x[0], x[1], th0),
                                                  edge_frame(j, frames, 1, x[1], x[2], th1)};
    const double psi = signed_angle<double>(parallel_transport<double>(detail::frame_values(f[0])[0], t0, t1),
                                            detail::frame_values(f[1])[0], t1);
    const double twist = parts<double>(j, frames, x, th0, th1).twist;
    constexpr double two_pi = 2.0 * std::numbers::pi;
    const double offset = two_pi * std::round((twist - psi) / two_pi);
    auto energy = [&j, offset](const auto& m0, const auto& m1) {
      using T = typename std::decay_t<decltype(m0[0])>::Scalar;
      const Parts<T> p = parts_from_frames<T>(j, m0, m1, offset);
      return T(p.bending + p.twisting);
    };
    // local DOFs of edge k: (x_{k+1} - x_k, theta_k)
    static constexpr std::array<RelativeMap<4>, 2> map{
        {{{3, 4, 5, 9}, {0, 1, 2, -1}}, {{6, 7, 8, 10}, {3, 4, 5, -1}}}};
    frame_pair_derivatives<11, 4, 4>(f[0], f[1], map[0], map[1], energy, req.hessian(), out.value,
                                     out.gradient, out.hessian);
    if (req.hessian()) project_psd<11>(out.hessian, req.projection);
    return std::isfinite(out.value) && all_finite(out.gradient) &&
           (!req.hessian() || all_finite(out.hessian));
  }

  /// After an accepted step (frames already transported): store each joint's reference twist, the
  /// anchor that keeps the reference twist continuous through the next step.
  void end_step(const Configuration& c) {
    const RodFrames& frames = *frames_of(c);
    for (auto& j : joints_)
      j.reference_twist =
          reference_twist_of<double>(j, frames, c.x(j.vertices[0]), c.x(j.vertices[1]), c.x(j.vertices[2]));
  }

  /// Checkpoint state: each joint's reference twist (the anchor end_step stores), one double per joint.
  [[nodiscard]] std::size_t state_size() const { return joints_.size(); }
  void save_state(std::span<double> out) const {
    check_state_size(out.size());
    for (std::size_t i = 0; i < joints_.size(); ++i)
      out[i] = joints_[i].reference_twist;
  }
  void load_state(std::span<const double> in) {
    check_state_size(in.size());
    for (std::size_t i = 0; i < joints_.size(); ++i)
      joints_[i].reference_twist = in[i];
  }

private:
  void check_state_size(std::size_t n) const {
    if (n != joints_.size())
      raise<input_error>("DiscreteElasticRod: state of ", n, " doubles for ", joints_.size(), " joints");
  }
  template <class T>
  static void set_energies(const Joint& j, Parts<T>& p) {
    const Eigen::Matrix<T, 2, 1> dk = p.curvature - j.rest_curvature.template cast<T>();
    const T il = T(1.0 / j.voronoi_length);
    p.bending = T(0.5) * il *
                (dk[0] * dk[0] * T(j.bending(0, 0)) + T(2.0 * j.bending(0, 1)) * dk[0] * dk[1] +
                 dk[1] * dk[1] * T(j.bending(1, 1))); // eq. 4.5
    const T dm = p.twist - T(j.rest_twist);
    p.twisting = T(0.5 * j.twisting) * il * dm * dm; // eq. 4.4
  }
  /// Material frame of the joint's edge k as a Dual<4> function of (edge vector b - a, theta_k).
  template <int = 0>
  static DirectorFrame<Dual<4>> edge_frame(const Joint& j, const RodFrames& frames, int k, const Vec3& a,
                                           const Vec3& b, double theta) {
    using D = Dual<4>;
    Vec3T<D> e;
    for (int c = 0; c < 3; ++c)
      e[c] = D::variable(b[c] - a[c], c);
    return frames.material_frame<D>(j.edges[static_cast<std::size_t>(k)], Vec3T<D>::Zero(), e,
                                    D::variable(theta, 3));
  }
  static const RodFrames* frames_of(const Configuration& c) {
    if (c.frames() == nullptr)
      raise<input_error>("DiscreteElasticRod: the configuration carries no rod frames");
    return c.frames();
  }
  template <class T>
  static T reference_twist_of(const Joint& j, const RodFrames& frames, const Vec3T<T>& t0,
                              const Vec3T<T>& t1) {
    return reference_twist_from_directors<T>(j, t0, t1, frames.reference_director<T>(j.edges[0], t0),
                                             frames.reference_director<T>(j.edges[1], t1));
  }
  template <class T>
  static T reference_twist_from_directors(const Joint& j, const Vec3T<T>& t0, const Vec3T<T>& t1,
                                          const Vec3T<T>& r0, const Vec3T<T>& r1) {
    const Vec3T<T> u = parallel_transport<T>(r0, t0, t1);
    const T phi = signed_angle<T>(u, r1, t1);
    // continue from the last accepted value: add the 2 pi multiple nearest to it (a constant)
    constexpr double two_pi = 2.0 * std::numbers::pi;
    const double k = std::round((j.reference_twist - value_of(phi)) / two_pi);
    return phi + T(k * two_pi);
  }
  std::array<int, 11> make_dofs(const Joint& j) const {
    std::array<int, 11> d;
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k)
        d[static_cast<std::size_t>(3 * v + k)] = 3 * j.vertices[static_cast<std::size_t>(v)] + k;
    d[9] = layout_.angle(j.edges[0]);
    d[10] = layout_.angle(j.edges[1]);
    return d;
  }

  DofLayout layout_;
  std::vector<Joint> joints_;
  std::vector<std::array<int, 11>> dofs_;
};

static_assert(SteppedEnergyTerm<DiscreteElasticRod> && StatefulEnergyTerm<DiscreteElasticRod>);

} // namespace anydim
