// Particles-module concepts: trace policies and solid predicates (compiling this file is the test).
#include <anydim/particles.hpp>

namespace particles_concepts {
using namespace anydim;

static_assert(ParticlePolicy<KeepOutside, 2> && ParticlePolicy<KeepOutside, 3>);
static_assert(ParticlePolicy<ClampToBox<2>, 2> && ParticlePolicy<RemoveOutside<3>, 3>);
static_assert(ParticlePolicy<PolicyChain<ClampToBox<3>, RemoveOutside<3>>, 3>);
struct BoolPolicy { // returns bool instead of a state
  bool after_substep(const Vec2&, Vec2&) const { return true; }
};
struct MutatingPolicy { // non-const after_substep: trace holds its policy by const reference
  ParticleState after_substep(const Vec2&, Vec2&) { return ParticleState::active; }
};
static_assert(!ParticlePolicy<BoolPolicy, 2> && !ParticlePolicy<MutatingPolicy, 2>);
static_assert(!ParticlePolicy<ClampToBox<2>, 3>, "a 2D box policy is not a 3D policy");

static_assert(SolidPredicate<NoSolid, 2> && SolidPredicate<NoSolid, 3>);
struct Sphere3 {
  bool operator()(const Vec3& x) const { return x.norm() < 1; }
};
struct NoCall {};
struct ScalarArgument { // takes a coordinate, not a point
  bool operator()(double x) const { return x < 0; }
};
static_assert(SolidPredicate<Sphere3, 3> && !SolidPredicate<NoCall, 2> && !SolidPredicate<ScalarArgument, 2>);

// Tracing is generic over any VelocityField; seeding and metrics over D.
struct Swirl {
  static constexpr int dimension = 2;
  Vec2 velocity(const Vec2& x) const { return Vec2(-x[1], x[0]); }
};
template <class F>
concept traceable = requires(const F& f, ParticleSet<2>& p) {
  trace(f, p, 0.1, TraceOptions{});
};
struct NotAField {};
static_assert(traceable<Swirl> && !traceable<NotAField>);
static_assert(tableau(RungeKutta::rk4).order == 4 && tableau(RungeKutta::rk3_ssp).stages == 3);
} // namespace particles_concepts
