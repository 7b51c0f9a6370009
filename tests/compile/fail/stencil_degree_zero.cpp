// EXPECT: TensorStencil degrees must be >= 1
// A tensor stencil with a degree-0 axis is a hard error with a readable message.
#include <anydim/kernel/stencil.hpp>

int f() { return anydim::TensorStencil<2, anydim::IVec<2>{0, 2}>::max_support; }
