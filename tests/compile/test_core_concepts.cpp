// Positive and negative concept checks: compiling this file is the test (STYLE: mp-units).
#include <anydim/core.hpp>
#include <anydim/grid.hpp>
#include <anydim/kernel.hpp>

using namespace anydim;

// Dimensions
static_assert(GridDimension<2> && GridDimension<3>);
static_assert(!GridDimension<1> && !GridDimension<4> && !GridDimension<0>);
static_assert(SimplexDimension<1> && SimplexDimension<2> && SimplexDimension<3>);
static_assert(!SimplexDimension<0> && !SimplexDimension<4>);

// Scalars
static_assert(Scalar<double> && Scalar<float>);
struct NotAScalar {
  int v;
  bool operator==(const NotAScalar&) const = default;
};
static_assert(!Scalar<NotAScalar>);

// Kernels
static_assert(Kernel1D<BSpline<1>> && Kernel1D<BSpline<2>> && Kernel1D<BSpline<3>> && Kernel1D<BSpline<6>>);
struct KernelWithoutDerivatives {
  static constexpr int degree = 1, support = 2;
  static int base(double x) { return static_cast<int>(x); }
  static double local(double x, int b) { return x - b; }
};
static_assert(!Kernel1D<KernelWithoutDerivatives>);
template <int N>
concept bspline_exists = requires {
  BSpline<N>::degree;
};
static_assert(bspline_exists<1> && !bspline_exists<0>, "degree 0 is rejected by BSpline's constraint");

// Grid types are constrained on D.
template <int D>
concept lattice_exists = requires {
  typename Lattice<D>;
  Lattice<D>::dimension;
};
static_assert(lattice_exists<2> && lattice_exists<3> && !lattice_exists<4>);

// Orientation sets: component counts and face/edge identification.
static_assert(orientation_sets<3, 1>().size() == 3 && orientation_sets<3, 2>().size() == 3);
static_assert(orientation_sets<2, 1>()[0] == edge_set(0));
static_assert(component_index<3>(face_set<3>(0)) == 2);
static_assert(coboundary_sign(0b111, 0) == 1 && coboundary_sign(0b111, 1) == -1 &&
              coboundary_sign(0b111, 2) == 1);
static_assert(FaceField<2>::components == 2 && PotentialField<2>::components == 1);
static_assert(PotentialField<3>::components == 3 && CellField<3>::components == 1);

// Velocity fields
#include <anydim/baseline/mac_multilinear.hpp>
static_assert(VelocityFieldWithJacobian<MacMultilinear<2>> && VelocityFieldWithJacobian<MacMultilinear<3>>);
struct ScalarVelocity {
  static constexpr int dimension = 2;
  double velocity(const Vec2&) const { return 0; }
};
struct NoDimension {
  Vec2 velocity(const Vec2& x) const { return x; }
};
struct Dim4 {
  static constexpr int dimension = 4;
  Vec<4> velocity(const Vec<4>& x) const { return x; }
};
static_assert(!VelocityField<ScalarVelocity> && !VelocityField<NoDimension> && !VelocityField<Dim4>);

int main() {
  return 0;
}
