// Positive and negative concept checks of the connect module: compiling this file is the test.
#include <anydim/connect.hpp>

using namespace anydim;

// Sides: every model, and which refinement it is
static_assert(Side<RodSide<1>> && Side<RodSide<2>> && Side<SimplexSide<2>> && Side<SimplexSide<3>>);
static_assert(Side<VertexNormalSide<4>> && Side<VertexNormalSide<8>> && Side<EdgeNormalSide<1>> &&
              Side<EdgeNormalSide<2>>);
static_assert(PointSide<RodVertexSide> && PointSide<ShellBoundarySide> && PointSide<SolidTetSide> &&
              PointSide<ShellInteriorSide>);
static_assert(CurveSide<RodEdgeSide> && CurveSide<ShellBoundaryEdgeSide> && CurveSide<SurfaceEdgeSide>);
static_assert(!PointSide<RodEdgeSide> && !CurveSide<RodVertexSide> && !CurveSide<SolidTetSide>);

// Near misses: a frame for double only (no exact derivatives), a shared face, no admissibility test
struct DoubleOnlySide {
  static constexpr int shared_vertices = 1, vertex_slots = 1, angle_slots = 0;
  static constexpr bool uses_rod_frames = false;
  static constexpr const char* kind = "double only";
  int vertex(int) const { return 0; }
  int angle(int) const { return -1; }
  template <class T>
  requires std::same_as<T, double> Frame<T> frame(const std::array<Vec3T<T>, 1>&, const std::array<T, 0>&,
                                                  const RodFrames*)
  const { return {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()}; }
  bool admissible(const std::array<Vec3, 1>&, const std::array<double, 0>&, const RodFrames*) const {
    return true;
  }
};
static_assert(!Side<DoubleOnlySide>);
struct FaceSide : EdgeNormalSide<1> {
  static constexpr int shared_vertices = 3;
};
static_assert(!Side<FaceSide>);
struct NoAdmissibleSide {
  static constexpr int shared_vertices = 1, vertex_slots = 1, angle_slots = 0;
  static constexpr bool uses_rod_frames = false;
  static constexpr const char* kind = "no admissible";
  int vertex(int) const { return 0; }
  int angle(int) const { return -1; }
  template <class T>
  Frame<T> frame(const std::array<Vec3T<T>, 1>&, const std::array<T, 0>&, const RodFrames*) const {
    return {};
  }
};
static_assert(!Side<NoAdmissibleSide>);

// Angle policies
static_assert(AnglePolicy<DirectAngle> && AnglePolicy<IncrementalI> && AnglePolicy<IncrementalII>);
struct NamelessPolicy {
  template <class T, class M>
  static T angle(const M& m, double) {
    return m(0.0);
  }
};
static_assert(!AnglePolicy<NamelessPolicy>);

// Connections are energy terms with per-step state; a rod side makes the model keep rod frames
static_assert(SteppedEnergyTerm<PointConnection<RodVertexSide, ShellInteriorSide>>);
static_assert(SteppedEnergyTerm<PointConnection<SolidTetSide, SolidTetSide, IncrementalII>>);
static_assert(SteppedEnergyTerm<CurveConnection<RodEdgeSide, SurfaceEdgeSide, DirectAngle>>);
static_assert(StatefulEnergyTerm<PointConnection<RodVertexSide, ShellInteriorSide>>);
static_assert(StatefulEnergyTerm<CurveConnection<RodEdgeSide, SurfaceEdgeSide, DirectAngle>>);
static_assert(uses_rod_frames<PointConnection<RodVertexSide, SolidTetSide>>());
static_assert(!uses_rod_frames<PointConnection<ShellBoundarySide, SolidTetSide>>());
static_assert(PointConnection<RodVertexSide, RodVertexSide>::stencil_dofs == 3 * 3 + 2);
static_assert(CurveConnection<RodEdgeSide, ShellBoundaryEdgeSide>::stencil_dofs == 3 * 3 + 1);
template <class A, class B>
concept point_connection_exists = requires {
  typename PointConnection<A, B>;
  PointConnection<A, B>::stencil_dofs;
};
static_assert(point_connection_exists<RodVertexSide, SolidTetSide>);
static_assert(!point_connection_exists<RodEdgeSide, SolidTetSide>,
              "a curve side cannot join a point connection");

// The builder's fixed term list: 10 point pairs + 5 curve pairs, all energy terms
static_assert(std::tuple_size_v<ConnectionTerms<>> == 15);
static_assert(std::tuple_size_v<ConnectionTerms<DirectAngle>> == 15);
// Kinds by model parts (connect/connection_kinds.hpp): only pairs of sides the parts can produce --
// rods: RodVertexSide / RodEdgeSide; shells: ShellBoundary / ShellInterior, the two edge-normal
// sides; solids: SolidTet / ShellInterior (surface one-ring), the two edge-normal sides.
static_assert(std::tuple_size_v<ConnectionTerms<IncrementalI, connection_kinds_for<MixedParts>>> == 15);
static_assert(
    std::tuple_size_v<
        ConnectionTerms<IncrementalI, connection_kinds_for<ModelParts<RodStretch, StVK<2>, none>>>> == 6 + 5);
static_assert(std::tuple_size_v<ConnectionTerms<IncrementalI, connection_kinds_for<RodParts>>> ==
              1); // rod-rod point only
static_assert(std::tuple_size_v<ConnectionTerms<IncrementalI, connection_kinds_for<ShellParts>>> == 3 + 3);
static_assert(std::tuple_size_v<ConnectionTerms<IncrementalI, connection_kinds_for<SolidParts>>> == 3 + 3);
static_assert(!has_connection_kind<connection_kinds_for<ModelParts<RodStretch, StVK<2>, none>>,
                                   PointKind<SolidTetSide, RodVertexSide>>);
static_assert(has_connection_kind<connection_kinds_for<ModelParts<RodStretch, StVK<2>, none>>,
                                  PointKind<ShellInteriorSide, RodVertexSide>>);
static_assert(std::is_same_v<std::tuple_element_t<0, HardConstraintTerms>,
                             HardPointConstraint<SolidTetSide, SolidTetSide>>);
static_assert(std::tuple_size_v<HardConstraintTerms> == 15);
