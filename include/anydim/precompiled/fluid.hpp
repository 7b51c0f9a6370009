#pragma once
// The common fluid instantiations of anydim in the optional static library anydim::precompiled
// (see anydim/precompiled/elastic.hpp for the mechanism): with the library linked (ANYDIM_PRECOMPILED
// defined) a TU that includes this header compiles none of these types' out-of-class members --
// the potential solver, the Curl-Flow interpolant's construction and queries, the exact-boundary
// interpolant builder and the smoke solver's stages; without it this header only includes.
//
// Instantiated: PotentialSolver<2 | 3> (sweep, boundary fix, Coulomb gauge), CurlFlow<2 | 3, 1..3>,
// SolidCurlFlowInterpolation<2 | 3, 2> and SmokeSolver<2 | 3>. SmokeSolver::step<Builder> and
// advect_particles<Builder> stay in the consumer (they are templates over the user's builder), and
// so does whatever interpolant a scene picks beyond these (CurlFlow<3, 4>, a custom ramp).
#include <anydim/curlflow.hpp>
#include <anydim/fluid.hpp>
#include <anydim/fluid/curlflow_interpolation.hpp>
#include <anydim/fluid/solid_curlflow_interpolation.hpp>

// X(D) for both dimensions.
#define ANYDIM_PRECOMPILED_DIMS(X) X(2) X(3)

// The instantiations of dimension D (Curl-Flow of orders 1..3).
#define ANYDIM_INSTANTIATE_FLUID_DIM(EXTERN, D)                                                              \
  EXTERN template class ::anydim::PotentialSolver<D>;                                                        \
  EXTERN template class ::anydim::CurlFlow<D, 1>;                                                            \
  EXTERN template class ::anydim::CurlFlow<D, 2>;                                                            \
  EXTERN template class ::anydim::CurlFlow<D, 3>;                                                            \
  EXTERN template class ::anydim::SolidCurlFlowInterpolation<D, 2>;                                          \
  EXTERN template class ::anydim::SmokeSolver<D>;

#if defined(ANYDIM_PRECOMPILED) && !defined(ANYDIM_PRECOMPILED_BUILDING)
#define ANYDIM_EXTERN_FLUID_DIM(D) ANYDIM_INSTANTIATE_FLUID_DIM(extern, D)
ANYDIM_PRECOMPILED_DIMS(ANYDIM_EXTERN_FLUID_DIM)
#undef ANYDIM_EXTERN_FLUID_DIM
#endif
