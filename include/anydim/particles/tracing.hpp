#pragma once
// Passive particle tracing through ANY steady VelocityField (thesis §9.4 "higher order Runge-Kutta
// schemes (RK2, RK3, RK4)", ch. 10: "we focus on advecting passive particles ... identical discrete
// velocity fields", §13.3: substepping so that "particles cannot move more than half of a grid cell
// width per substep").
//
//  * Explicit Runge-Kutta schemes from their Butcher tableaux: forward Euler (eq. 9.20), RK2
//    (midpoint), RK3 (Ralston's, and the SSP / Shu-Osher one), classical RK4.
//  * CFL substepping per particle: a substep is at most cfl * h / |u(x)| long; if the accepted RK
//    step still moved the particle farther than cfl * h (the speed grew along the path), the step is
//    retried with a proportionally shorter substep. At most max_substeps substeps per particle and
//    call: the last one takes whatever time is left (counted in TraceReport::capped).
//  * A ParticlePolicy runs after every substep: it may move the end point (clamp, push out of a
//    solid) and decides whether the particle goes on (active), stops where it is (frozen: the
//    thesis halts particles that hit solids "forever") or leaves the simulation (removed). Keep,
//    clamp-to-box and remove-outside-box are here; collision policies live beside them (particles/).
//  * Parallel over particles with anydim::parallel_for; deterministic (no shared state per particle).
#include <anydim/core/errors.hpp>
#include <anydim/core/parallel.hpp>
#include <anydim/core/velocity_field.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace anydim {

/// Per-particle state: traced, halted in place, or out of the simulation (awaiting compact()).
enum class ParticleState : std::uint8_t { active, frozen, removed };

/// Positions and states of passive particles (structure of arrays).
template <int D>
requires GridDimension<D>
struct ParticleSet {
  static constexpr int dimension = D;
  std::vector<Vec<D>> position;
  std::vector<ParticleState> state;

  ParticleSet() = default;
  explicit ParticleSet(std::vector<Vec<D>> x)
      : position(std::move(x)), state(position.size(), ParticleState::active) {}
  [[nodiscard]] std::size_t size() const { return position.size(); }
  void add(const Vec<D>& x, ParticleState s = ParticleState::active) {
    position.push_back(x);
    state.push_back(s);
  }
  [[nodiscard]] std::size_t count(ParticleState s) const {
    return static_cast<std::size_t>(std::count(state.begin(), state.end(), s));
  }
  /// Positions of every particle still in the simulation (active or frozen).
  [[nodiscard]] std::vector<Vec<D>> present() const {
    std::vector<Vec<D>> out;
    out.reserve(position.size());
    for (std::size_t i = 0; i < position.size(); ++i)
      if (state[i] != ParticleState::removed) out.push_back(position[i]);
    return out;
  }
  /// Erases removed particles (stable), applying the same erasure to per-particle attribute arrays of
  /// the same length. Returns the number erased. Throws input_error for a size mismatch.
  template <class... Attr>
  std::size_t compact(std::vector<Attr>&... attrs) {
    if (state.size() != position.size() || ((attrs.size() != position.size()) || ...))
      raise<input_error>("ParticleSet::compact: attribute arrays must have ", position.size(), " entries");
    std::size_t w = 0;
    for (std::size_t i = 0; i < position.size(); ++i) {
      if (state[i] == ParticleState::removed) continue;
      if (w != i) {
        position[w] = position[i];
        state[w] = state[i];
        ((attrs[w] = std::move(attrs[i])), ...);
      }
      ++w;
    }
    const std::size_t erased = position.size() - w;
    position.resize(w);
    state.resize(w);
    (attrs.resize(w), ...);
    return erased;
  }
};

/// Runs after every substep of a particle: `p.after_substep(from, to)` may change the end point `to`
/// and returns the particle's new state (active: keep tracing; frozen / removed: stop this particle).
template <class P, int D>
concept ParticlePolicy = requires(const P& p, const Vec<D>& from, Vec<D>& to) {
  { p.after_substep(from, to) } -> std::same_as<ParticleState>;
};

/// Particles outside the domain keep going (the field decides what they see there).
struct KeepOutside {
  template <int D>
  ParticleState after_substep(const Vec<D>&, Vec<D>&) const {
    return ParticleState::active;
  }
};

/// Particles are clamped into the box [lo, hi] (and keep going).
template <int D>
requires GridDimension<D>
struct ClampToBox {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Ones();
  ParticleState after_substep(const Vec<D>&, Vec<D>& to) const {
    to = to.cwiseMax(lo).cwiseMin(hi);
    return ParticleState::active;
  }
};

/// Particles that leave the box [lo, hi] are removed from the simulation.
template <int D>
requires GridDimension<D>
struct RemoveOutside {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Ones();
  ParticleState after_substep(const Vec<D>&, Vec<D>& to) const {
    for (int a = 0; a < D; ++a)
      if (!(to[a] >= lo[a] && to[a] <= hi[a])) return ParticleState::removed;
    return ParticleState::active;
  }
};

/// First then second: the second policy runs only while the first keeps the particle active.
template <class First, class Second>
struct PolicyChain {
  First first;
  Second second;
  template <int D>
  ParticleState after_substep(const Vec<D>& from, Vec<D>& to) const {
    const ParticleState s = first.after_substep(from, to);
    return s == ParticleState::active ? second.after_substep(from, to) : s;
  }
};

enum class RungeKutta {
  euler,       ///< forward Euler (eq. 9.20), order 1
  rk2,         ///< explicit midpoint, order 2
  rk3_ralston, ///< Ralston's third-order method (minimum error bound), order 3
  rk3_ssp,     ///< strong-stability-preserving RK3 (Shu-Osher), order 3
  rk4          ///< the classical fourth-order method
};

/// Butcher tableau of an explicit method: k_s = u(x + dt sum_{j<s} a_sj k_j), x' = x + dt sum b_s k_s.
struct ButcherTableau {
  int stages = 1;
  int order = 1;
  std::array<std::array<double, 4>, 4> a{};
  std::array<double, 4> b{};
};

constexpr ButcherTableau tableau(RungeKutta m) {
  ButcherTableau t;
  switch (m) {
  case RungeKutta::euler:
    t.stages = 1, t.order = 1, t.b = {1, 0, 0, 0};
    break;
  case RungeKutta::rk2:
    t.stages = 2, t.order = 2, t.a[1][0] = 0.5, t.b = {0, 1, 0, 0};
    break;
  case RungeKutta::rk3_ralston:
    t.stages = 3, t.order = 3, t.a[1][0] = 0.5, t.a[2][1] = 0.75, t.b = {2.0 / 9, 1.0 / 3, 4.0 / 9, 0};
    break;
  case RungeKutta::rk3_ssp:
    t.stages = 3, t.order = 3, t.a[1][0] = 1.0, t.a[2][0] = 0.25, t.a[2][1] = 0.25;
    t.b = {1.0 / 6, 1.0 / 6, 2.0 / 3, 0};
    break;
  case RungeKutta::rk4:
    t.stages = 4, t.order = 4, t.a[1][0] = 0.5, t.a[2][1] = 0.5, t.a[3][2] = 1.0;
    t.b = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
    break;
  }
  return t;
}

/// One explicit RK step of length dt from x, given the first stage k1 = u(x).
template <VelocityField F>
Vec<F::dimension> rk_step(const F& u, const Vec<F::dimension>& x, double dt, const ButcherTableau& t,
                          const Vec<F::dimension>& k1) {
  constexpr int D = F::dimension;
  std::array<Vec<D>, 4> k;
  k[0] = k1;
  for (int s = 1; s < t.stages; ++s) {
    Vec<D> y = x;
    for (int j = 0; j < s; ++j)
      if (t.a[s][j] != 0.0) y += dt * t.a[s][j] * k[j];
    k[s] = u.velocity(y);
  }
  Vec<D> out = x;
  for (int s = 0; s < t.stages; ++s)
    if (t.b[s] != 0.0) out += dt * t.b[s] * k[s];
  return out;
}
template <VelocityField F>
Vec<F::dimension> rk_step(const F& u, const Vec<F::dimension>& x, double dt, RungeKutta m) {
  return rk_step(u, x, dt, tableau(m), Vec<F::dimension>(u.velocity(x)));
}

struct TraceOptions {
  RungeKutta scheme = RungeKutta::rk3_ssp;
  double cell_width = 0.0; ///< h; required (> 0) when substepping is on
  double cfl = 0.5;      ///< max displacement per substep in cells (thesis: 1/2); <= 0 or inf: no substepping
  int max_substeps = 64; ///< per particle and call (>= 1)
  std::int64_t grain = 256; ///< parallel_for grain (particles per task)
};

struct TraceReport {
  std::int64_t traced = 0;       ///< particles that were active at the start
  std::int64_t substeps = 0;     ///< accepted substeps, all particles
  int max_substeps = 0;          ///< the most substeps one particle took
  std::int64_t retries = 0;      ///< substeps redone shorter because the displacement exceeded cfl h
  std::int64_t capped = 0;       ///< particles whose last substep was lengthened by the max_substeps cap
  std::int64_t stopped = 0;      ///< particles the policy froze or removed in this call
  double max_displacement = 0.0; ///< largest |x_end - x_start| of one substep (physical units)
};

/// Result of tracing one particle.
template <int D>
struct ParticleTrace {
  Vec<D> x;
  ParticleState state = ParticleState::active;
  int substeps = 0;
  int retries = 0;
  bool capped = false;
  double max_displacement = 0.0;
};

namespace detail {
inline bool substepping(const TraceOptions& o) {
  return o.cfl > 0.0 && std::isfinite(o.cfl);
}
inline void check_trace_options(const TraceOptions& o, double dt) {
  require_finite(dt, "trace: time step dt");
  if (o.max_substeps < 1) raise<input_error>("trace: max_substeps = ", o.max_substeps, " (need >= 1)");
  if (substepping(o) && !(o.cell_width > 0.0 && std::isfinite(o.cell_width)))
    raise<input_error>("trace: substepping (cfl = ", o.cfl, ") needs a positive cell_width, got ",
                       o.cell_width);
}
} // namespace detail

/// Traces one particle for time dt (negative dt traces backwards) with CFL substepping and the
/// policy after every substep. Throws step_error if the field returns a non-finite velocity.
template <VelocityField F, class Policy = KeepOutside>
requires ParticlePolicy<Policy, F::dimension> ParticleTrace<F::dimension>
trace_particle(const F& u, const Vec<F::dimension>& x0, double dt, const TraceOptions& o,
               const Policy& policy = {}) {
  constexpr int D = F::dimension;
  const ButcherTableau tab = tableau(o.scheme);
  const bool limit = detail::substepping(o);
  const double reach = limit ? o.cfl * o.cell_width : std::numeric_limits<double>::infinity();
  const double sign = dt < 0 ? -1.0 : 1.0;
  double remaining = std::abs(dt);
  ParticleTrace<D> r{x0};
  while (remaining > 0.0) {
    const Vec<D> k1 = u.velocity(r.x);
    const double speed = k1.norm();
    if (!std::isfinite(speed)) raise<step_error>("trace: non-finite velocity at x = (", r.x.transpose(), ")");
    const bool last = r.substeps + 1 >= o.max_substeps;
    double tau = remaining;
    if (limit && !last && speed * tau > reach) tau = reach / speed;
    if (remaining - tau <= 1e-10 * tau) tau = remaining; // no round-off sliver of a substep
    Vec<D> xn = rk_step(u, r.x, sign * tau, tab, k1);
    double disp = (xn - r.x).norm();
    const double tolerated = reach * (1 + 1e-10); // (x + tau u) - x is not tau u in floating point
    for (int retry = 0; limit && !last && disp > tolerated && retry < 8; ++retry) {
      tau = std::min(tau, remaining) * 0.9 * reach / disp;
      xn = rk_step(u, r.x, sign * tau, tab, k1);
      disp = (xn - r.x).norm();
      ++r.retries;
    }
    if (!std::isfinite(disp))
      raise<step_error>("trace: non-finite position after a substep from (", r.x.transpose(), ")");
    if (last && limit && disp > tolerated) r.capped = true;
    r.max_displacement = std::max(r.max_displacement, disp);
    const Vec<D> from = r.x;
    r.x = xn;
    r.state = policy.after_substep(from, r.x);
    ++r.substeps;
    remaining = tau >= remaining ? 0.0 : remaining - tau;
    if (r.state != ParticleState::active) break;
  }
  return r;
}

/// Traces every active particle of the set for time dt, in parallel. Frozen and removed particles
/// are not touched. Throws input_error for bad options, step_error for a non-finite velocity.
template <VelocityField F, class Policy = KeepOutside>
requires ParticlePolicy<Policy, F::dimension> TraceReport trace(const F& u, ParticleSet<F::dimension>& p,
                                                                double dt, const TraceOptions& o,
                                                                const Policy& policy = {}) {
  detail::check_trace_options(o, dt);
  if (p.state.size() != p.position.size())
    raise<input_error>("trace: ParticleSet has ", p.position.size(), " positions but ", p.state.size(),
                       " states");
  const auto n = static_cast<std::int64_t>(p.size());
  struct Stat {
    int substeps = 0, retries = 0;
    bool capped = false, traced = false, stopped = false;
    double disp = 0.0;
  };
  std::vector<Stat> stat(static_cast<std::size_t>(n));
  parallel_for(
      0, n,
      [&](std::int64_t i) {
        const auto k = static_cast<std::size_t>(i);
        if (p.state[k] != ParticleState::active) return;
        const auto r = trace_particle(u, p.position[k], dt, o, policy);
        p.position[k] = r.x;
        p.state[k] = r.state;
        stat[k] =
            Stat{r.substeps, r.retries, r.capped, true, r.state != ParticleState::active, r.max_displacement};
      },
      o.grain);
  TraceReport rep;
  for (const Stat& s : stat) {
    rep.traced += s.traced;
    rep.substeps += s.substeps;
    rep.max_substeps = std::max(rep.max_substeps, s.substeps);
    rep.retries += s.retries;
    rep.capped += s.capped;
    rep.stopped += s.stopped;
    rep.max_displacement = std::max(rep.max_displacement, s.disp);
  }
  return rep;
}

} // namespace anydim
