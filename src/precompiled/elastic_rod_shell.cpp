// anydim::precompiled: the integrator and the connected-model builder over RodShellParts.
#define ANYDIM_PRECOMPILED_BUILDING
#include <anydim/precompiled/elastic.hpp>

ANYDIM_INSTANTIATE_PARTS(, ::anydim::RodShellParts)
