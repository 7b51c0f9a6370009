// anydim::precompiled: the 2D potential solver, Curl-Flow interpolants (N = 1..3), exact-boundary
// builder and smoke solver.
#define ANYDIM_PRECOMPILED_BUILDING
#include <anydim/precompiled/fluid.hpp>

ANYDIM_INSTANTIATE_FLUID_DIM(, 2)
