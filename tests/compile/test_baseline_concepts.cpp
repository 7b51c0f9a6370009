// Baseline-module concepts: ramps, potentials and distances (compiling this file is the test).
#include <anydim/baseline/curl_noise_ramp.hpp>
#include <anydim/baseline/monotone_cubic.hpp>

namespace baseline_concepts {
using namespace anydim;

// Ramps
static_assert(RampFunction<BridsonRamp> && RampFunction<SmoothstepRamp>);
struct RampWithoutSecondDerivative {
  static double value(double r) { return r; }
  static double derivative(double) { return 1; }
};
struct RampAsMembers { // non-static: the policy is used as a type
  double value(double r) const { return r; }
  double derivative(double) const { return 1; }
  double second_derivative(double) const { return 0; }
};
static_assert(!RampFunction<RampWithoutSecondDerivative> && !RampFunction<RampAsMembers> &&
              !RampFunction<int>);

// Potentials and distances
static_assert(potential_components<2> == 1 && potential_components<3> == 3);
static_assert(PotentialFunction<AffinePotential<2>> && PotentialFunction<AffinePotential<3>>);
static_assert(PotentialFunction<SampledPotential<2, 3>> && PotentialFunction<SampledPotential<3, 2>>);
static_assert(DistanceFunction<BoxDistance<2>> && DistanceFunction<BoxDistance<3>>);
struct ScalarPotential { // returns a bare value: no derivatives
  static constexpr int dimension = 2;
  double potential(const Vec2&) const { return 0; }
};
struct WrongComponents { // a 3D potential with one component
  static constexpr int dimension = 3;
  Jet<3, 1> potential(const Vec3&) const { return {}; }
};
struct BareDistance {
  static constexpr int dimension = 3;
  double distance(const Vec3& x) const { return x[0]; }
};
static_assert(!PotentialFunction<ScalarPotential> && !PotentialFunction<WrongComponents>);
static_assert(!DistanceFunction<BareDistance> && !DistanceFunction<AffinePotential<2>>);
static_assert(!PotentialFunction<BoxDistance<2>>);

// Velocity fields built from them
using Mult2 = decltype(multiplicative_ramp(AffinePotential<2>{}, BoxDistance<2>{}, 0.1));
using Corr3 =
    decltype(target_corrected_ramp(AffinePotential<3>{}, BoxDistance<3>{}, AffinePotential<3>{}, 0.1));
static_assert(VelocityFieldWithJacobian<Mult2> && VelocityFieldWithJacobian<Corr3>);
static_assert(VelocityFieldWithJacobian<MonotoneCubic<2>> && VelocityFieldWithJacobian<MonotoneCubic<3>>);
// A distance and a potential of different dimensions cannot be combined.
template <class P, class F>
concept rampable = requires(P p, F f) {
  CurlNoiseRamp<P, F>(p, f, 0.1);
};
static_assert(rampable<AffinePotential<2>, BoxDistance<2>> && !rampable<AffinePotential<2>, BoxDistance<3>>);
} // namespace baseline_concepts
