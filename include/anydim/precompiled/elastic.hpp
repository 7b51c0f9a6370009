#pragma once
// The common elastic instantiations of anydim, compiled once in the optional static library
// anydim::precompiled (libigl's static-library mode, deal.II's .inst files): a TU that links it and
// includes this header compiles only its own code for these types; everything else stays
// header-only, and without the library (ANYDIM_PRECOMPILED undefined) this header only includes.
// anydim/precompiled.hpp includes this and the fluid half (anydim/precompiled/fluid.hpp).
//
//   target_link_libraries(my_solver PRIVATE anydim::precompiled)   // defines ANYDIM_PRECOMPILED
//   #include <anydim/precompiled/elastic.hpp>
//
// Instantiated: the implicit Euler integrator and the models' serial diagnostics (energy, gradient,
// Hessian, end_step) over the standard models -- with connections
// (connected_model_type<Parts>, the default ConnectionKinds of each parts list) and without
// (model_type<Parts>) -- for MixedParts, RodParts, ShellParts, SolidParts and rods + shells; the
// connected-model builder for the same parts lists; the stencil evaluations (evaluate,
// evaluate_reference) of the 15 connection terms the builder makes.
#include <anydim/connect.hpp>
#include <anydim/integrate.hpp>

namespace anydim {

/// Rods + shells (stretching, DER, membrane, hinges): the parts of a cloth-and-rod scene.
using RodShellParts = ModelParts<RodStretch, StVK<2>, none>;

} // namespace anydim

// X(Parts) for every parts list the library instantiates.
#define ANYDIM_PRECOMPILED_PARTS(X)                                                                          \
  X(::anydim::MixedParts)                                                                                    \
  X(::anydim::RodParts)                                                                                      \
  X(::anydim::ShellParts)                                                                                    \
  X(::anydim::SolidParts)                                                                                    \
  X(::anydim::RodShellParts)

// The model's serial diagnostics (ElasticModel::energy / gradient / hessian / end_step) of model M.
#define ANYDIM_INSTANTIATE_MODEL(EXTERN, M)                                                                  \
  EXTERN template double anydim::model_energy<M>(const M&, const ::Eigen::VectorXd&);                        \
  EXTERN template ::Eigen::VectorXd anydim::model_gradient<M>(const M&, const ::Eigen::VectorXd&);           \
  EXTERN template ::Eigen::SparseMatrix<double> anydim::model_hessian<M>(const M&, const ::Eigen::VectorXd&, \
                                                                         ::anydim::HessianProjection);       \
  EXTERN template void anydim::model_end_step<M>(M&, const ::Eigen::VectorXd&);

// `extern` (declaration) in a consumer, empty (definition) in the library's own TUs.
#define ANYDIM_INSTANTIATE_PARTS(EXTERN, Parts)                                                              \
  ANYDIM_INSTANTIATE_MODEL(EXTERN, ::anydim::model_type<Parts>)                                              \
  ANYDIM_INSTANTIATE_MODEL(EXTERN, ::anydim::connected_model_type<Parts>)                                    \
  EXTERN template class ::anydim::ImplicitEuler<::anydim::model_type<Parts>>;                                \
  EXTERN template class ::anydim::ImplicitEuler<::anydim::connected_model_type<Parts>>;                      \
  EXTERN template ::anydim::ConnectedModel<Parts> anydim::build_connected_model<Parts>(                      \
      const ::anydim::SimplicialComplex&, ::anydim::ConnectionList,                                          \
      const ::anydim::ConnectionBuildOptions&);                                                              \
  EXTERN template ::anydim::ConnectedModel<Parts> anydim::build_connected_model<Parts>(                      \
      const ::anydim::SimplicialComplex&, const ::anydim::ConnectionBuildOptions&);

// X(Term, A, B) for every connection term the builder makes: PointConnection / CurveConnection of
// the kinds of AllConnectionKinds, default angle policy (src/precompiled/elastic_connections.cpp
// checks this list against AllConnectionKinds).
#define ANYDIM_PRECOMPILED_CONNECTIONS(X)                                                                    \
  X(PointConnection, ::anydim::SimplexSide<3>, ::anydim::SimplexSide<3>)                                     \
  X(PointConnection, ::anydim::SimplexSide<3>, ::anydim::SimplexSide<2>)                                     \
  X(PointConnection, ::anydim::SimplexSide<3>, ::anydim::ShellInteriorSide)                                  \
  X(PointConnection, ::anydim::SimplexSide<3>, ::anydim::RodSide<1>)                                         \
  X(PointConnection, ::anydim::SimplexSide<2>, ::anydim::SimplexSide<2>)                                     \
  X(PointConnection, ::anydim::SimplexSide<2>, ::anydim::ShellInteriorSide)                                  \
  X(PointConnection, ::anydim::SimplexSide<2>, ::anydim::RodSide<1>)                                         \
  X(PointConnection, ::anydim::ShellInteriorSide, ::anydim::ShellInteriorSide)                               \
  X(PointConnection, ::anydim::ShellInteriorSide, ::anydim::RodSide<1>)                                      \
  X(PointConnection, ::anydim::RodSide<1>, ::anydim::RodSide<1>)                                             \
  X(CurveConnection, ::anydim::RodSide<2>, ::anydim::EdgeNormalSide<1>)                                      \
  X(CurveConnection, ::anydim::RodSide<2>, ::anydim::EdgeNormalSide<2>)                                      \
  X(CurveConnection, ::anydim::EdgeNormalSide<1>, ::anydim::EdgeNormalSide<1>)                               \
  X(CurveConnection, ::anydim::EdgeNormalSide<1>, ::anydim::EdgeNormalSide<2>)                               \
  X(CurveConnection, ::anydim::EdgeNormalSide<2>, ::anydim::EdgeNormalSide<2>)

// The stencil evaluations of one connection term.
#define ANYDIM_INSTANTIATE_CONNECTION(EXTERN, Term, A, B)                                                    \
  EXTERN template bool anydim::Term<A, B>::evaluate(                                                         \
      std::size_t, const ::anydim::Configuration&, const ::anydim::EvalRequest&,                             \
      ::anydim::LocalEnergy<::anydim::Term<A, B>::stencil_dofs>&) const;                                     \
  EXTERN template bool anydim::Term<A, B>::evaluate_reference(                                               \
      std::size_t, const ::anydim::Configuration&,                                                           \
      ::anydim::LocalEnergy<::anydim::Term<A, B>::stencil_dofs>&) const;

// The connection evaluations are declared extern in consumers and in the library's other TUs (which
// call them from the integrators they instantiate), defined in elastic_connections.cpp.
#if (defined(ANYDIM_PRECOMPILED) || defined(ANYDIM_PRECOMPILED_BUILDING)) &&                                 \
    !defined(ANYDIM_PRECOMPILED_BUILDING_CONNECTIONS)
#define ANYDIM_EXTERN_CONNECTION(Term, A, B) ANYDIM_INSTANTIATE_CONNECTION(extern, Term, A, B)
ANYDIM_PRECOMPILED_CONNECTIONS(ANYDIM_EXTERN_CONNECTION)
#undef ANYDIM_EXTERN_CONNECTION
#endif

#if defined(ANYDIM_PRECOMPILED) && !defined(ANYDIM_PRECOMPILED_BUILDING)
#define ANYDIM_EXTERN_PARTS(Parts) ANYDIM_INSTANTIATE_PARTS(extern, Parts)
ANYDIM_PRECOMPILED_PARTS(ANYDIM_EXTERN_PARTS)
#undef ANYDIM_EXTERN_PARTS
#endif
