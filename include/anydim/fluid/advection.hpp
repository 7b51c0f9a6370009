#pragma once
// Semi-Lagrangian advection of MAC velocities and cell-centred scalars (thesis §9.4, eq. 9.19-9.20;
// ch. 10: "semi-Lagrangian backtracing with multilinear interpolation and third order Runge-Kutta"),
// with MacCormack (Selle et al. 2008; §13.3: the Houdini default) as an option, one code path over
// D and over the orientation set of the advected field (faces or cells).
//
//  * Backtrace: Ralston's RK3 through any VelocityField for the time -dt,
//      k1 = u(x), k2 = u(x - dt/2 k1), k3 = u(x - 3dt/4 k2), x_D = x - dt (2 k1 + 3 k2 + 4 k3) / 9.
//  * Interpolation: multilinear, clamped (constant beyond the outermost samples).
//  * MacCormack: q^ = SL(q, dt), q~ = SL(q^, -dt), q_new = q^ + (q - q~) / 2, clamped to the min/max
//    of the 2^D samples the forward interpolation at x_D used (no new extrema).
#include <anydim/baseline/mac_multilinear.hpp>
#include <anydim/core/velocity_field.hpp>
#include <anydim/grid/exterior_derivative.hpp>
#include <anydim/grid/level_set.hpp>
#include <anydim/grid/mac.hpp>

#include <algorithm>
#include <limits>

namespace anydim {

enum class AdvectionScheme { semi_lagrangian, maccormack };

inline const char* to_string(AdvectionScheme s) {
  return s == AdvectionScheme::semi_lagrangian ? "semi_lagrangian" : "maccormack";
}

/// Departure point of x after time dt (negative dt traces forward): Ralston's RK3 (3rd order).
template <VelocityField F>
Vec<F::dimension> backtrace_rk3(const F& u, const Vec<F::dimension>& x, double dt) {
  using V = Vec<F::dimension>;
  const V k1 = u.velocity(x);
  const V k2 = u.velocity(V(x - 0.5 * dt * k1));
  const V k3 = u.velocity(V(x - 0.75 * dt * k2));
  return x - dt * (2.0 * k1 + 3.0 * k2 + 4.0 * k3) / 9.0;
}

namespace detail {
template <int D>
using Multilinear = TensorStencil<D, uniform_degrees<D>(1)>;

/// Multilinear value of f at x (clamped) and the min / max of the samples it read.
template <int D>
void sample_with_bounds(const Field<D>& f, const Vec<D>& x, double& value, double& lo, double& hi) {
  using S = Multilinear<D>;
  const auto ax = S::template prepare_clamped<0>(f, x);
  value = S::template evaluate_prepared<0>(f, ax).value;
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (unsigned c = 0; c < (1u << D); ++c) {
    IVec<D> j{};
    for (int a = 0; a < D; ++a)
      j[a] = std::min(ax[a].base + static_cast<int>((c >> a) & 1u), f.extent(a) + f.ghost() - 1);
    const double v = f(j);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}
} // namespace detail

/// out(x_i) = q(backtrace(x_i)) for every interior sample x_i of out (same layout as q).
/// Throws input_error when q and out differ in layout or dt is not finite.
template <int D, VelocityField F>
requires(F::dimension == D) void advect_field(const Field<D>& q, Field<D>& out, const F& u, double dt,
                                              AdvectionScheme scheme = AdvectionScheme::semi_lagrangian) {
  require_finite(dt, "advect_field: dt");
  if (!q.same_layout(out) || !(q.lattice() == out.lattice()))
    raise<input_error>("advect_field: source and destination fields differ in layout");
  using S = detail::Multilinear<D>;
  if (scheme == AdvectionScheme::semi_lagrangian) {
    parallel_for_each_index<D>(out.extents(), [&](const IVec<D>& i) {
      out(i) = S::template evaluate_clamped<0>(q, backtrace_rk3(u, out.center(i), dt)).value;
    });
    return;
  }
  // MacCormack: forward, backward, correction, clamp.
  Field<D> fwd = out, lo = out, hi = out;
  parallel_for_each_index<D>(out.extents(), [&](const IVec<D>& i) {
    double v, l, h;
    detail::sample_with_bounds<D>(q, backtrace_rk3(u, out.center(i), dt), v, l, h);
    fwd(i) = v;
    lo(i) = l;
    hi(i) = h;
  });
  parallel_for_each_index<D>(out.extents(), [&](const IVec<D>& i) {
    const double back = S::template evaluate_clamped<0>(fwd, backtrace_rk3(u, out.center(i), -dt)).value;
    out(i) = std::clamp(fwd(i) + 0.5 * (q(i) - back), lo(i), hi(i));
  });
}

/// Advects every component of the face velocity by itself (the field before the step, through the
/// staggered multilinear interpolant). u is replaced by the advected field.
template <int D>
void advect_velocity(FaceField<D>& u, double dt, AdvectionScheme scheme = AdvectionScheme::semi_lagrangian) {
  const FaceField<D> old = u;
  const MacMultilinear<D> v(old);
  for (int c = 0; c < FaceField<D>::components; ++c)
    advect_field<D>(old[c], u[c], v, dt, scheme);
}

/// Advects a cell-centred scalar (density, temperature) through a velocity field.
template <int D, VelocityField F>
requires(F::dimension == D) void advect_scalar(CellField<D>& q, const F& u, double dt,
                                               AdvectionScheme scheme = AdvectionScheme::semi_lagrangian) {
  const Field<D> old = q[0];
  advect_field<D>(old, q[0], u, dt, scheme);
}

} // namespace anydim
