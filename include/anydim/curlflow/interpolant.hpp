#pragma once
// CurlFlow<D, N>: the pointwise divergence-free velocity interpolant of thesis §11.1.2, §12.1.3
// (docs/design.md §1.4, 1.5) -- the analytic curl of a B-spline interpolated potential, with exact closed
// exterior walls by additive ramping (eq. 11.8, 12.12-12.13, §12.3.1). Models VelocityField and
// VelocityFieldWithJacobian; 2D (stream function on nodes) and 3D (vector potential on edges) from
// one code path.
//
// Kernels (§12.1.3): a potential component with orientation set T uses B-spline degree N - 1 along
// the axes in T and N along the others (3D psi_x for N = 2: linear in x, quadratic in y and z; 2D
// psi: quadratic in both), so every velocity component is degree N - 1 in every axis (continuous
// for N >= 2). Any N >= 1 works; N = 1 is the kinked linear Curl-Flow of Fig. 10.1.
//
// Velocity (the curl as the coboundary of docs/design.md §1.1): u_a = face_sign(a) sum_{b in F_a}
// s(b, F_a) d_b psi_{F_a \ b} with F_a the face set normal to a -- u = (d psi/dy, -d psi/dx) in 2D
// (eq. 9.16), u = curl psi in 3D. The Jacobian J_ac = d u_a / d x_c comes from the stencil
// Hessians, so trace(J) (the analytic divergence) vanishes to round-off: the mixed partials
// d_a d_b psi appear twice with opposite signs from the same symmetric Hessian entry.
//
// Weights are computed once per query per axis and kind (degree N at node positions, degree
// N - 1 at edge-centre positions) and shared by all components with the same kind on that axis.
//
// Exact walls (eq. 11.8, 12.12): near a ramped wall w (distance d_w < d0 along its axis) the
// tangential components are corrected additively, psi' = psi + (1 - alpha_w)(psi_t - psi)(cp_w(x)),
// alpha_w = Ramp(d_w / d0); the velocity takes the analytic curl of the correction (the grad alpha x
// (psi - psi_t) and (1 - alpha) curl(psi - psi_t) terms of eq. 12.13). Near edges and corners of the
// box several walls apply; the corrections are nested, psi' = psi_t + prod_w (I - beta_w P_w)(psi -
// psi_t) with beta_w = 1 - alpha_w and P_w g = g o cp_w, which expands to
//     psi'(x) = psi(x) + sum_{A != {}} (-1)^|A| beta_A(x) (psi - psi_t)(cp_A(x)),
// so psi' = psi_t on EVERY ramped wall, corners included (additive single-wall sums are not exact
// there). The target psi_t is the lowest-order (Whitney: linear along a component's other axes,
// piecewise constant along its own) interpolation of the discrete potential on the wall: the wall
// constant for a closed 2D wall, 0 for closed 3D walls after the gauge (psi_tan = 0), and "the
// linearly interpolated target" of §11.2.3 for inflow/open walls, which are ramped only on request.
// Its tangential curl is the discrete wall flux, so the normal velocity on a ramped wall is exactly
// the discrete flux (0 on closed walls) at every wall point. A query farther than d0 from every
// ramped wall does no ramp work.
//
// Samples beyond the walls come from ghost layers (curlflow/extrapolate.hpp: odd reflection through
// the wall sample by default, which keeps the wall value exact). Queries outside the box are evaluated at the
// nearest box point (clamped).
#include <anydim/baseline/curl_noise_concepts.hpp>
#include <anydim/baseline/ramp.hpp>
#include <anydim/core/velocity_field.hpp>
#include <anydim/curlflow/boundary.hpp>
#include <anydim/curlflow/detail/potential_stencil.hpp>
#include <anydim/curlflow/extrapolate.hpp>

#include <bit>
#include <cassert>
#include <type_traits>
#include <utility>

namespace anydim {

/// The thesis's ramps: Bridson's in 2D (§11.2.3), smoothstep in 3D (§12.3.2).
template <int D>
using DefaultRamp = std::conditional_t<D == 2, BridsonRamp, SmoothstepRamp>;

template <int D>
struct CurlFlowOptions {
  ExteriorBoundary<D> boundary = ExteriorBoundary<D>::closed_box();
  bool ramp_closed_walls = true; ///< exact no-penetration on closed walls (eq. 11.8, 12.12)
  bool ramp_open_walls = false;  ///< also ramp inflow / open walls to the linearly interpolated target
  double influence_radius = 0.0; ///< d0; 0 means one cell width h (the thesis's choice)
  Extrapolation extrapolation = Extrapolation::odd_reflection;
};

template <int D, int N, RampFunction Ramp = DefaultRamp<D>>
requires GridDimension<D> &&(N >= 1) class CurlFlow {
public:
  static constexpr int dimension = D;
  static constexpr int degree = N;
  static constexpr int components = binomial(D, D - 2);
  /// Ghost layers the stencils read beyond the walls (queries are clamped to the box).
  static constexpr int ghost_layers = (N + 1) / 2;
  using Jacobian = Eigen::Matrix<double, D, D>;
  using Potential = Eigen::Matrix<double, components, 1>;
  using ramp_type = Ramp;
  struct Sample {
    Vec<D> velocity;
    Jacobian jacobian;
  };

  /// Copies the potential into ghosted storage and extrapolates the ghost layers. Throws
  /// input_error for a non-finite sample or a box narrower than 2 d0 along a ramped axis.
  explicit CurlFlow(const PotentialField<D>& psi, CurlFlowOptions<D> options = {})
      : opt_(std::move(options)) {
    assign(psi);
  }
  /// Takes over the storage when it already has enough ghost layers.
  explicit CurlFlow(PotentialField<D>&& psi, CurlFlowOptions<D> options = {}) : opt_(std::move(options)) {
    if (psi[0].ghost() >= ghost_layers) {
      psi_ = std::move(psi);
      setup();
    } else {
      assign(psi);
    }
  }

  /// New potential samples on the same or another lattice (reuses the storage when it fits).
  void update(const PotentialField<D>& psi) { assign(psi); }

  [[nodiscard]] Vec<D> velocity(const Vec<D>& x) const;
  [[nodiscard]] Jacobian jacobian(const Vec<D>& x) const;
  [[nodiscard]] Sample sample(const Vec<D>& x) const;
  /// The (ramped) continuous potential psi'(x): the stream function in 2D, psi in 3D.
  [[nodiscard]] Potential potential(const Vec<D>& x) const;

  /// Value, gradient and Hessian of every component of psi'(x) (what the solid ramp of
  /// curlflow/solid_ramp.hpp composes with; Hessians are exactly symmetric).
  [[nodiscard]] PotentialJet<D> potential_jet(const Vec<D>& x) const;

  /// Value and full gradient (every axis) of every component of psi'(x), no Hessian: what the
  /// velocity of the solid ramp needs (cheaper than potential_jet).
  [[nodiscard]] PotentialJet<D> potential_gradient(const Vec<D>& x) const;

  /// True when x is closer than d0 to a ramped wall (the query then pays for the correction).
  [[nodiscard]] bool in_ramp_zone(const Vec<D>& x) const {
    const Lattice<D>& lat = psi_.lattice();
    for (int a = 0; a < D; ++a) {
      const double t = std::clamp((x[a] - lat.origin()[a]) / lat.h(), 0.0, double(lat.cells(a)));
      const int side = t <= lat.cells(a) - t ? 0 : 1;
      const double dist = std::min(t, lat.cells(a) - t) * lat.h();
      if (dist < d0_ && ramped_[a][side]) return true;
    }
    return false;
  }

  [[nodiscard]] const PotentialField<D>& samples() const { return psi_; }
  [[nodiscard]] const Lattice<D>& lattice() const { return psi_.lattice(); }
  [[nodiscard]] const CurlFlowOptions<D>& options() const { return opt_; }
  [[nodiscard]] double influence_radius() const { return d0_; }
  [[nodiscard]] bool ramped(int axis, int side) const { return ramped_[axis][side]; }

private:
  static constexpr int Cap = N + 1;
  using W = detail::cf::AxisW<Cap>;
  static constexpr auto sets = orientation_sets<D, D - 2>();

  struct Axes {
    std::array<W, D> node, stag;                     // degree N at nodes, N - 1 at edge centres, at x
    unsigned ramp = 0;                               // axes whose near wall ramps x
    std::array<W, D> node_w, stag_w;                 // the same at the wall coordinate (ramp axes)
    std::array<W, D> lin, box, lin_w, box_w;         // Whitney target weights at x / at the wall
    std::array<double, D> beta{}, dbeta{}, ddbeta{}; // 1 - alpha and its x-derivatives
  };
  struct Jet {
    double v = 0;
    std::array<double, D> g{};
    std::array<std::array<double, D>, D> H{};
  };

  template <int c>
  static constexpr IVec<D> kernel_degrees() {
    IVec<D> m{};
    for (int a = 0; a < D; ++a)
      m[a] = contains(sets[c], a) ? N - 1 : N;
    return m;
  }
  template <int c>
  static constexpr IVec<D> target_degrees() {
    IVec<D> m{};
    for (int a = 0; a < D; ++a)
      m[a] = contains(sets[c], a) ? 0 : 1;
    return m;
  }
  template <int Order>
  static constexpr IVec<D> full_orders() {
    IVec<D> r{};
    for (int a = 0; a < D; ++a)
      r[a] = Order + 1;
    return r;
  }
  /// Derivative orders 0..R_a - 1 per axis: along a component's own axes one order less is needed.
  template <int c, int Order>
  static constexpr IVec<D> orders() {
    IVec<D> r{};
    for (int a = 0; a < D; ++a)
      r[a] = std::max(1, Order + 1 - (contains(sets[c], a) ? 1 : 0));
    return r;
  }

  void assign(const PotentialField<D>& in);

  void setup();

  /// Every component's jet of psi'(x) to derivative order Order (1: gradient, 2: + Hessian).
  template <int Order>
  PotentialJet<D> jets(const Vec<D>& x) const {
    Axes ax;
    prepare<Order, true>(x, ax);
    PotentialJet<D> out;
    [&]<std::size_t... C>(std::index_sequence<C...>) {
      ((store_jet(out, static_cast<int>(C), component_jet<static_cast<int>(C), Order, true>(ax))), ...);
    }
    (std::make_index_sequence<components>{});
    return out;
  }

  static void store_jet(PotentialJet<D>& out, int c, const Jet& j) {
    out.value[c] = j.v;
    for (int b = 0; b < D; ++b) {
      out.gradient(c, b) = j.g[b];
      for (int e = 0; e < D; ++e)
        out.hessian[static_cast<std::size_t>(c)](b, e) = j.H[b][e];
    }
  }

  /// Full: every derivative up to Order along every axis (potential_jet); otherwise along a
  /// component's own axes one order less, all that the curl needs.
  template <int Order, bool Full = false>
  void prepare(const Vec<D>& x, Axes& ax) const {
    constexpr int StagOrder = Full ? Order : std::max(Order - 1, 0);
    const Lattice<D>& lat = psi_.lattice();
    const double ih = 1.0 / lat.h();
    ax.ramp = 0;
    std::array<double, D> tx;
    std::array<bool, D> top;
    for (int a = 0; a < D; ++a) {
      const double n = lat.cells(a);
      const double t = std::clamp((x[a] - lat.origin()[a]) * ih, 0.0, n); // grid coordinate
      tx[a] = t;
      top[a] = t >= n; // on the upper wall: one-sided spans from inside
      detail::cf::axis_weights<N, Order>(ax.node[a], t, top[a]);
      if constexpr (D == 3) detail::cf::axis_weights<N - 1, StagOrder>(ax.stag[a], t - 0.5, top[a]);
      // Ramp zone of the nearer wall: t < r0 (low) or t > n - r0 (high), r0 = d0 / h.
      const bool low = t <= n - t;
      if (low ? !(t < ramp_lo_[a]) : !(t > ramp_hi_[a])) continue;
      const int side = low ? 0 : 1;
      const double dist = (low ? t : n - t) * lat.h();
      ax.ramp |= 1u << a;
      const double tw = side == 0 ? 0.0 : n;
      const bool left = side == 1;
      detail::cf::axis_weights<N, Order>(ax.node_w[a], tw, left);
      if constexpr (D == 3) detail::cf::axis_weights<N - 1, StagOrder>(ax.stag_w[a], tw - 0.5, left);
      detail::cf::axis_weights<1, Order>(ax.lin_w[a], tw, left);
      detail::cf::axis_weights<0, Order>(ax.box_w[a], tw - 0.5, left);
      const double r = dist / d0_, dr = (side == 0 ? 1.0 : -1.0) / d0_; // d(r)/dx_a
      ax.beta[a] = 1.0 - Ramp::value(r);
      ax.dbeta[a] = -Ramp::derivative(r) * dr;
      ax.ddbeta[a] = -Ramp::second_derivative(r) * dr * dr;
    }
    if (ax.ramp)
      for (int a = 0; a < D; ++a) {
        detail::cf::axis_weights<1, Order>(ax.lin[a], tx[a], top[a]);
        detail::cf::axis_weights<0, Order>(ax.box[a], tx[a] - 0.5, top[a]);
      }
  }

  template <IVec<D> R, int Order, std::size_t S>
  static Jet jet_from(const std::array<double, S>& C, double ih) {
    Jet j;
    j.v = C[0];
    for (int b = 0; b < D; ++b)
      j.g[b] = R[b] >= 2 ? C[detail::cf::stride_of<D>(R, b)] * ih : 0.0;
    if constexpr (Order >= 2) {
      for (int b = 0; b < D; ++b) {
        const int sb = detail::cf::stride_of<D>(R, b);
        for (int c = b; c < D; ++c) {
          const int sc = detail::cf::stride_of<D>(R, c);
          double h2 = 0;
          if (b == c) {
            if (R[b] >= 3) h2 = C[2 * sb] * ih * ih;
          } else if (R[b] >= 2 && R[c] >= 2) {
            h2 = C[sb + sc] * ih * ih;
          }
          j.H[b][c] = j.H[c][b] = h2;
        }
      }
    }
    return j;
  }

  template <int c, int Order, bool Full = false>
  Jet component_jet(const Axes& ax) const {
    constexpr OrientationSet T = sets[c];
    constexpr IVec<D> M = kernel_degrees<c>(), R = Full ? full_orders<Order>() : orders<c, Order>(),
                      M1 = target_degrees<c>();
    using Con = detail::cf::Contraction<D, M, R, Cap>;
    using ConT = detail::cf::Contraction<D, M1, R, Cap>;
    const Field<D>& f = psi_[c];
    const double ih = 1.0 / psi_.lattice().h();
    std::array<const W*, D> w{};
    IVec<D> base{};
    for (int a = 0; a < D; ++a) {
      w[a] = contains(T, a) ? &ax.stag[a] : &ax.node[a];
      base[a] = w[a]->base;
    }
    assert(f.in_range(base));
    Jet out = jet_from<R, Order>(Con::run(f.data() + f.offset(base), stride_[c], w), ih);
    const unsigned walls = ax.ramp & ~T; // walls that ramp this (tangential) component
    if (walls == 0) return out;
    for (unsigned A = walls; A != 0; A = (A - 1) & walls) {
      std::array<const W*, D> wg{}, wt{};
      IVec<D> bg{}, bt{};
      for (int a = 0; a < D; ++a) {
        const bool at_wall = (A >> a) & 1u;
        const bool own = contains(T, a);
        wg[a] = own ? (at_wall ? &ax.stag_w[a] : &ax.stag[a]) : (at_wall ? &ax.node_w[a] : &ax.node[a]);
        wt[a] = own ? (at_wall ? &ax.box_w[a] : &ax.box[a]) : (at_wall ? &ax.lin_w[a] : &ax.lin[a]);
        bg[a] = wg[a]->base;
        bt[a] = wt[a]->base;
      }
      assert(f.in_range(bg) && f.in_range(bt));
      Jet g = jet_from<R, Order>(Con::run(f.data() + f.offset(bg), stride_[c], wg), ih);
      const Jet t = jet_from<R, Order>(ConT::run(f.data() + f.offset(bt), stride_[c], wt), ih);
      // g = (psi - psi_t)(cp_A(x)): constant along the axes in A.
      g.v -= t.v;
      for (int b = 0; b < D; ++b) {
        const bool bA = (A >> b) & 1u;
        g.g[b] = bA ? 0.0 : g.g[b] - t.g[b];
        if constexpr (Order >= 2)
          for (int e = 0; e < D; ++e)
            g.H[b][e] = (bA || ((A >> e) & 1u)) ? 0.0 : g.H[b][e] - t.H[b][e];
      }
      // beta_A = prod_{a in A} beta_a(x_a) and its derivatives.
      Jet be;
      be.v = 1.0;
      be.g.fill(0.0);
      if constexpr (Order >= 2)
        for (auto& row : be.H)
          row.fill(0.0);
      for (int a = 0; a < D; ++a)
        if ((A >> a) & 1u) be.v *= ax.beta[a];
      if constexpr (Order >= 1) {
        for (int b = 0; b < D; ++b) {
          if (!((A >> b) & 1u)) continue;
          double p = ax.dbeta[b];
          for (int a = 0; a < D; ++a)
            if (a != b && ((A >> a) & 1u)) p *= ax.beta[a];
          be.g[b] = p;
        }
      }
      if constexpr (Order >= 2) {
        for (int b = 0; b < D; ++b)
          for (int e = b; e < D; ++e) {
            if (!((A >> b) & 1u) || !((A >> e) & 1u)) continue;
            double p = b == e ? ax.ddbeta[b] : ax.dbeta[b] * ax.dbeta[e];
            for (int a = 0; a < D; ++a)
              if (a != b && a != e && ((A >> a) & 1u)) p *= ax.beta[a];
            be.H[b][e] = be.H[e][b] = p;
          }
      }
      const double sgn = (std::popcount(A) % 2) ? -1.0 : 1.0;
      out.v += sgn * be.v * g.v;
      if constexpr (Order >= 1)
        for (int b = 0; b < D; ++b)
          out.g[b] += sgn * (be.g[b] * g.v + be.v * g.g[b]);
      if constexpr (Order >= 2)
        for (int b = 0; b < D; ++b)
          for (int e = b; e < D; ++e) {
            const double hbe = be.H[b][e] * g.v + be.g[b] * g.g[e] + be.g[e] * g.g[b] + be.v * g.H[b][e];
            out.H[b][e] += sgn * hbe;
            if (e != b) out.H[e][b] = out.H[b][e];
          }
    }
    return out;
  }

  /// u_a = face_sign(a) sum_{b in F_a} s(b, F_a) d_b psi_{F_a \ b}: (b, component, coefficient).
  struct CurlTerm {
    int b = 0, comp = 0, coef = 0;
  };
  static constexpr auto curl_terms = [] {
    std::array<std::array<CurlTerm, D - 1>, D> t{};
    for (int a = 0; a < D; ++a) {
      const OrientationSet F = face_set<D>(a);
      int k = 0;
      for (int b = 0; b < D; ++b) {
        if (!contains(F, b)) continue;
        t[a][k++] = CurlTerm{b, component_index<D>(F & ~(1u << b)), face_sign(a) * coboundary_sign(F, b)};
      }
    }
    return t;
  }();

  template <int Order>
  void eval(const Vec<D>& x, Potential* p, Vec<D>* u, Jacobian* J) const {
    Axes ax;
    prepare<Order>(x, ax);
    std::array<Jet, components> jets;
    [&]<std::size_t... C>(std::index_sequence<C...>) {
      ((jets[C] = component_jet<static_cast<int>(C), Order>(ax)), ...);
    }
    (std::make_index_sequence<components>{});
    if (p)
      for (int c = 0; c < components; ++c)
        (*p)[c] = jets[c].v;
    if (u)
      for (int a = 0; a < D; ++a) {
        double s = 0;
        for (const auto& t : curl_terms[a])
          s += t.coef * jets[t.comp].g[t.b];
        (*u)[a] = s;
      }
    if (J)
      for (int a = 0; a < D; ++a)
        for (int e = 0; e < D; ++e) {
          double s = 0;
          for (const auto& t : curl_terms[a])
            s += t.coef * jets[t.comp].H[t.b][e];
          (*J)(a, e) = s;
        }
  }

  CurlFlowOptions<D> opt_;
  PotentialField<D> psi_;
  double d0_ = 0.0;
  std::array<std::array<bool, 2>, D> ramped_{};
  std::array<std::array<std::int64_t, D>, components> stride_{};
  std::array<double, D> ramp_lo_{}, ramp_hi_{};
};

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&(N >= 1) Vec<D> CurlFlow<D, N, Ramp>::velocity(const Vec<D>& x) const {
  Vec<D> u;
  eval<1>(x, nullptr, &u, nullptr);
  return u;
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&(N >= 1) auto CurlFlow<D, N, Ramp>::jacobian(const Vec<D>& x) const -> Jacobian {
  Jacobian J;
  eval<2>(x, nullptr, nullptr, &J);
  return J;
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&(N >= 1) auto CurlFlow<D, N, Ramp>::sample(const Vec<D>& x) const -> Sample {
  Sample s;
  eval<2>(x, nullptr, &s.velocity, &s.jacobian);
  return s;
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&(N >= 1) auto CurlFlow<D, N, Ramp>::potential(const Vec<D>& x) const
    -> Potential {
  Potential p;
  eval<0>(x, &p, nullptr, nullptr);
  return p;
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&
    (N >= 1) PotentialJet<D> CurlFlow<D, N, Ramp>::potential_jet(const Vec<D>& x) const {
  return jets<2>(x);
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&
    (N >= 1) PotentialJet<D> CurlFlow<D, N, Ramp>::potential_gradient(const Vec<D>& x) const {
  return jets<1>(x);
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&(N >= 1) void CurlFlow<D, N, Ramp>::assign(const PotentialField<D>& in) {
  const Lattice<D>& lat = in.lattice();
  if (in[0].ghost() >= ghost_layers) {
    psi_ = in;
  } else {
    if (!(psi_.lattice() == lat) || psi_[0].ghost() != ghost_layers)
      psi_ = PotentialField<D>(lat, ghost_layers);
    for (int c = 0; c < components; ++c) {
      auto& f = psi_[c];
      const auto& g = in[c];
      g.for_each([&](const IVec<D>& i) { f(i) = g(i); });
    }
  }
  setup();
}

template <int D, int N, RampFunction Ramp>
requires GridDimension<D> &&(N >= 1) void CurlFlow<D, N, Ramp>::setup() {
  const Lattice<D>& lat = psi_.lattice();
  for (int c = 0; c < components; ++c)
    psi_[c].for_each([&](const IVec<D>& i) {
      if (!std::isfinite(psi_[c](i)))
        raise<input_error>("CurlFlow: potential sample ", psi_[c](i), " of component ", c, " at ",
                           detail::cf::index_string<D>(i), " is not finite");
    });
  fill_ghost_layers(psi_, opt_.extrapolation);
  d0_ = opt_.influence_radius > 0 ? opt_.influence_radius : lat.h();
  if (!std::isfinite(d0_)) raise<input_error>("CurlFlow: influence radius ", d0_, " is not finite");
  for (int a = 0; a < D; ++a)
    for (int s = 0; s < 2; ++s) {
      const bool closed = opt_.boundary.closed(a, s);
      ramped_[a][s] = closed ? opt_.ramp_closed_walls : opt_.ramp_open_walls;
    }
  for (int a = 0; a < D; ++a)
    if ((ramped_[a][0] || ramped_[a][1]) && lat.cells(a) * lat.h() < 2 * d0_)
      raise<input_error>("CurlFlow: the box is ", lat.cells(a) * lat.h(), " wide along axis ", a,
                         ", less than twice the ramp influence radius ", d0_);
  for (int c = 0; c < components; ++c)
    for (int a = 0; a < D; ++a)
      stride_[c][a] = psi_[c].stride(a);
  // Ramp-zone thresholds in grid coordinates (-1 / n + 1: the wall is not ramped).
  for (int a = 0; a < D; ++a) {
    ramp_lo_[a] = ramped_[a][0] ? d0_ / lat.h() : -1.0;
    ramp_hi_[a] = ramped_[a][1] ? lat.cells(a) - d0_ / lat.h() : lat.cells(a) + 1.0;
  }
}

} // namespace anydim
