// anydim::precompiled: the 3D potential solver, Curl-Flow interpolants (N = 1..3), exact-boundary
// builder and smoke solver.
#define ANYDIM_PRECOMPILED_BUILDING
#include <anydim/precompiled/fluid.hpp>

ANYDIM_INSTANTIATE_FLUID_DIM(, 3)
ANYDIM_INSTANTIATE_CURLFLOW(, 3, 1)
ANYDIM_INSTANTIATE_CURLFLOW(, 3, 2)
ANYDIM_INSTANTIATE_CURLFLOW(, 3, 3)
