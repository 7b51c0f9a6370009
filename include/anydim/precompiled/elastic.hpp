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
// Instantiated: the implicit Euler integrator over the standard models -- with connections
// (connected_model_type<Parts>, the default ConnectionKinds of each parts list) and without
// (model_type<Parts>) -- for MixedParts, RodParts, ShellParts, SolidParts and rods + shells; the
// connected-model builder for the same parts lists.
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

// `extern` (declaration) in a consumer, empty (definition) in the library's own TUs.
#define ANYDIM_INSTANTIATE_PARTS(EXTERN, Parts)                                                              \
  EXTERN template class ::anydim::ImplicitEuler<::anydim::model_type<Parts>>;                                \
  EXTERN template class ::anydim::ImplicitEuler<::anydim::connected_model_type<Parts>>;                      \
  EXTERN template ::anydim::ConnectedModel<Parts> anydim::build_connected_model<Parts>(                      \
      const ::anydim::SimplicialComplex&, ::anydim::ConnectionList,                                          \
      const ::anydim::ConnectionBuildOptions&);                                                              \
  EXTERN template ::anydim::ConnectedModel<Parts> anydim::build_connected_model<Parts>(                      \
      const ::anydim::SimplicialComplex&, const ::anydim::ConnectionBuildOptions&);

#if defined(ANYDIM_PRECOMPILED) && !defined(ANYDIM_PRECOMPILED_BUILDING)
#define ANYDIM_EXTERN_PARTS(Parts) ANYDIM_INSTANTIATE_PARTS(extern, Parts)
ANYDIM_PRECOMPILED_PARTS(ANYDIM_EXTERN_PARTS)
#undef ANYDIM_EXTERN_PARTS
#endif
