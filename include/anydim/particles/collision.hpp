#pragma once
// Particle-solid collisions and the smoke solver's particle advection stage (thesis §13, §13.3),
// one code path over D, through ANY VelocityField (direct interpolant or Curl-Flow):
//
//  * CFL substepping as in particles/tracing.hpp: a substep moves a particle at most cfl * h
//    (the thesis: half a cell), with the same RK schemes (rk_step, tableau).
//  * A collision is a substep that ends inside the solid (phi <= 0; optionally also intermediate
//    points of the segment, CollisionOptions::sample_spacing); the hit point on the segment is
//    located by bisection on phi.
//  * Policies:
//      halt          -- the particle stops at the hit point forever (§13, §13.3 smoke plumes);
//      push_out      -- the end point is projected back to the surface plus a small margin and the
//                       particle continues ("the penetrated particles are often pushed back to the
//                       surface", §9.2.1);
//      extra_substep -- §13.3: push the particle back from the hit point by 10 % of the distance it
//                       moved, complete one new partial substep from there for the remaining time;
//                       if it collides again it halts at the new hit point.
//    A counter per event (collisions, halts, push-outs, extra substeps, second collisions).
//  * Exterior walls: a particle that leaves the box through a wall that is not closed (open or
//    inflow/outflow) is removed and counted; through a closed wall it is clamped back (counted).
//  * "If the particle lies inside the obstacle after a (sub)step, it is frozen in place" (§13.3):
//    every policy ends inside-solid cases in `frozen` or back outside.
// Halt and push-out are also ParticlePolicy models (SolidHalt, SolidPushOut) for trace().
#include <anydim/curlflow/boundary.hpp>
#include <anydim/grid/lattice.hpp>
#include <anydim/grid/level_set_concepts.hpp>
#include <anydim/particles/tracing.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace anydim {

enum class CollisionPolicy { halt, push_out, extra_substep };

inline const char* to_string(CollisionPolicy p) {
  switch (p) {
  case CollisionPolicy::halt:
    return "halt";
  case CollisionPolicy::push_out:
    return "push_out";
  case CollisionPolicy::extra_substep:
    return "extra_substep";
  }
  return "?";
}

struct CollisionOptions {
  CollisionPolicy policy = CollisionPolicy::halt;
  double push_back = 0.1; ///< extra_substep: fraction of the substep's displacement to back off (§13.3)
  double surface_margin = 1e-3; ///< push_out: distance outside the surface, in cells
  /// 0: a substep collides when it ends inside the solid (§13.3). > 0: also test points of the
  /// straight segment this far apart (in cells) -- catches solids thinner than a substep, but the
  /// chord of a curved path near a curved wall then reports false hits.
  double sample_spacing = 0.0;
  int bisection_steps = 40; ///< hit-point bisection on phi
};

/// Event counts of the particle stage (summed over particles and calls).
struct CollisionCounters {
  std::int64_t collisions = 0;        ///< substeps that entered the solid (first hits)
  std::int64_t halted = 0;            ///< particles frozen at a solid
  std::int64_t pushed_out = 0;        ///< push_out corrections
  std::int64_t extra_substeps = 0;    ///< §13.3 extra substeps taken
  std::int64_t second_collisions = 0; ///< extra substeps that collided again (then halted)
  std::int64_t removed_at_walls = 0;  ///< particles that left through an open / inflow wall
  std::int64_t clamped_at_walls = 0;  ///< particles clamped back through a closed wall (once per call)
  CollisionCounters& operator+=(const CollisionCounters& o) {
    collisions += o.collisions, halted += o.halted, pushed_out += o.pushed_out;
    extra_substeps += o.extra_substeps, second_collisions += o.second_collisions;
    removed_at_walls += o.removed_at_walls, clamped_at_walls += o.clamped_at_walls;
    return *this;
  }
};

/// Segment queries against a SignedDistance solid (phi < 0 inside).
template <SignedDistance S>
class SolidSegment {
public:
  static constexpr int dimension = S::dimension;
  using Point = Vec<dimension>;

  SolidSegment(const S& solid, double cell_width, const CollisionOptions& o = {})
      : s_(&solid), h_(cell_width), opt_(o) {
    if (!(cell_width > 0.0) || !std::isfinite(cell_width))
      raise<input_error>("SolidSegment: cell width ", cell_width, " is not positive");
  }
  [[nodiscard]] bool inside(const Point& x) const { return s_->distance(x) <= 0.0; }
  /// A substep from -> to collides when it ends inside the solid (phi(to) <= 0; with
  /// sample_spacing > 0 also when an intermediate point of the segment is inside). Returns the
  /// parameter s in (0, 1] of a crossing on the segment (bisection between the last outside and
  /// the first inside sample), or a negative value when there is no collision.
  [[nodiscard]] double first_hit(const Point& from, const Point& to) const {
    int n = 1;
    if (opt_.sample_spacing > 0.0) {
      const double len = (to - from).norm();
      n = std::max(1, static_cast<int>(std::ceil(len / (opt_.sample_spacing * h_))));
    }
    double prev = 0.0;
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      if (inside(Point(from + t * (to - from)))) {
        double lo = prev, hi = t; // outside at lo, inside at hi
        for (int b = 0; b < opt_.bisection_steps; ++b) {
          const double m = 0.5 * (lo + hi);
          (inside(Point(from + m * (to - from))) ? hi : lo) = m;
        }
        return hi; // on or just inside the surface
      }
      prev = t;
    }
    return -1.0;
  }
  /// The point on the segment just before the hit (outside by bisection precision).
  [[nodiscard]] Point hit_point(const Point& from, const Point& to, double s) const {
    // back off by one bisection interval so the point is outside
    const double eps = std::ldexp(1.0, -opt_.bisection_steps);
    return from + std::max(0.0, s - eps) * (to - from);
  }
  /// Moves x (inside or near the solid) out to the surface plus margin * h: Newton steps along the
  /// finite-difference normal of the distance. Returns false when it could not get out.
  bool push_out(Point& x) const {
    const double target = opt_.surface_margin * h_;
    for (int it = 0; it < 8; ++it) {
      const double d = s_->distance(x);
      if (d > 0.5 * target) return true;
      Point g;
      for (int a = 0; a < dimension; ++a) {
        Point e = Point::Zero();
        e[a] = 0.25 * h_;
        g[a] = (s_->distance(Point(x + e)) - s_->distance(Point(x - e))) / (0.5 * h_);
      }
      const double gn = g.norm();
      if (!(gn > 1e-12)) return false;
      x += (target - d) / gn * (g / gn);
    }
    return s_->distance(x) > 0.0;
  }
  [[nodiscard]] const S& solid() const { return *s_; }
  [[nodiscard]] double cell_width() const { return h_; }

private:
  const S* s_;
  double h_;
  CollisionOptions opt_;
};

/// ParticlePolicy: a substep that enters the solid ends at the hit point, and the particle halts.
template <SignedDistance S>
struct SolidHalt {
  SolidSegment<S> segment;
  std::atomic<std::int64_t>* hits = nullptr; ///< optional counter
  ParticleState after_substep(const Vec<S::dimension>& from, Vec<S::dimension>& to) const {
    const double s = segment.first_hit(from, to);
    if (s < 0.0) return ParticleState::active;
    to = segment.hit_point(from, to, s);
    if (hits) hits->fetch_add(1, std::memory_order_relaxed);
    return ParticleState::frozen;
  }
};

/// ParticlePolicy: a substep that ends inside the solid is pushed back out to the surface.
template <SignedDistance S>
struct SolidPushOut {
  SolidSegment<S> segment;
  std::atomic<std::int64_t>* hits = nullptr;
  ParticleState after_substep(const Vec<S::dimension>& from, Vec<S::dimension>& to) const {
    if (segment.first_hit(from, to) < 0.0) return ParticleState::active;
    if (hits) hits->fetch_add(1, std::memory_order_relaxed);
    if (!segment.push_out(to)) return ParticleState::frozen;
    return ParticleState::active;
  }
};

/// What advance_particles() did.
struct ParticleStageReport {
  std::int64_t traced = 0;
  std::int64_t substeps = 0;
  int max_substeps = 0;
  double max_displacement = 0.0;
  CollisionCounters counters;
};

/// Box walls for the particle stage: leaving through a wall that is not closed removes the particle.
template <int D>
struct ParticleDomain {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Ones();
  ExteriorBoundary<D> walls = ExteriorBoundary<D>::closed_box();
  static ParticleDomain of(const Lattice<D>& lat, const ExteriorBoundary<D>& w) {
    return {lat.origin(), lat.upper(), w};
  }
  /// Applies the wall rule to x: false when the particle leaves (removed); sets clamped when it
  /// was pushed back through a closed wall.
  bool apply(Vec<D>& x, CollisionCounters& c, bool& clamped) const {
    for (int a = 0; a < D; ++a) {
      for (int side = 0; side < 2; ++side) {
        const bool out = side == 0 ? !(x[a] >= lo[a]) : !(x[a] <= hi[a]);
        if (!out) continue;
        if (!walls.closed(a, side)) {
          ++c.removed_at_walls;
          return false;
        }
        x[a] = side == 0 ? lo[a] : hi[a];
        clamped = true;
      }
    }
    return true;
  }
};

namespace detail {
/// Struct-free "no solid" for advance_particles.
template <int D>
struct EmptySolid {
  static constexpr int dimension = D;
  double distance(const Vec<D>&) const { return std::numeric_limits<double>::infinity(); }
};
} // namespace detail

/// Advances every active particle for time dt through u with CFL substepping, the collision policy
/// against `solid` (nullptr: no solid) and the wall rule. Frozen / removed particles are untouched.
/// Throws input_error for bad options and step_error for a non-finite velocity or position.
template <VelocityField F, SignedDistance S>
requires(S::dimension == F::dimension) ParticleStageReport
    advance_particles(const F& u, ParticleSet<F::dimension>& p, double dt, const TraceOptions& trace_opt,
                      const ParticleDomain<F::dimension>& domain, const S* solid,
                      const CollisionOptions& opt = {}) {
  constexpr int D = F::dimension;
  detail::check_trace_options(trace_opt, dt);
  if (p.state.size() != p.position.size())
    raise<input_error>("advance_particles: ParticleSet has ", p.position.size(), " positions but ",
                       p.state.size(), " states");
  if (!(opt.push_back >= 0.0 && opt.push_back < 1.0))
    raise<input_error>("advance_particles: push_back = ", opt.push_back, " (need 0 <= push_back < 1)");
  const ButcherTableau tab = tableau(trace_opt.scheme);
  const bool limit = detail::substepping(trace_opt);
  const double h = trace_opt.cell_width > 0.0 ? trace_opt.cell_width : 1.0;
  const double reach = limit ? trace_opt.cfl * h : std::numeric_limits<double>::infinity();
  const std::optional<SolidSegment<S>> seg =
      solid ? std::optional<SolidSegment<S>>(SolidSegment<S>(*solid, h, opt)) : std::nullopt;

  struct Stat {
    int substeps = 0;
    bool traced = false;
    double disp = 0.0;
    CollisionCounters c;
  };
  const auto n = static_cast<std::int64_t>(p.size());
  std::vector<Stat> stat(static_cast<std::size_t>(n));
  auto step = [&](const Vec<D>& x, double tau) {
    const Vec<D> k1 = u.velocity(x);
    if (!std::isfinite(k1.norm()))
      raise<step_error>("advance_particles: non-finite velocity at x = (", x.transpose(), ")");
    return rk_step(u, x, tau, tab, k1);
  };
  parallel_for(
      0, n,
      [&](std::int64_t i) {
        const auto k = static_cast<std::size_t>(i);
        if (p.state[k] != ParticleState::active) return;
        Stat& st = stat[k];
        st.traced = true;
        Vec<D> x = p.position[k];
        ParticleState state = ParticleState::active;
        if (seg && seg->inside(x)) { // inside the obstacle before the step: frozen in place (§13.3)
          p.state[k] = ParticleState::frozen;
          ++st.c.halted;
          return;
        }
        double remaining = dt;
        bool clamped = false;
        while (remaining > 0.0 && state == ParticleState::active) {
          const Vec<D> k1 = u.velocity(x);
          const double speed = k1.norm();
          if (!std::isfinite(speed))
            raise<step_error>("advance_particles: non-finite velocity at x = (", x.transpose(), ")");
          const bool last = st.substeps + 1 >= trace_opt.max_substeps;
          double tau = remaining;
          if (limit && !last && speed * tau > reach) tau = reach / speed;
          Vec<D> xn = rk_step(u, x, tau, tab, k1);
          double disp = (xn - x).norm();
          for (int retry = 0; limit && !last && disp > reach && retry < 8; ++retry) {
            tau *= 0.9 * reach / disp;
            xn = rk_step(u, x, tau, tab, k1);
            disp = (xn - x).norm();
          }
          if (!std::isfinite(disp))
            raise<step_error>("advance_particles: non-finite position after a substep");
          st.disp = std::max(st.disp, disp);
          ++st.substeps;
          remaining = tau >= remaining ? 0.0 : remaining - tau;
          const double s = seg ? seg->first_hit(x, xn) : -1.0;
          if (s < 0.0) {
            x = xn;
          } else {
            ++st.c.collisions;
            switch (opt.policy) {
            case CollisionPolicy::halt:
              x = seg->hit_point(x, xn, s);
              state = ParticleState::frozen;
              ++st.c.halted;
              break;
            case CollisionPolicy::push_out: {
              Vec<D> xo = xn;
              ++st.c.pushed_out;
              if (seg->push_out(xo)) {
                x = xo;
              } else { // no way out (e.g. a flat spot of phi): halt at the hit point
                x = seg->hit_point(x, xn, s);
                state = ParticleState::frozen;
                ++st.c.halted;
              }
              break;
            }
            case CollisionPolicy::extra_substep: {
              // §13.3: back off 10 % of the distance moved from the hit point, finish the substep's
              // remaining time (1 - s) tau once; a second collision halts the particle there.
              const Vec<D> hit = seg->hit_point(x, xn, s);
              Vec<D> xb = hit - opt.push_back * (xn - x);
              if (seg->inside(xb)) xb = x; // cannot back off into the solid: restart from the start
              ++st.c.extra_substeps;
              const Vec<D> xe = step(xb, (1.0 - s) * tau);
              const double s2 = seg->first_hit(xb, xe);
              if (s2 < 0.0) {
                x = xe;
              } else {
                ++st.c.second_collisions;
                x = seg->hit_point(xb, xe, s2);
                state = ParticleState::frozen;
                ++st.c.halted;
              }
              break;
            }
            }
          }
          if (!domain.apply(x, st.c, clamped)) state = ParticleState::removed;
        }
        if (clamped) ++st.c.clamped_at_walls;
        p.position[k] = x;
        p.state[k] = state;
      },
      trace_opt.grain);
  ParticleStageReport rep;
  for (const Stat& s : stat) {
    rep.traced += s.traced;
    rep.substeps += s.substeps;
    rep.max_substeps = std::max(rep.max_substeps, s.substeps);
    rep.max_displacement = std::max(rep.max_displacement, s.disp);
    rep.counters += s.c;
  }
  return rep;
}

/// Without a solid.
template <VelocityField F>
ParticleStageReport advance_particles(const F& u, ParticleSet<F::dimension>& p, double dt,
                                      const TraceOptions& trace_opt,
                                      const ParticleDomain<F::dimension>& domain) {
  return advance_particles(u, p, dt, trace_opt, domain,
                           static_cast<const detail::EmptySolid<F::dimension>*>(nullptr));
}

} // namespace anydim
