// Positive and negative checks of the elastic/integrate concepts: compiling this file is the test.
#include <anydim/elastic.hpp>
#include <anydim/integrate.hpp>

namespace elastic_concepts {
using namespace anydim;

// Scalar: dual numbers are scalars
static_assert(Scalar<Dual<1>> && Scalar<Dual<11>>);
static_assert(is_dual_v<Dual<4>> && !is_dual_v<double>);

// EnergyTerm: every shipped energy, and a minimal user term
static_assert(EnergyTerm<SimplexEnergy<1, RodStretch>> && EnergyTerm<SimplexEnergy<2, StVK<2>>>);
static_assert(EnergyTerm<SimplexEnergy<3, StVK<3>>> && EnergyTerm<SimplexEnergy<3, StableNeoHookean<3>>>);
static_assert(EnergyTerm<HingeBending> && EnergyTerm<DiscreteElasticRod>);
static_assert(SteppedEnergyTerm<DiscreteElasticRod> && !SteppedEnergyTerm<HingeBending>);
// checkpointable cross-step state (integrate/checkpoint.hpp): the rod saves its reference twists; a
// hinge has none
static_assert(StatefulEnergyTerm<DiscreteElasticRod> && !StatefulEnergyTerm<HingeBending>);
static_assert(uses_rod_frames<DiscreteElasticRod>() && !uses_rod_frames<HingeBending>());

struct PointSpring { // a user term: one zero-length spring per stencil
  static constexpr int stencil_dofs = 3;
  std::size_t size() const { return 1; }
  std::array<int, 3> dofs(std::size_t) const { return {0, 1, 2}; }
  bool evaluate(std::size_t, const Configuration& c, const EvalRequest&, LocalEnergy<3>& out) const {
    out.value = 0.5 * c.x(0).squaredNorm();
    out.gradient = c.x(0);
    out.hessian.setIdentity();
    return true;
  }
};
static_assert(EnergyTerm<PointSpring>);
struct NoEvaluate { // near miss: no evaluate()
  static constexpr int stencil_dofs = 3;
  std::size_t size() const { return 1; }
  std::array<int, 3> dofs(std::size_t) const { return {0, 1, 2}; }
};
static_assert(!EnergyTerm<NoEvaluate>);
struct WrongDofs { // near miss: dofs() of the wrong size
  static constexpr int stencil_dofs = 3;
  std::size_t size() const { return 1; }
  std::array<int, 2> dofs(std::size_t) const { return {0, 1}; }
  bool evaluate(std::size_t, const Configuration&, const EvalRequest&, LocalEnergy<3>&) const { return true; }
};
static_assert(!EnergyTerm<WrongDofs>);

// HyperelasticDensity over K
static_assert(HyperelasticDensity<RodStretch, 1> && !HyperelasticDensity<RodStretch, 2>);
static_assert(HyperelasticDensity<StVK<2>, 2> && HyperelasticDensity<StVK<3>, 3> &&
              !HyperelasticDensity<StVK<3>, 2>);
static_assert(HyperelasticDensity<NeoHookean<3>, 3> && HyperelasticDensity<StableNeoHookean<2>, 2>);
static_assert(SelfProjectingDensity<StVK<3>, 3> && SelfProjectingDensity<RodStretch, 1>);
static_assert(!SelfProjectingDensity<StableNeoHookean<3>, 3>);
struct EnergyOnly {
  double energy(const Eigen::Matrix<double, 3, 3>&) const { return 0; }
};
static_assert(!HyperelasticDensity<EnergyOnly, 3>);
static_assert(!HyperelasticDensity<StVK<3>, 4>); // K = 4 is not a simplex dimension

// Models: compile-time parts; a model without rods keeps no frames
static_assert(model_type<RodParts>::has_rods && !model_type<ShellParts>::has_rods &&
              !model_type<SolidParts>::has_rods);
static_assert(model_type<ShellParts>::term_count == 2 && model_type<ModelParts<>>::term_count == 5);
static_assert(model_type<ModelParts<none, none, StableNeoHookean<3>>>::term_count == 1);
static_assert(std::is_same_v<decltype(extend(std::declval<model_type<SolidParts>>(), PointSpring{})),
                             ElasticModel<SimplexEnergy<3, StVK<3>>, PointSpring>>);
} // namespace elastic_concepts
