// Curl-Flow concepts: positive and negative checks (compiling is passing).
#include <anydim/baseline/silberman.hpp>
#include <anydim/baseline/vector_poisson.hpp>
#include <anydim/curlflow.hpp>

// docs/design.md §1.9: Curl-Flow without solids (the module header and every reconstruction above) pulls in
// no solid-boundary, closest-point, KKT or CGAL code -- those live in curlflow/solid_*.hpp only.
#if defined(ANYDIM_CURLFLOW_SOLID_BOUNDARY_INCLUDED) || defined(ANYDIM_CURLFLOW_SOLID_POTENTIAL_INCLUDED) || \
    defined(ANYDIM_CURLFLOW_SOLID_RAMP_INCLUDED) || defined(CGAL_VERSION_NR)
#error "Curl-Flow without solids includes solid-boundary / KKT / CGAL code"
#endif

#include <anydim/curlflow/solid_ramp.hpp>

using namespace anydim;

// Every CurlFlow<D, N> is a velocity field with a Jacobian, for any degree and either ramp.
static_assert(VelocityFieldWithJacobian<CurlFlow<2, 1>> && VelocityFieldWithJacobian<CurlFlow<2, 2>> &&
              VelocityFieldWithJacobian<CurlFlow<2, 3>> && VelocityFieldWithJacobian<CurlFlow<2, 5>>);
static_assert(VelocityFieldWithJacobian<CurlFlow<3, 1>> && VelocityFieldWithJacobian<CurlFlow<3, 2>> &&
              VelocityFieldWithJacobian<CurlFlow<3, 3>> &&
              VelocityFieldWithJacobian<CurlFlow<3, 2, BridsonRamp>>);
static_assert(CurlFlow<2, 2>::components == 1 && CurlFlow<3, 2>::components == 3);
static_assert(std::is_same_v<CurlFlow<2, 2>::ramp_type, BridsonRamp> &&
              std::is_same_v<CurlFlow<3, 2>::ramp_type, SmoothstepRamp>);
static_assert(CurlFlow<3, 1>::ghost_layers == 1 && CurlFlow<3, 2>::ghost_layers == 1 &&
              CurlFlow<3, 3>::ghost_layers == 2);

// Degree 0 is not a Curl-Flow interpolant (its curl would vanish), nor is D = 4 a grid.
template <int D, int N>
concept curlflow_exists = requires {
  CurlFlow<D, N>::degree;
};
static_assert(curlflow_exists<2, 1> && !curlflow_exists<2, 0> && !curlflow_exists<4, 2>);
// A ramp policy needs all three functions.
struct RampWithoutSecondDerivative {
  static double value(double r) { return r; }
  static double derivative(double) { return 1; }
};
template <class R>
concept curlflow_ramp_ok = requires {
  typename CurlFlow<3, 2, R>::ramp_type;
};
static_assert(curlflow_ramp_ok<SmoothstepRamp> && !curlflow_ramp_ok<RampWithoutSecondDerivative>);

// Potential reconstructions (Table 13.3).
static_assert(PotentialReconstruction<PotentialSolver<2>> && PotentialReconstruction<PotentialSolver<3>>);
static_assert(PotentialReconstruction<CoupledVectorPoisson<3>> &&
              PotentialReconstruction<ComponentwiseVectorPoisson<2>>);
static_assert(PotentialReconstruction<SilbermanReconstruction<3>>);
// Near misses: a solve() that returns the face field, a reconstruction without timer().
struct ReturnsFaces {
  static constexpr int dimension = 3;
  FaceField<3> f;
  StageTimer t;
  const FaceField<3>& solve(const FaceField<3>&) { return f; }
  const StageTimer& timer() const { return t; }
};
struct NoTimer {
  static constexpr int dimension = 2;
  PotentialField<2> p;
  const PotentialField<2>& solve(const FaceField<2>&) { return p; }
};
static_assert(!PotentialReconstruction<ReturnsFaces> && !PotentialReconstruction<NoTimer>);
static_assert(!PotentialReconstruction<CurlFlow<3, 2>>);

// Exact solid boundaries (curlflow/solid_ramp.hpp): velocity fields with Jacobian over any ambient
// PotentialFunction, and themselves potential functions (ramps compose).
static_assert(VelocityFieldWithJacobian<SolidCurlFlow<2, 2>> &&
              VelocityFieldWithJacobian<SolidCurlFlow<3, 2>> &&
              VelocityFieldWithJacobian<SolidCurlFlow<3, 3, SmoothstepRamp, BridsonRamp>>);
static_assert(PotentialFunction<SolidCurlFlow<3, 2>> && PotentialFunction<CurlFlowPotential<2, 2>>);
static_assert(std::is_same_v<SolidCurlFlow<2, 2>::ramp_type, BridsonRamp> &&
              std::is_same_v<SolidCurlFlow<3, 2>::ramp_type, SmoothstepRamp>);
static_assert(DistanceFunction<SolidDistance<2>> && DistanceFunction<SolidDistance<3>>);
// Near misses: CurlFlow itself is not a PotentialFunction (potential() returns the values only, no
// jet), so it cannot be ramped directly -- wrap it in CurlFlowPotential; a ramp needs all three
// ramp functions.
template <class P, class R = DefaultRamp<P::dimension>>
concept solid_ramp_ok = requires {
  typename AdditiveSolidRamp<P, R>::ramp_type;
};
static_assert(!PotentialFunction<CurlFlow<3, 2>> && !solid_ramp_ok<CurlFlow<3, 2>>);
static_assert(solid_ramp_ok<CurlFlowPotential<3, 2>> &&
              !solid_ramp_ok<CurlFlowPotential<3, 2>, RampWithoutSecondDerivative>);
static_assert(!VelocityField<SolidBoundary<3>> && !VelocityField<SolidProximity<2>>);
